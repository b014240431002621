#include "mca/config.h"

#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <unordered_map>
#include <unordered_set>

#include "mca/paths.h"
#include "mca/registry.h"
#include "mca/channels.h"
#include "mca/remote.h"
#include "part_internal.h"

namespace fs = std::filesystem;

namespace mca {


namespace {

// Limits of what a config may ask for (README, "Limits"): a hostile or broken file ends in a
// ConfigError, never in an exhausted machine.
constexpr std::uintmax_t kMaxFileBytes = 16u << 20;  // one config file
constexpr size_t kMaxFiles = 256;                    // files of a part, includes counted
constexpr size_t kMaxYamlNodes = 1000000;            // nodes of one file, aliases expanded
constexpr size_t kMaxDepth = 100;                    // nesting of lists and mappings
constexpr size_t kMaxModules = 10000;                // modules and groups of a part
constexpr size_t kMaxEdges = 100000;                 // edges of a part
constexpr size_t kMaxInterfaceElements = 10000;      // elements of one interface list
constexpr Duration kMaxLoopPeriod = std::chrono::hours(1);

// Reads a config file as text: only regular files of a sane size; CR-only and CRLF line
// endings become LF (yaml-cpp reads neither a lone CR as a line break). Every problem is a
// ConfigError at `from` (the include line) or at the file itself.
std::string read_config_text(const std::string& file, const SourceLocation& from) {
  const SourceLocation here = from.known() ? from : SourceLocation{file, 0, 0};
  const std::string what = from.known() ? "included file '" + file + "'" : "config file '" + file + "'";
  std::error_code ec;
  fs::file_status st = fs::status(fs::path(file), ec);
  if (ec || !fs::exists(st)) {
    if (!ec || ec == std::errc::no_such_file_or_directory) throw ConfigError(here, what + " does not exist");
    std::string hint;
    if (ec == std::errc::filename_too_long)
      hint = " (a file name has at most 255 characters; is an 'include:' list mis-indented into one value?)";
    throw ConfigError(here, "cannot open " + what + ": " + ec.message() + hint);
  }
  if (fs::is_directory(st)) throw ConfigError(here, what + " is a directory, not a file");
  if (!fs::is_regular_file(st)) throw ConfigError(here, what + " is not a regular file");
  const std::uintmax_t size = fs::file_size(fs::path(file), ec);
  if (ec) throw ConfigError(here, "cannot read " + what + ": " + ec.message());
  if (size > kMaxFileBytes)
    throw ConfigError(here, what + " is too large (" + std::to_string(size) + " bytes; a config file has at most " +
                                std::to_string(kMaxFileBytes >> 20) + " MiB)");
  std::ifstream in(file, std::ios::binary);
  if (!in) throw ConfigError(here, "cannot read " + what);
  std::string text;
  text.resize(size_t(size));
  in.read(&text[0], std::streamsize(size));
  text.resize(size_t(in.gcount()));
  std::string out;
  out.reserve(text.size());
  for (size_t i = 0; i < text.size(); ++i) {
    if (text[i] == '\r') {
      out += '\n';
      if (i + 1 < text.size() && text[i + 1] == '\n') ++i;
    } else {
      out += text[i];
    }
  }
  return out;
}

// A first pass over the parser's events, before the document is built: duplicate keys in
// any mapping (yaml-cpp keeps them silently), keys that are not single values, nesting
// depth, the size of the document with its aliases expanded, and a second document.
class Checker : public YAML::EventHandler {
 public:
  explicit Checker(std::string file) : file_(std::move(file)) {}

  void OnDocumentStart(const YAML::Mark&) override {}
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& m, YAML::anchor_t anchor) override {
    leaf(m, "", true);
    done(anchor, 1, "", true);
  }
  void OnAlias(const YAML::Mark& m, YAML::anchor_t anchor) override {
    auto sc = scalar_anchor_.find(anchor);
    const bool is_scalar = sc != scalar_anchor_.end();
    begin(m, is_scalar ? sc->second : "", is_scalar, "an alias of a list or mapping");
    auto sz = anchor_size_.find(anchor);
    add(m, sz == anchor_size_.end() ? 1 : sz->second);
    finish();
  }
  void OnScalar(const YAML::Mark& m, const std::string&, YAML::anchor_t anchor, const std::string& value) override {
    leaf(m, value, true);
    done(anchor, 1, value, true);
  }
  void OnSequenceStart(const YAML::Mark& m, const std::string&, YAML::anchor_t anchor, YAML::EmitterStyle::value) override {
    open(m, false, anchor, "a list");
  }
  void OnSequenceEnd() override { close(); }
  void OnMapStart(const YAML::Mark& m, const std::string&, YAML::anchor_t anchor, YAML::EmitterStyle::value) override {
    open(m, true, anchor, "a mapping");
  }
  void OnMapEnd() override { close(); }

 private:
  struct Frame {
    bool is_map;
    bool expect_key = true;
    size_t start_total;
    YAML::anchor_t anchor;
    std::unordered_map<std::string, int> keys;  // key -> line (1-based)
    bool under_modules = false;                 // the value of a 'modules:' key
    std::string last_key;                       // the key whose value comes next
  };

  SourceLocation at(const YAML::Mark& m) const { return SourceLocation{file_, m.line + 1, m.column + 1}; }

  void add(const YAML::Mark& m, size_t n) {
    total_ += n;
    if (total_ > kMaxYamlNodes)
      throw ConfigError(at(m), "the file expands to more than " + std::to_string(kMaxYamlNodes) +
                                   " YAML values (aliases '*name' counted as what they repeat); a config is far smaller");
  }

