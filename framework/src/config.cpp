#include "mca/config.h"

// Loading a part: the file set (includes, plugins), then each step over every file
// (config_graph.cpp for the graph, the registered sections for the rest), then --set and build.
#include "mca/config.h"

#include <filesystem>
#include <functional>
#include <map>
#include <set>

#include "config_loader.h"
#include "mca/config_files.h"
#include "mca/paths.h"
#include "part_internal.h"

namespace fs = std::filesystem;

namespace mca {
using namespace config_detail;

namespace {

// The loader's own top-level keys, then every registered section's.
std::vector<std::string> top_level_keys(const Registry& registry) {
  std::vector<std::string> keys = {"part", "include", "plugins", "realtime", "loops", "blackboards", "groups", "edges", "params"};
  for (const ConfigSection* s : registry.sections()) keys.push_back(s->key);
  return keys;
}


struct Loader : GraphReader {
  std::vector<Doc> docs;  // includes first, the main file last
  std::set<std::string> active;
  std::map<std::string, SourceLocation> included;  // canonical path -> where it was included
  std::string current;                             // the file being read, for messages
  const std::string* main_text = nullptr;          // LoadOptions::text, for the main file

  void collect(const std::string& file, const SourceLocation& from) {
    current = file;
    const bool given = main_text && docs.empty() && active.empty();
    std::string text = given ? *main_text : read_config_text(file, from);
    std::error_code ec;
    fs::path canon_path = fs::weakly_canonical(fs::path(file), ec);
    std::string canon = ec ? fs::path(file).lexically_normal().string() : canon_path.string();
    if (active.count(canon)) throw ConfigError(from, "include cycle: '" + file + "' includes itself (directly or not)");
    auto seen = included.find(canon);
    if (seen != included.end())
      throw ConfigError(from, "'" + file + "' is included twice (first " +
                                  (seen->second.known() ? "at " + seen->second.str() : std::string("as the main file")) +
                                  "); include a file once");
    included.emplace(canon, from);
    if (included.size() > kMaxFiles)
      throw ConfigError(from, "more than " + std::to_string(kMaxFiles) + " config files (includes counted)");
    YAML::Node root = parse_config_text(file, text);
    if (root.IsNull()) throw ConfigError(SourceLocation{file, 1, 1}, "the file is empty; expected at least 'loops:' and 'groups:'");
    expect_map(file, root, "the top level of a part config");
    active.insert(canon);
    if (YAML::Node inc = root["include"]) {
      std::vector<YAML::Node> items;
      if (inc.IsSequence())
        for (const auto& i : inc) items.push_back(i);
      else
        items.push_back(inc);
      for (const auto& i : items) {
        collect(resolve_relative(scalar(file, i, "an include"), directory_of(file)), at(file, i));
      }
    }
    active.erase(canon);
    current = file;
    docs.push_back(Doc{file, root});
  }

  // Step: plugins first, they add module and blackboard types. Paths relative to the file.
  void load_plugins(const Doc& d) {
    YAML::Node pl = d.root["plugins"];
    if (!pl) return;
    if (!pl.IsSequence()) throw ConfigError(at(d.file, pl), "'plugins' must be a list of shared library paths");
    for (const auto& item : pl) {
      const std::string full = resolve_relative(scalar(d.file, item, "a plugin path"), directory_of(d.file));
      std::error_code ec;
      if (!fs::exists(fs::path(full), ec))
        throw ConfigError(at(d.file, item), "plugin '" + full + "' " + (ec ? "cannot be opened: " + ec.message() : "does not exist"));
      try {
        load_plugin(full);
      } catch (const std::exception& e) {
        throw ConfigError(at(d.file, item), e.what());
      }
    }
  }

  static void realtime(Part& part, const Doc& d) {
    YAML::Node r = d.root["realtime"];
    if (!r) return;
    Result<ParamValue> pv = parse_param_text(ParamKind::kBool, scalar(d.file, r, "realtime"));
    if (!pv) throw ConfigError(at(d.file, r), "realtime: " + pv.message());
    part.request_realtime(pv->b);
  }

  // The registered sections (mca/config_section.h) of `stage` in one document.
  static void sections(Part& part, const Doc& d, ConfigSection::Stage stage) {
    for (const ConfigSection* sec : part.registry().sections()) {
      if (sec->stage != stage || !sec->parse) continue;
      const YAML::Node& root = d.root;
      YAML::Node v = root[sec->key];
      if (v) sec->parse(part, ConfigNodeAccess::make(d.file, v));
    }
  }

  // The whole file set, section by section over all documents (includes first).
  std::unique_ptr<Part> build(const std::string& main_file, const Registry& registry) {
    collect(main_file, {});
    const Doc& main = docs.back();
    current = main.file;
    std::string name = "part";
    if (YAML::Node p = main.root["part"]) name = scalar(main.file, p, "part");
    auto part = std::make_unique<Part>(name);
    part->use_registry(registry);
    for (const Doc& d : docs) part->extension<ConfigFiles>().files.push_back(d.file);
    check_registry(registry, {});
    // Each step over every document; `current` names the file for a stray yaml-cpp exception.
    auto each = [&](const std::function<void(const Doc&)>& step) {
      for (const Doc& d : docs) {
        current = d.file;
        step(d);
      }
    };
    each([&](const Doc& d) { load_plugins(d); });
    // after the plugins: they may register sections of their own
    each([&](const Doc& d) { check_keys(d.file, d.root, top_level_keys(registry), "the part config"); });
    each([&](const Doc& d) { realtime(*part, d); });
    each([&](const Doc& d) { sections(*part, d, ConfigSection::Stage::kBeforeGroups); });
    each([&](const Doc& d) { loops(*part, d); });
    each([&](const Doc& d) { blackboards(*part, d); });
    each([&](const Doc& d) { groups(*part, d); });
    each([&](const Doc& d) {
      if (YAML::Node e = d.root["edges"]) edges(d.file, e, part->root(), "the part");
    });
    each([&](const Doc& d) { part_params(*part, d); });
    each([&](const Doc& d) { sections(*part, d, ConfigSection::Stage::kAfterGroups); });
    return part;
  }
};

}  // namespace

// Everything a load can throw leaves as a ConfigError: yaml-cpp's and the library's own
// exceptions are wrapped in a sentence naming the file.
std::unique_ptr<Part> load_part(const std::string& file, const LoadOptions& options) {
  const SourceLocation main_file{file, 0, 0};
  try {
    Loader l;
    l.main_text = options.text;
    std::unique_ptr<Part> part;
    try {
      part = l.build(file, options.registry ? *options.registry : Registry::instance());
    } catch (const YAML::Exception& e) {
      const std::string f = l.current.empty() ? file : l.current;
      throw ConfigError(SourceLocation{f, e.mark.line + 1, e.mark.column + 1}, "YAML error in '" + f + "': " + e.msg);
    }
    for (const auto& s : options.sets) {
      size_t eq = s.find('=');
      if (eq == std::string::npos || eq == 0)
        throw ConfigError(SourceLocation{"--set", 0, 0}, "'" + s + "' must look like group.module.param=value");
      part->set_initial_parameter(s.substr(0, eq), s.substr(eq + 1), SourceLocation{"--set " + s, 0, 0});
    }
    if (options.build) {
      if (part->loops().empty())
        throw ConfigError(SourceLocation{file, 1, 1}, "part '" + part->name() + "' has no loops; declare one under 'loops:'");
      part->build();
      for (const ConfigSection* sec : part->registry().sections())
        if (sec->check) sec->check(*part);
    }
    return part;
  } catch (const ConfigError& e) {
    if (e.where().known()) throw;
    throw ConfigError(main_file, e.message());
  } catch (const std::bad_alloc&) {
    throw ConfigError(main_file, "out of memory while loading the part (a blackboard, vector or module asks for too much)");
  } catch (const std::exception& e) {
    throw ConfigError(main_file, std::string("loading the part failed: ") + e.what());
  }
}

}  // namespace mca