  // A node begins: as a key of the enclosing mapping, it must be a single value and new there.
  void begin(const YAML::Mark& m, const std::string& key, bool is_scalar, const char* kind) {
    if (stack_.empty() || !stack_.back().is_map || !stack_.back().expect_key) return;
    if (!is_scalar) throw ConfigError(at(m), std::string("a key must be a single value, not ") + kind);
    stack_.back().last_key = key;
    auto ins = stack_.back().keys.emplace(key, m.line + 1);
    // A module named twice is left to the group, whose message names the group and both lines.
    if (!ins.second && !stack_.back().under_modules)
      throw ConfigError(at(m), "duplicate key '" + key + "' (first at line " + std::to_string(ins.first->second) +
                                   "); a key may appear once in a mapping");
  }
  // A node ends: the enclosing mapping now expects a value after a key, a key after a value.
  void finish() {
    if (!stack_.empty() && stack_.back().is_map) stack_.back().expect_key = !stack_.back().expect_key;
  }
  void leaf(const YAML::Mark& m, const std::string& value, bool is_scalar) {
    begin(m, value, is_scalar, "a list or mapping");
    add(m, 1);
  }
  void done(YAML::anchor_t anchor, size_t size, const std::string& value, bool is_scalar) {
    if (anchor) {
      anchor_size_[anchor] = size;
      if (is_scalar) scalar_anchor_[anchor] = value;
    }
    finish();
  }
  void open(const YAML::Mark& m, bool is_map, YAML::anchor_t anchor, const char* kind) {
    begin(m, "", false, kind);
    add(m, 1);
    if (stack_.size() >= kMaxDepth)
      throw ConfigError(at(m), "lists and mappings are nested more than " + std::to_string(kMaxDepth) + " levels deep");
    const bool under_modules = is_map && !stack_.empty() && stack_.back().is_map && stack_.back().last_key == "modules";
    stack_.push_back(Frame{is_map, true, total_ - 1, anchor, {}, under_modules, {}});
  }
  void close() {
    Frame f = std::move(stack_.back());
    stack_.pop_back();
    if (f.anchor) anchor_size_[f.anchor] = total_ - f.start_total;
    finish();
  }

  std::string file_;
  std::vector<Frame> stack_;
  size_t total_ = 0;
  std::unordered_map<YAML::anchor_t, size_t> anchor_size_;
  std::unordered_map<YAML::anchor_t, std::string> scalar_anchor_;
};

// Parses `text` (the contents of `file`) into one YAML document, after the Checker's pass.
YAML::Node parse_config_text(const std::string& file, const std::string& text) {
  auto loc = [&](const YAML::Mark& m) { return SourceLocation{file, m.line + 1, m.column + 1}; };
  try {
    std::istringstream in(text);
    YAML::Parser parser(in);
    Checker checker(file);
    if (!parser.HandleNextDocument(checker)) return YAML::Node();
    struct Second : YAML::EventHandler {
      bool seen = false;
      YAML::Mark mark;
      void OnDocumentStart(const YAML::Mark& m) override {
        if (!seen) mark = m;
        seen = true;
      }
      void OnDocumentEnd() override {}
      void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
      void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
      void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t, const std::string&) override {}
      void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
      void OnSequenceEnd() override {}
      void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
      void OnMapEnd() override {}
    } second;
    if (parser.HandleNextDocument(second))
      throw ConfigError(loc(second.mark), "a second YAML document ('---'); a config file holds one");
    return YAML::Load(text);
  } catch (const YAML::DeepRecursion& e) {
    throw ConfigError(loc(e.mark), "lists and mappings are nested deeper than the YAML parser allows (" +
                                       std::to_string(e.depth()) + " levels)");
  } catch (const YAML::ParserException& e) {
    throw ConfigError(loc(e.mark), "YAML syntax error: " + e.msg);
  }
}

struct Doc {
  std::string file;
  YAML::Node root;
};

struct Loader {
  std::vector<Doc> docs;  // includes first, the main file last
  std::set<std::string> active;
  std::map<std::string, SourceLocation> included;  // canonical path -> where it was included
  size_t modules = 0, edge_count = 0;             // against kMaxModules, kMaxEdges
  std::string current;                             // the file being read, for messages

  static SourceLocation at(const std::string& file, const YAML::Node& n) {
    YAML::Mark m = n.Mark();
    if (m.line < 0) return SourceLocation{file, 0, 0};
    return SourceLocation{file, m.line + 1, m.column + 1};
  }

  // Two libraries registering one type name is an error, never a silent replacement.
  static void check_registry(const SourceLocation& where) {
    const auto& c = Registry::instance().conflicts();
    if (!c.empty()) throw ConfigError(where, join(c, "; "));
  }

  static std::string kind_of(const YAML::Node& n) {
    switch (n.Type()) {
      case YAML::NodeType::Map: return "a mapping";
      case YAML::NodeType::Sequence: return "a list";
      case YAML::NodeType::Scalar: return "'" + n.Scalar() + "'";
      case YAML::NodeType::Null: return "nothing";
      default: return "an undefined value";
    }
  }

  static void expect_map(const std::string& file, const YAML::Node& n, const std::string& what) {
    if (!n.IsMap()) throw ConfigError(at(file, n), what + " must be a mapping (key: value), got " + kind_of(n));
  }

  static std::string scalar(const std::string& file, const YAML::Node& n, const std::string& what) {
    if (!n.IsScalar()) throw ConfigError(at(file, n), what + " must be a single value, got " + kind_of(n));
    return n.Scalar();
  }

  static void check_keys(const std::string& file, const YAML::Node& map, const std::vector<std::string>& known,
                         const std::string& what) {
    for (auto it = map.begin(); it != map.end(); ++it) {
      std::string k = it->first.Scalar();
      if (std::find(known.begin(), known.end(), k) == known.end())
        throw ConfigError(at(file, it->first), unknown_message("key", k, " in " + what, join(known)));
    }
  }

  void collect(const std::string& file, const SourceLocation& from) {
    current = file;
    std::string text = read_config_text(file, from);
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
    check_keys(file, root, {"part", "include", "plugins", "realtime", "loops", "blackboards", "groups", "edges", "params", "record", "remote", "live"},
               "the part config");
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

  static LoopConfig loop_config(const std::string& file, const YAML::Node& n, const std::string& name) {
    LoopConfig c;
    c.where = at(file, n);
    expect_map(file, n, "loop '" + name + "'");
    check_keys(file, n, {"period", "priority", "cpu", "max_consecutive_overruns", "timing"}, "loop '" + name + "'");
    if (!n["period"]) throw ConfigError(c.where, "loop '" + name + "' needs a 'period', e.g. 'period: 5ms'");
    try {
      c.period = parse_duration(scalar(file, n["period"], "a period"));
    } catch (const std::invalid_argument& e) {
      throw ConfigError(at(file, n["period"]), "loop '" + name + "' period: " + e.what());
    }
    if (c.period > kMaxLoopPeriod)
      throw ConfigError(at(file, n["period"]), "loop '" + name + "' period " + format_duration(c.period) +
                                                   " is too large (at most 1 h)");
    // Integers are range-checked before they become an int: 4294967306 is too large, not 10.
    auto integer = [&](const char* key, int& out, long long lo, long long hi, const char* meaning) {
      if (YAML::Node v = n[key]) {
        ParamValue pv;
        std::string err = parse_param_text(ParamKind::kInt, scalar(file, v, key), pv);
        if (!err.empty()) throw ConfigError(at(file, v), std::string("loop '") + name + "' " + key + ": " + err);
        if (pv.i < lo || pv.i > hi)
          throw ConfigError(at(file, v), std::string("loop '") + name + "' " + key + " " + std::to_string(pv.i) + " is too " +
                                             (pv.i < lo ? "small" : "large") + " (" + std::to_string(lo) + ".." +
                                             std::to_string(hi) + meaning + ")");
        out = int(pv.i);
      }
    };
    integer("priority", c.priority, 0, 99, ": 0 = normal scheduling, 1..99 = SCHED_FIFO");
    integer("cpu", c.cpu, -1, 4095, ": a CPU number, -1 = any");
    integer("max_consecutive_overruns", c.max_consecutive_overruns, 0, std::numeric_limits<int>::max(),
            ": 0 = never fault");
    if (YAML::Node t = n["timing"]) {
      std::string s = scalar(file, t, "timing");
      if (s == "off") c.timing = HookTiming::kOff;
      else if (s == "sampled") c.timing = HookTiming::kSampled;
      else if (s == "all") c.timing = HookTiming::kAll;
      else throw ConfigError(at(file, t), "loop '" + name + "' timing must be one of: off, sampled, all; got '" + s + "'");
    }
    return c;
  }

  static std::vector<ElementSpec> interface(const std::string& file, const YAML::Node& n, const std::string& what) {
    if (!n.IsSequence()) throw ConfigError(at(file, n), what + " must be a list of element names, got " + kind_of(n));
    if (n.size() > kMaxInterfaceElements)
      throw ConfigError(at(file, n), what + " has " + std::to_string(n.size()) + " elements; at most " +
                                         std::to_string(kMaxInterfaceElements) + " (too large)");
    std::vector<ElementSpec> out;
    std::unordered_map<std::string, SourceLocation> seen;
    for (const auto& e : n) {
      ElementSpec s;
      if (e.IsScalar()) {
        s.name = e.Scalar();
      } else if (e.IsMap()) {
        check_keys(file, e, {"name", "unit", "default", "description"}, "an element of " + what);
        if (!e["name"]) throw ConfigError(at(file, e), "an element of " + what + " needs a 'name'");
        s.name = scalar(file, e["name"], "name");
        if (e["unit"]) s.unit = scalar(file, e["unit"], "unit");
        if (e["description"]) s.description = scalar(file, e["description"], "description");
        if (e["default"]) {
          ParamValue pv;
          std::string err = parse_param_text(ParamKind::kDouble, scalar(file, e["default"], "default"), pv);
          if (!err.empty()) throw ConfigError(at(file, e["default"]), "default of '" + s.name + "': " + err);
          s.default_value = pv.d;
        }
      } else {
        throw ConfigError(at(file, e), "an element of " + what + " must be a name or {name: ..., unit: ...}");
      }
      auto ins = seen.emplace(s.name, at(file, e));
      if (!ins.second)
        throw ConfigError(at(file, e), "duplicate element '" + s.name + "' in " + what + " (first at " +
                                           ins.first->second.str() + ")");
      check_name(s.name, "element", at(file, e));
      out.push_back(s);
    }
    return out;
  }

  void edges(const std::string& file, const YAML::Node& n, Group& g, const std::string& what) {
    if (!n.IsSequence()) throw ConfigError(at(file, n), "'edges' of " + what + " must be a list, got " + kind_of(n));
    for (const auto& e : n) {
      EdgeSpec spec;
      spec.where = at(file, e);
      if (++edge_count > kMaxEdges)
        throw ConfigError(spec.where, "too many edges: a part has at most " + std::to_string(kMaxEdges));
      if (e.IsScalar()) {
        std::string s = e.Scalar();
        size_t arrow = s.find("->");
        if (arrow == std::string::npos)
          throw ConfigError(spec.where, "edge '" + s + "' must be 'from -> to' or {from: ..., to: ...}");
        auto trim = [](std::string t) {
          size_t a = t.find_first_not_of(" \t"), b = t.find_last_not_of(" \t");
          return a == std::string::npos ? std::string() : t.substr(a, b - a + 1);
        };
        spec.from = trim(s.substr(0, arrow));
        spec.to = trim(s.substr(arrow + 2));
      } else if (e.IsMap()) {
        check_keys(file, e, {"from", "to", "map", "match"}, "an edge");
        if (!e["from"] || !e["to"]) throw ConfigError(spec.where, "an edge needs both 'from' and 'to'");
        spec.from = scalar(file, e["from"], "from");
        spec.to = scalar(file, e["to"], "to");
        if (YAML::Node m = e["map"]) {
          expect_map(file, m, "'map' (from-element: to-element)");
          for (auto it = m.begin(); it != m.end(); ++it)
            spec.map.emplace_back(it->first.Scalar(), scalar(file, it->second, "a map target"));
        }
        if (YAML::Node m = e["match"]) {
          std::string s = scalar(file, m, "match");
          if (s != "names") throw ConfigError(at(file, m), "'match' must be 'names', got '" + s + "'");
          spec.match_names = true;
        }
      } else {
        throw ConfigError(spec.where, "an edge must be 'from -> to' or {from: ..., to: ...}, got " + kind_of(e));
      }
      parse_endpoint(spec.from, spec.where);  // syntax errors now, at the right line
      parse_endpoint(spec.to, spec.where);
      g.connect(std::move(spec));
    }
  }

  void group_body(Part& part, const std::string& file, const YAML::Node& n, Group& g) {
    const std::string what = "group '" + g.path() + "'";
    for (int k = 0; k < kVectorKinds; ++k) {
      const char* key = to_string(VectorKind(k));
      if (YAML::Node v = n[key]) g.declare_interface(VectorKind(k), interface(file, v, std::string(key) + " of " + what));
    }
    if (YAML::Node mods = n["modules"]) {
      expect_map(file, mods, "'modules' of " + what);
      for (auto it = mods.begin(); it != mods.end(); ++it) {
        std::string name = it->first.Scalar();
        const YAML::Node m = it->second;  // a copy: the iterator value is a temporary
        SourceLocation w = at(file, it->first);
        if (++modules > kMaxModules)
          throw ConfigError(w, "too many modules: a part has at most " + std::to_string(kMaxModules) + " (groups counted)");
        if (m.IsMap() && m["modules"] && !m["type"]) {
          check_keys(file, m, {"modules", "edges", "si", "so", "ci", "co"}, "nested group '" + name + "'");
          Group& sub = g.add_group(name, w);
          group_body(part, file, m, sub);
          continue;
        }
        if (!m.IsMap())
          throw ConfigError(w, "module '" + name + "' must be a mapping like {type: sim.Axis1D, params: {...}}, got " + kind_of(m));
        check_keys(file, m, {"type", "params", "blackboards"}, "module '" + name + "'");
        if (!m["type"]) throw ConfigError(w, "module '" + name + "' needs a 'type' (or 'modules:' for a nested group)");
        std::string type = scalar(file, m["type"], "type");
        const ModuleType* t = Registry::instance().find_module(type);
        if (!t)
          throw ConfigError(at(file, m["type"]), unknown_message("module type", type, " for module '" + name + "'",
                                                                 Registry::instance().module_names()) +
                                                     " (out-of-tree types load with 'plugins:')");
        const std::string label = g.path().empty() ? name : g.path() + "." + name;
        Module& mod = g.add(name, Registry::instance().create(*t, label, w), type, w);
        if (YAML::Node params = m["params"]) {
          expect_map(file, params, "'params' of module '" + name + "'");
          for (auto p = params.begin(); p != params.end(); ++p) {
            const std::string pname = p->first.Scalar();
            std::string why;
            if (!detail::lookup_parameter(mod, pname, why)) throw ConfigError(at(file, p->first), why);
            detail::set_parameter_text(mod, pname, scalar(file, p->second, "parameter '" + pname + "'"),
                                       at(file, p->second), directory_of(file));
          }
        }
        if (YAML::Node bbs = m["blackboards"]) {
          expect_map(file, bbs, "'blackboards' of module '" + name + "'");
          for (auto b = bbs.begin(); b != bbs.end(); ++b)
            part.bind_blackboard(mod.path(), b->first.Scalar(), scalar(file, b->second, "a blackboard name"), at(file, b->second));
        }
      }
    }
    if (YAML::Node e = n["edges"]) edges(file, e, g, what);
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
    ParamValue pv;
    std::string err = parse_param_text(ParamKind::kBool, scalar(d.file, r, "realtime"), pv);
    if (!err.empty()) throw ConfigError(at(d.file, r), "realtime: " + err);
    part.request_realtime(pv.b);
  }

  // `record: {file, select, compression, required, max_pending_mib, chunk_interval, chunk_mib}`
  // (or `record: FILE`). Paths relative to the file; checked here, the recorder opens it.
  static void record(Part& part, const Doc& d) {
    YAML::Node r = d.root["record"];
    if (!r) return;
    RecordConfig& c = part.record_config();
    if (!c.file.empty())
      throw ConfigError(at(d.file, r), "'record' is given twice (first at " + c.where.str() + "); give it once");
    c.where = at(d.file, r);
    if (r.IsScalar()) {
      c.file = resolve_relative(r.Scalar(), directory_of(d.file));
      return;
    }
    expect_map(d.file, r, "'record'");
    check_keys(d.file, r, {"file", "select", "compression", "required", "max_pending_mib", "chunk_interval", "chunk_mib"},
               "'record'");
    for (auto it = r.begin(); it != r.end(); ++it) c.where_of[it->first.Scalar()] = at(d.file, it->second);
    if (!r["file"]) throw ConfigError(c.where, "'record' needs a 'file', e.g. 'record: {file: run.mcap}'");
    const std::string f = scalar(d.file, r["file"], "record.file");
    if (f.empty()) throw ConfigError(at(d.file, r["file"]), "record.file must not be empty");
    c.file = resolve_relative(f, directory_of(d.file));
    if (YAML::Node s = r["select"]) {
      std::vector<YAML::Node> items;
      if (s.IsSequence())
        for (const auto& i : s) items.push_back(i);
      else
        items.push_back(s);
      for (const auto& i : items) {
        std::string p = scalar(d.file, i, "a record.select pattern");
        if (p.empty() || p[0] != '/')
          throw ConfigError(at(d.file, i), "record.select pattern '" + p + "' must start with '/', like '/hand/*' (topics are /group/module/so)");
        c.where_of["select." + std::to_string(c.select.size())] = at(d.file, i);
        c.select.push_back(p);
      }
    }
    if (YAML::Node v = r["compression"]) {
      c.compression = scalar(d.file, v, "record.compression");
      if (c.compression != "none" && c.compression != "zstd" && c.compression != "lz4")
        throw ConfigError(at(d.file, v), unknown_message("compression", c.compression, " for 'record'", "none, zstd, lz4"));
    }
    if (YAML::Node v = r["required"]) {
      ParamValue pv;
      std::string err = parse_param_text(ParamKind::kBool, scalar(d.file, v, "record.required"), pv);
      if (!err.empty()) throw ConfigError(at(d.file, v), "record.required: " + err);
      c.required = pv.b;
    }
    auto number = [&](const char* key, double& out, double lo, double hi) {
      if (YAML::Node v = r[key]) {
        ParamValue pv;
        std::string err = parse_param_text(ParamKind::kDouble, scalar(d.file, v, key), pv);
        if (!err.empty()) throw ConfigError(at(d.file, v), std::string("record.") + key + ": " + err);
        if (!(pv.d >= lo && pv.d <= hi))
          throw ConfigError(at(d.file, v), std::string("record.") + key + " " + format_param(pv.d) + " is out of range (" +
                                               format_param(lo) + ".." + format_param(hi) + ")");
        out = pv.d;
      }
    };
    number("max_pending_mib", c.max_pending_mib, 1, 65536);
    number("chunk_mib", c.chunk_mib, 0.001, 256);
    if (YAML::Node v = r["chunk_interval"]) {
      try {
        c.chunk_interval = parse_duration(scalar(d.file, v, "record.chunk_interval"));
      } catch (const std::invalid_argument& e) {
        throw ConfigError(at(d.file, v), std::string("record.chunk_interval: ") + e.what());
      }
      if (c.chunk_interval < std::chrono::milliseconds(1) || c.chunk_interval > std::chrono::hours(1))
        throw ConfigError(at(d.file, v), "record.chunk_interval " + format_duration(c.chunk_interval) +
                                             " is out of range (1 ms .. 1 h)");
    }
  }


  // `remote: {domain, publish: [...], subscribe: [...]}` (mca/remote.h). Subscriptions become
  // RemoteInput modules in the group of their target; everything else is checked against the
  // built part by check_remote().
  static Duration duration_of(const std::string& file, const YAML::Node& v, const std::string& what) {
    Duration d;
    try {
      d = parse_duration(scalar(file, v, what));
    } catch (const std::invalid_argument& e) {
      throw ConfigError(at(file, v), what + ": " + e.what());
    }
    if (d < Duration(0) || d > std::chrono::hours(24))
      throw ConfigError(at(file, v), what + " " + format_duration(d) + " is out of range (0 .. 24 h)");
    return d;
  }
  static RemoteQos qos_of(const std::string& file, const YAML::Node& q, const std::string& what) {
    RemoteQos c;
    expect_map(file, q, what);
    check_keys(file, q, {"reliability", "history", "durability", "deadline", "liveliness"}, what);
    if (YAML::Node v = q["reliability"]) {
      std::string r = scalar(file, v, what + ".reliability");
      if (r == "reliable") c.reliable = true;
      else if (r == "best_effort") c.reliable = false;
      else throw ConfigError(at(file, v), unknown_message("reliability", r, " in " + what, "reliable, best_effort"));
    }
    if (YAML::Node v = q["history"]) {
      std::string h = scalar(file, v, what + ".history");
      if (h == "all") {
        c.keep_all = true;
      } else {
        ParamValue pv;
        std::string err = parse_param_text(ParamKind::kInt, h, pv);
        if (!err.empty() || pv.i < 1 || pv.i > 10000)
          throw ConfigError(at(file, v), what + ".history '" + h + "': expected 'all' or a depth 1..10000 (keep last N)");
        c.depth = int(pv.i);
      }
    }
    if (YAML::Node v = q["durability"]) {
      std::string r = scalar(file, v, what + ".durability");
      if (r == "volatile") c.transient_local = false;
      else if (r == "transient_local") c.transient_local = true;
      else throw ConfigError(at(file, v), unknown_message("durability", r, " in " + what, "volatile, transient_local"));
    }
    if (YAML::Node v = q["deadline"]) c.deadline = duration_of(file, v, what + ".deadline");
    if (YAML::Node v = q["liveliness"]) c.lease = duration_of(file, v, what + ".liveliness");
    return c;
  }
  static std::string topic_of(const std::string& file, const YAML::Node& e, const std::string& what) {
    if (!e["topic"]) throw ConfigError(at(file, e), what + " needs a 'topic', e.g. 'topic: grasp/plan'");
    std::string t = scalar(file, e["topic"], what + ".topic");
    if (!t.empty() && t[0] == '/') t = t.substr(1);  // a ROS name: /grasp/plan and grasp/plan are one topic
    bool ok = !t.empty() && t.back() != '/' && !(t[0] >= '0' && t[0] <= '9');
    for (size_t i = 0; ok && i < t.size(); ++i) {
      const char c = t[i];
      ok = std::isalnum(static_cast<unsigned char>(c)) || c == '_' || (c == '/' && i > 0 && t[i - 1] != '/');
    }
    if (!ok)
      throw ConfigError(at(file, e["topic"]), what + ".topic '" + t + "' is not a ROS topic name (letters, digits, '_', "
                                              "'/' between words, not starting with a digit), e.g. grasp/plan");
    return t;
  }
  static RemoteType type_of(const std::string& file, const YAML::Node& e, const std::string& what) {
    if (!e["type"]) return RemoteType::kFloat64MultiArray;
    std::string t = scalar(file, e["type"], what + ".type");
    const RemoteType* r = parse_ros_type(t);
    if (!r) throw ConfigError(at(file, e["type"]), unknown_message("topic type", t, " for " + what, known_ros_types()));
    return *r;
  }
  static void remote(Part& part, const Doc& d) {
    YAML::Node r = d.root["remote"];
    if (!r) return;
    RemoteConfig& c = part.remote_config();
    if (c.enabled) throw ConfigError(at(d.file, r), "'remote' is given twice (first at " + c.where.str() + "); give it once");
    c.enabled = true;
    c.where = at(d.file, r);
    expect_map(d.file, r, "'remote'");
    check_keys(d.file, r, {"domain", "publish", "subscribe"}, "'remote'");
    if (YAML::Node v = r["domain"]) {
      ParamValue pv;
      std::string err = parse_param_text(ParamKind::kInt, scalar(d.file, v, "remote.domain"), pv);
      if (!err.empty()) throw ConfigError(at(d.file, v), "remote.domain: " + err);
      if (pv.i < 0 || pv.i > 232) throw ConfigError(at(d.file, v), "remote.domain " + std::to_string(pv.i) + " is out of range (0..232)");
      c.domain = int(pv.i);
    }
    auto list = [&](const char* key) {
      std::vector<YAML::Node> items;
      if (YAML::Node l = r[key]) {
        if (!l.IsSequence()) throw ConfigError(at(d.file, l), std::string("remote.") + key + " must be a list of entries, e.g. '- {topic: grasp/plan, ...}'");
        for (const auto& i : l) items.push_back(i);
      }
      return items;
    };
    for (const YAML::Node& e : list("publish")) {
      RemotePublish p;
      const std::string what = "remote.publish entry";
      expect_map(d.file, e, what);
      check_keys(d.file, e, {"topic", "type", "from", "from_blackboard", "rate", "qos"}, what);
      p.where = at(d.file, e);
      for (auto it = e.begin(); it != e.end(); ++it) p.where_of[it->first.Scalar()] = at(d.file, it->second);
      if (bool(e["from"]) == bool(e["from_blackboard"]))
        throw ConfigError(p.where, what + " needs exactly one of 'from' (a vector, e.g. vision.matcher.so) and 'from_blackboard'");
      if (e["from"]) p.from = scalar(d.file, e["from"], what + ".from");
      if (e["from_blackboard"]) p.from_blackboard = scalar(d.file, e["from_blackboard"], what + ".from_blackboard");
      if (e["topic"]) {
        p.topic = topic_of(d.file, e, what);
      } else if (!p.from.empty()) {  // the channel's topic (mca/channels.h): /vision/matcher/so -> vision/matcher/so
        Endpoint ep = parse_endpoint(p.from, p.where_of["from"]);
        p.topic = vector_topic(join(ep.path, "."), ep.kind).substr(1);
      } else {
        p.topic = "blackboards/" + p.from_blackboard;
      }
      p.type = type_of(d.file, e, what);
      if (YAML::Node v = e["rate"]) {
        std::string t = scalar(d.file, v, what + ".rate");
        std::string num = t;
        if (num.size() > 2 && num.compare(num.size() - 2, 2, "Hz") == 0) num = num.substr(0, num.size() - 2);
        ParamValue pv;
        std::string err = parse_param_text(ParamKind::kDouble, num, pv);
        if (!err.empty() || !(pv.d > 0) || pv.d > 100000)
          throw ConfigError(at(d.file, v), what + ".rate '" + t + "': expected a rate like '10Hz' (0 < rate <= 100 kHz)");
        p.rate_hz = pv.d;
      }
      if (YAML::Node q = e["qos"]) p.qos = qos_of(d.file, q, what + " qos");
      for (const auto& o : c.publish)
        if (o.topic == p.topic) throw ConfigError(p.where, "rt/" + p.topic + " is published twice (first at " + o.where.str() + ")");
      c.publish.push_back(std::move(p));
    }
    for (const YAML::Node& e : list("subscribe")) {
      RemoteSubscribe s;
      const std::string what = "remote.subscribe entry";
      expect_map(d.file, e, what);
      check_keys(d.file, e, {"topic", "type", "to", "to_blackboard", "name", "group", "size", "max_age", "qos"}, what);
      s.where = at(d.file, e);
      for (auto it = e.begin(); it != e.end(); ++it) s.where_of[it->first.Scalar()] = at(d.file, it->second);
      s.topic = topic_of(d.file, e, what);
      s.type = type_of(d.file, e, what);
      if (YAML::Node v = e["qos"]) s.qos = qos_of(d.file, v, what + " qos");
      s.max_age = s.qos.deadline;
      if (YAML::Node v = e["max_age"]) s.max_age = duration_of(d.file, v, what + ".max_age");
      if (e["to_blackboard"]) {
        remote_image(part, d, e, s);
        c.subscribe.push_back(std::move(s));
        continue;
      }
      if (YAML::Node v = e["to"]) s.to = scalar(d.file, v, what + ".to");
      if (YAML::Node v = e["size"]) {
        ParamValue pv;
        std::string err = parse_param_text(ParamKind::kInt, scalar(d.file, v, what + ".size"), pv);
        if (!err.empty() || pv.i < 1 || pv.i > 1000000)
          throw ConfigError(at(d.file, v), what + ".size: expected a number of elements 1..1000000");
        s.size = int(pv.i);
      }
      if (s.to.empty() == (s.size == 0))
        throw ConfigError(s.where, what + " rt/" + s.topic + " needs exactly one of 'to' (an input, e.g. hand.matcher.si) and 'size' (with 'group')");
      s.name = s.topic.substr(s.topic.rfind('/') + 1);
      if (YAML::Node v = e["name"]) s.name = scalar(d.file, v, what + ".name");
      check_name(s.name, "subscription", s.where_of.count("name") ? s.where_of["name"] : s.where);
      std::string rel;
      if (!s.to.empty()) {
        Endpoint ep = parse_endpoint(s.to, s.where_of["to"]);
        if (ep.path.size() < 2)
          throw ConfigError(s.where_of["to"], what + ".to '" + s.to + "' must name a module inside a group, like 'hand.matcher.si'");
        s.group = ep.path[0];
        rel = s.to.substr(s.to.find('.') + 1);
      }
      if (YAML::Node v = e["group"]) s.group = scalar(d.file, v, what + ".group");
      if (s.group.empty()) throw ConfigError(s.where, what + " rt/" + s.topic + " needs a 'group' to join (it has no 'to')");
      Module* gm = part.root().child(s.group);
      if (!gm || !gm->is_group())
        throw ConfigError(s.where_of.count("group") ? s.where_of["group"] : s.where_of["to"],
                          unknown_message("group", s.group, " for the subscription rt/" + s.topic, part.root().child_names()));
      Group& g = static_cast<Group&>(*gm);
      if (g.child(s.name))
        throw ConfigError(s.where, "subscription rt/" + s.topic + ": group '" + s.group + "' already has a child '" + s.name +
                                       "'; give the subscription another 'name'");
      auto in = std::make_unique<RemoteInput>();
      in->target = rel;
      in->fixed_size = size_t(s.size);
      in->max_age = s.max_age;
      in->topic = s.topic;
      in->where = s.where;
      g.add(s.name, std::move(in), "remote.Subscription", s.where);
      c.subscribe.push_back(std::move(s));
    }
  }

  // A subscription of images into a blackboard (`to_blackboard: BOARD`, type
  // sensor_msgs/msg/Image): a remote.ImageSubscription module, the board's one writer, in the
  // entry's `group` (default: the part's only top-level group). Its loop takes the images into
  // the board: usually the group that reads them.
  static void remote_image(Part& part, const Doc& d, const YAML::Node& e, RemoteSubscribe& s) {
    const std::string what = "remote.subscribe entry";
    const std::string sub = "subscription rt/" + s.topic;
    if (e["to"])
      throw ConfigError(s.where, what + " rt/" + s.topic + " has both 'to' (a vector input) and 'to_blackboard' (an image "
                                 "board); give one of them");
    if (e["size"])
      throw ConfigError(s.where_of["size"], sub + ": 'size' is for a subscription without a target; an image's size is its "
                                            "blackboard's (width, height, format)");
    s.to_blackboard = scalar(d.file, e["to_blackboard"], what + ".to_blackboard");
    const SourceLocation bw = s.where_of["to_blackboard"];
    if (s.type != RemoteType::kImage)
      throw ConfigError(s.where_of.count("type") ? s.where_of["type"] : s.where,
                        sub + ": a blackboard receives sensor_msgs/msg/Image, not " + ros_type_name(s.type) +
                            (e["type"] ? "" : " (the default)") + "; give 'type: sensor_msgs/msg/Image'");
    BlackboardBase* b = part.blackboard(s.to_blackboard);
    if (!b) {
      std::string names;
      for (const auto& kv : part.blackboards()) names += (names.empty() ? "" : ", ") + kv.first;
      throw ConfigError(bw, unknown_message("blackboard", s.to_blackboard, " for the " + sub, names,
                                            "(none: declare it under 'blackboards:')"));
    }
    if (b->type_name() != "image")
      throw ConfigError(bw, sub + ": blackboard '" + s.to_blackboard + "' is of type '" + b->type_name() +
                                "'; images are received into image boards only");
    s.name = s.topic.substr(s.topic.rfind('/') + 1);
    if (YAML::Node v = e["name"]) s.name = scalar(d.file, v, what + ".name");
    check_name(s.name, "subscription", s.where_of.count("name") ? s.where_of["name"] : s.where);
    if (YAML::Node v = e["group"]) {
      s.group = scalar(d.file, v, what + ".group");
    } else {
      std::vector<std::string> groups;
      for (const auto& m : part.root().children())
        if (m->is_group()) groups.push_back(m->name());
      if (groups.size() != 1)
        throw ConfigError(s.where, sub + " needs a 'group' to join: the group whose loop takes the images into blackboard '" +
                                       s.to_blackboard + "' (usually the one that reads them); groups: " +
                                       (groups.empty() ? std::string("(none)") : join(groups)));
      s.group = groups[0];
    }
    Module* gm = part.root().child(s.group);
    if (!gm || !gm->is_group())
      throw ConfigError(s.where_of.count("group") ? s.where_of["group"] : s.where,
                        unknown_message("group", s.group, " for the " + sub, part.root().child_names()));
    Group& g = static_cast<Group&>(*gm);
    if (g.child(s.name))
      throw ConfigError(s.where, sub + ": group '" + s.group + "' already has a child '" + s.name +
                                     "'; give the subscription another 'name'");
    auto in = std::make_unique<RemoteBoardInput>(b->type());
    in->board = s.to_blackboard;
    in->max_age = s.max_age;
    in->topic = s.topic;
    in->where = s.where;
    in->board_where = bw;
    g.add(s.name, std::move(in), "remote.ImageSubscription", s.where);
    part.bind_blackboard(s.group + "." + s.name, "image", s.to_blackboard, bw);
  }

  // `live: {port, bind, allow_writes, rate_hz, queue_mib, max_clients}` (or `live: PORT`,
  // `live: true`); checked here, the part runner starts the server (mca/live_server.h).
  static void live(Part& part, const Doc& d) {
    YAML::Node r = d.root["live"];
    if (!r) return;
    LiveConfig& c = part.live_config();
    if (c.where.known())
      throw ConfigError(at(d.file, r), "'live' is given twice (first at " + c.where.str() + "); give it once");
    c.where = at(d.file, r);
    auto integer = [&](const YAML::Node& v, const char* key, int& out, long long lo, long long hi) {
      ParamValue pv;
      std::string err = parse_param_text(ParamKind::kInt, scalar(d.file, v, key), pv);
      if (!err.empty()) throw ConfigError(at(d.file, v), std::string(key) + ": " + err);
      if (pv.i < lo || pv.i > hi)
        throw ConfigError(at(d.file, v), std::string(key) + " " + std::to_string(pv.i) + " is out of range (" +
                                             std::to_string(lo) + ".." + std::to_string(hi) + ")");
      out = int(pv.i);
    };
    if (r.IsScalar()) {
      ParamValue pv;
      if (parse_param_text(ParamKind::kBool, r.Scalar(), pv).empty()) {
        c.enabled = pv.b;
        return;
      }
      c.enabled = true;
      integer(r, "live (a port)", c.port, 0, 65535);
      return;
    }
    expect_map(d.file, r, "'live'");
    check_keys(d.file, r, {"port", "bind", "allow_writes", "rate_hz", "queue_mib", "max_clients", "enabled"}, "'live'");
    for (auto it = r.begin(); it != r.end(); ++it) c.where_of[it->first.Scalar()] = at(d.file, it->second);
    c.enabled = true;
    auto boolean = [&](const char* key, bool& out) {
      if (YAML::Node v = r[key]) {
        ParamValue pv;
        std::string err = parse_param_text(ParamKind::kBool, scalar(d.file, v, key), pv);
        if (!err.empty()) throw ConfigError(at(d.file, v), std::string("live.") + key + ": " + err);
        out = pv.b;
      }
    };
    boolean("enabled", c.enabled);
    boolean("allow_writes", c.allow_writes);
    if (YAML::Node v = r["port"]) integer(v, "live.port", c.port, 0, 65535);
    if (YAML::Node v = r["max_clients"]) integer(v, "live.max_clients", c.max_clients, 1, 16);
    if (YAML::Node v = r["bind"]) {
      c.bind = scalar(d.file, v, "live.bind");
      if (c.bind.empty() || c.bind.find_first_not_of("0123456789abcdefABCDEF.:") != std::string::npos)
        throw ConfigError(at(d.file, v), "live.bind '" + c.bind +
                                             "' must be a numeric IPv4 or IPv6 address, like 127.0.0.1 or 0.0.0.0");
    }
    auto number = [&](const char* key, double& out, double lo, double hi) {
      if (YAML::Node v = r[key]) {
        ParamValue pv;
        std::string err = parse_param_text(ParamKind::kDouble, scalar(d.file, v, key), pv);
        if (!err.empty()) throw ConfigError(at(d.file, v), std::string("live.") + key + ": " + err);
        if (!(pv.d >= lo && pv.d <= hi))
          throw ConfigError(at(d.file, v), std::string("live.") + key + " " + format_param(pv.d) + " is out of range (" +
                                               format_param(lo) + ".." + format_param(hi) + ")");
        out = pv.d;
      }
    };
    number("rate_hz", c.rate_hz, 0.1, 1000);
    number("queue_mib", c.queue_mib, 0.0625, 1024);
  }

  static void loops(Part& part, const Doc& d) {
    YAML::Node loops = d.root["loops"];
    if (!loops) return;
    expect_map(d.file, loops, "'loops'");
    for (auto it = loops.begin(); it != loops.end(); ++it) {
      std::string n = it->first.Scalar();
      LoopConfig c = loop_config(d.file, it->second, n);
      c.where = at(d.file, it->first);
      part.add_loop(n, c);
    }
  }

  static void blackboard(Part& part, const std::string& file, const std::string& n, const SourceLocation& w,
                         const YAML::Node& b) {
    expect_map(file, b, "blackboard '" + n + "'");
    if (!b["type"]) throw ConfigError(w, "blackboard '" + n + "' needs a 'type'; known: " + Registry::instance().blackboard_names());
    std::string type = scalar(file, b["type"], "type");
    const BlackboardType* t = Registry::instance().find_blackboard(type);
    if (!t)
      throw ConfigError(at(file, b["type"]), unknown_message("blackboard type", type, " for blackboard '" + n + "'",
                                                             Registry::instance().blackboard_names()));
    BlackboardOptions opts;
    opts.board_where = w;
    for (auto o = b.begin(); o != b.end(); ++o) {
      std::string k = o->first.Scalar();
      if (k == "type") continue;
      opts.values[k] = scalar(file, o->second, "blackboard option '" + k + "'");
      opts.where[k] = at(file, o->second);
    }
    std::unique_ptr<BlackboardBase> board = t->make(n, opts);
    board->where = w;
    board->set_type_name(type);
    part.add_blackboard(std::move(board));
  }

  static void blackboards(Part& part, const Doc& d) {
    YAML::Node bbs = d.root["blackboards"];
    if (!bbs) return;
    expect_map(d.file, bbs, "'blackboards'");
    for (auto it = bbs.begin(); it != bbs.end(); ++it) {
      const YAML::Node b = it->second;  // a copy: the iterator value is a temporary
      blackboard(part, d.file, it->first.Scalar(), at(d.file, it->first), b);
    }
  }

  void groups(Part& part, const Doc& d) {
    YAML::Node groups = d.root["groups"];
    if (!groups) return;
    expect_map(d.file, groups, "'groups'");
    for (auto it = groups.begin(); it != groups.end(); ++it) {
      std::string n = it->first.Scalar();
      SourceLocation w = at(d.file, it->first);
      const YAML::Node g = it->second;  // a copy: the iterator value is a temporary
      expect_map(d.file, g, "group '" + n + "'");
      check_keys(d.file, g, {"loop", "modules", "edges", "si", "so", "ci", "co"}, "group '" + n + "'");
      std::string loop_name;
      if (YAML::Node l = g["loop"]) {
        loop_name = scalar(d.file, l, "loop");
        if (!part.loop(loop_name)) {
          std::vector<std::string> names;
          for (const auto& lp : part.loops()) names.push_back(lp->name());
          throw ConfigError(at(d.file, l), unknown_message("loop", loop_name, " for group '" + n + "'", join(names),
                                                           "(none: declare one under 'loops:')"));
        }
      } else if (part.loops().size() == 1) {
        loop_name = part.loops().front()->name();
      } else {
        throw ConfigError(w, "group '" + n + "' needs a 'loop' (the part has several loops)");
      }
      if (++modules > kMaxModules)
        throw ConfigError(w, "too many modules: a part has at most " + std::to_string(kMaxModules) + " (groups counted)");
      Group& grp = part.add_group(n, loop_name, w);
      group_body(part, d.file, g, grp);
    }
  }

  // Step: part-level parameter settings ("group.module.param": value), e.g. for included groups.
  static void part_params(Part& part, const Doc& d) {
    YAML::Node ps = d.root["params"];
    if (!ps) return;
    expect_map(d.file, ps, "'params' (group.module.param: value)");
    for (auto it = ps.begin(); it != ps.end(); ++it)
      part.set_initial_parameter(it->first.Scalar(), scalar(d.file, it->second, "a parameter value"),
                                 at(d.file, it->second), directory_of(d.file));
  }

  // The whole file set, section by section over all documents (includes first).
  std::unique_ptr<Part> build(const std::string& main_file) {
    collect(main_file, {});
    const Doc& main = docs.back();
    current = main.file;
    std::string name = "part";
    if (YAML::Node p = main.root["part"]) name = scalar(main.file, p, "part");
    auto part = std::make_unique<Part>(name);
    check_registry({});
    // Each step over every document; `current` names the file for a stray yaml-cpp exception.
    auto each = [&](const std::function<void(const Doc&)>& step) {
      for (const Doc& d : docs) {
        current = d.file;
        step(d);
      }
    };
    each([&](const Doc& d) { load_plugins(d); });
    each([&](const Doc& d) { realtime(*part, d); });
    each([&](const Doc& d) { record(*part, d); });
    each([&](const Doc& d) { live(*part, d); });
    each([&](const Doc& d) { loops(*part, d); });
    each([&](const Doc& d) { blackboards(*part, d); });
    each([&](const Doc& d) { groups(*part, d); });
    each([&](const Doc& d) {
      if (YAML::Node e = d.root["edges"]) edges(d.file, e, part->root(), "the part");
    });
    each([&](const Doc& d) { part_params(*part, d); });
    each([&](const Doc& d) { remote(*part, d); });  // after the groups: subscriptions join them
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
    std::unique_ptr<Part> part;
    try {
      part = l.build(file);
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
      check_remote(*part);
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
