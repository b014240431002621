// Reading and checking a launch file (launch_file.h).
#include "launch_file.h"

#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <regex>
#include <sstream>

#include "mca/error.h"
#include "mca/internal/yaml_events.h"
#include "mca/paths.h"
#include "mca/yaml_document.h"

namespace fs = std::filesystem;

namespace mca::tool {
namespace {

constexpr size_t kMaxParts = 64;

// The YAML syntax error of `text`, if it has one (the parser's own depth guard included).
std::optional<YAML::Exception> syntax_error(const std::string& text) {
  try {
    std::istringstream in(text);
    YAML::Parser parser(in);
    internal::DocumentStart first;  // the document and what follows (bounded: some broken input never ends the stream)
    if (parser.HandleNextDocument(first)) (void)internal::next_document(parser);
  } catch (const YAML::DeepRecursion&) {
    return std::nullopt;  // nesting, not syntax: the checker's message says it better
  } catch (const YAML::Exception& e) {
    return e;
  }
  return std::nullopt;
}

constexpr std::uintmax_t kMaxLaunchFileBytes = 1u << 20;

// Reads and checks a launch file; every error a ConfigError at file:line:column.
class LaunchLoader {
 public:
  LaunchLoader(std::string file, std::string self) : file_(std::move(file)), self_(std::move(self)) {
    dir_ = resolve_relative(directory_of(file_), "");
  }

  LaunchFile load() {
    YAML::Node root = parse(read());
    LaunchFile lf;
    lf.file = file_;
    if (root.IsNull()) throw ConfigError(SourceLocation{file_, 1, 1}, "the file is empty; expected 'launch:' with 'parts:'");
    keys(root, {"launch"}, "a launch file", "the top level of a launch file");
    YAML::Node l = root["launch"];
    if (!l) throw ConfigError(at(root), "a launch file needs 'launch:' (with 'parts:')");
    keys(l, {"env", "grace", "parts"}, "'launch'", "'launch'");
    if (YAML::Node g = l["grace"]) lf.grace = duration(g, "'grace'");
    if (YAML::Node e = l["env"]) {
      keys(e, {}, "", "'env'");
      static const std::regex kName("[A-Za-z_][A-Za-z0-9_]*");
      for (auto it = e.begin(); it != e.end(); ++it) {
        const std::string k = it->first.Scalar();
        if (!std::regex_match(k, kName))
          throw ConfigError(at(it->first), "'" + k + "' is not an environment variable name (letters, digits, '_')");
        lf.env.emplace_back(k, expand(it->second, "the value of " + k));
      }
    }
    YAML::Node ps = l["parts"];
    if (!ps) throw ConfigError(at(l), "'launch' needs 'parts:', a list of {name, config | exec, ...}");
    if (!ps.IsSequence()) throw ConfigError(at(ps), "'parts' must be a list of {name, config | exec, ...}, got " + kind(ps));
    if (ps.size() == 0) throw ConfigError(at(ps), "'parts' is empty; list at least one {name, config | exec, ...}");
    if (ps.size() > kMaxParts) throw ConfigError(at(ps), "more than " + std::to_string(kMaxParts) + " parts");
    std::map<std::string, std::pair<size_t, int>> names;  // name -> index, line
    for (const auto& p : ps) lf.parts.push_back(part(p, names));
    return lf;
  }

 private:
  SourceLocation at(const YAML::Node& n) const {
    const YAML::Mark m = n.Mark();
    return m.line < 0 ? SourceLocation{file_, 0, 0} : SourceLocation{file_, m.line + 1, m.column + 1};
  }
  static std::string kind(const YAML::Node& n) {
    if (n.IsMap()) return "a mapping";
    if (n.IsSequence()) return "a list";
    if (n.IsScalar()) return "'" + n.Scalar() + "'";
    return "nothing";
  }

  std::string read() const {
    const SourceLocation here{file_, 0, 0};
    std::error_code ec;
    if (!fs::exists(file_, ec)) throw ConfigError(here, "launch file '" + file_ + "' does not exist");
    if (!fs::is_regular_file(file_, ec)) throw ConfigError(here, "launch file '" + file_ + "' is not a regular file");
    if (fs::file_size(file_, ec) > kMaxLaunchFileBytes)
      throw ConfigError(here, "launch file '" + file_ + "' is larger than 1 MiB; a launch file is far smaller");
    std::ifstream in(file_, std::ios::binary);
    std::stringstream text;
    text << in.rdbuf();
    if (!in) throw ConfigError(here, "cannot read launch file '" + file_ + "'");
    return text.str();
  }
  // Under the part loader's limits (depth, aliases expanded, one document).
  YAML::Node parse(const std::string& text) const {
    try {
      return parse_yaml_document(file_, text, "a launch file");
    } catch (const ConfigError&) {
      // a broken file is said as such first, whatever its events showed before the break
      if (std::optional<YAML::Exception> e = syntax_error(text))
        throw ConfigError(SourceLocation{file_, e->mark.line + 1, e->mark.column + 1}, "YAML syntax error: " + e->msg);
      throw;
    } catch (const YAML::Exception& e) {
      throw ConfigError(SourceLocation{file_, e.mark.line + 1, e.mark.column + 1}, "YAML syntax error: " + e.msg);
    }
  }

  // `n` must be a mapping whose keys are single values, each once; with `known` non-empty,
  // each one of `known`.
  void keys(const YAML::Node& n, const std::vector<std::string>& known, const std::string& context, const std::string& what) const {
    if (!n.IsMap()) throw ConfigError(at(n), what + " must be a mapping (key: value), got " + kind(n));
    std::map<std::string, int> seen;
    for (auto it = n.begin(); it != n.end(); ++it) {
      if (!it->first.IsScalar()) throw ConfigError(at(it->first), "a key must be a single value, not " + kind(it->first));
      const std::string k = it->first.Scalar();
      auto ins = seen.emplace(k, at(it->first).line);
      if (!ins.second)
        throw ConfigError(at(it->first), "duplicate key '" + k + "' (first at line " + std::to_string(ins.first->second) +
                                              "); a key may appear once in a mapping");
      if (!known.empty() && std::find(known.begin(), known.end(), k) == known.end())
        throw ConfigError(at(it->first), unknown_message("key", k, " in " + context, join(known)));
    }
  }

  std::string scalar(const YAML::Node& n, const std::string& what) const {
    if (!n.IsScalar()) throw ConfigError(at(n), what + " must be a single value, got " + kind(n));
    return n.Scalar();
  }
  // A value with ${dir} (the launch file's folder) replaced; any other ${...} is an error.
  std::string expand(const YAML::Node& n, const std::string& what) const {
    std::string s = scalar(n, what), out;
    for (size_t i = 0; i < s.size(); ++i) {
      if (s.compare(i, 2, "${") != 0) {
        out += s[i];
        continue;
      }
      const size_t end = s.find('}', i);
      const std::string var = s.substr(i, end == std::string::npos ? std::string::npos : end - i + 1);
      if (var != "${dir}") throw ConfigError(at(n), unknown_message("variable", var, " in " + what, "${dir} (the launch file's folder)"));
      out += dir_;
      i = end;
    }
    return out;
  }
  bool boolean(const YAML::Node& n, const std::string& what) const {
    const std::string s = scalar(n, what);
    if (s == "true") return true;
    if (s == "false") return false;
    throw ConfigError(at(n), what + " must be true or false, got '" + s + "'");
  }
  Duration duration(const YAML::Node& n, const std::string& what) const {
    const std::string s = scalar(n, what);
    Duration d;
    try {
      d = parse_duration(s);
    } catch (const std::exception& e) {
      throw ConfigError(at(n), "bad duration " + what + " '" + s + "': " + e.what());
    }
    if (d < Duration(0) || d > std::chrono::hours(1))
      throw ConfigError(at(n), what + " '" + s + "' is out of range (0 to 1 h)");
    return d;
  }
  std::vector<std::string> list(const YAML::Node& n, const std::string& what) const {
    if (!n.IsSequence()) throw ConfigError(at(n), what + " must be a list, e.g. [--duration, 6s], got " + kind(n));
    std::vector<std::string> out;
    for (const auto& i : n) out.push_back(expand(i, "an item of " + what));
    return out;
  }
  // An existing file named in the launch file, as an absolute path.
  std::string existing(const YAML::Node& n, const std::string& path, const std::string& what) const {
    const std::string abs = resolve_relative(path, dir_);
    std::error_code ec;
    if (!fs::exists(abs, ec)) throw ConfigError(at(n), what + " '" + abs + "' does not exist");
    if (fs::is_directory(abs, ec)) throw ConfigError(at(n), what + " '" + abs + "' is a directory, not a file");
    return abs;
  }

  LaunchPart part(const YAML::Node& p, std::map<std::string, std::pair<size_t, int>>& names) const {
    const bool named = p.IsMap() && p["name"] && p["name"].IsScalar();
    keys(p, {"name", "config", "exec", "args", "required", "respawn", "respawn_limit", "respawn_delay", "ready", "after"},
         named ? "part '" + p["name"].Scalar() + "'" : "a part", "an item of 'parts'");
    LaunchPart lp;
    if (!p["name"]) throw ConfigError(at(p), "a part needs a 'name' (its lines are prefixed with [name])");
    lp.name = scalar(p["name"], "'name'");
    static const std::regex kPartName("[A-Za-z0-9_.-]+");
    if (!std::regex_match(lp.name, kPartName))
      throw ConfigError(at(p["name"]), "part name '" + lp.name + "' must be letters, digits, '_', '-' or '.'");
    auto dup = names.find(lp.name);
    if (dup != names.end())
      throw ConfigError(at(p["name"]), "duplicate part name '" + lp.name + "' (first at line " + std::to_string(dup->second.second) + ")");
    const std::string ctx = "part '" + lp.name + "'";
    if (p["config"] && p["exec"]) throw ConfigError(at(p["exec"]), ctx + ": 'config' and 'exec' exclude each other; give one");
    if (YAML::Node c = p["config"]) {
      lp.argv = {self_, "run", existing(c, expand(c, "'config'"), "config file of " + ctx)};
      lp.ready = "mca: running";
    } else if (YAML::Node e = p["exec"]) {
      lp.argv = list(e, "'exec' of " + ctx);
      if (lp.argv.empty()) throw ConfigError(at(e), "'exec' of " + ctx + " is empty; expected [program, args...]");
      if (lp.argv[0].find('/') == std::string::npos)
        lp.use_path = true;
      else
        lp.argv[0] = existing(e, lp.argv[0], "program of " + ctx);
    } else {
      throw ConfigError(at(p), ctx + " needs 'config' (a part config, run as `mca run CONFIG`) or 'exec' ([program, args...])");
    }
    if (YAML::Node a = p["args"]) {
      auto args = list(a, "'args' of " + ctx);
      lp.argv.insert(lp.argv.end(), args.begin(), args.end());
    }
    if (YAML::Node n = p["required"]) lp.required = boolean(n, "'required' of " + ctx);
    if (YAML::Node n = p["respawn"]) lp.respawn = boolean(n, "'respawn' of " + ctx);
    if (YAML::Node n = p["respawn_limit"]) {
      const std::string s = scalar(n, "'respawn_limit'");
      if (s.empty() || s.size() > 4 || s.find_first_not_of("0123456789") != std::string::npos || std::stoi(s) > 1000)
        throw ConfigError(at(n), "'respawn_limit' of " + ctx + " must be a whole number from 0 to 1000, got '" + s + "'");
      lp.respawn_limit = std::stoi(s);
    }
    if (YAML::Node n = p["respawn_delay"]) lp.respawn_delay = duration(n, "'respawn_delay' of " + ctx);
    if ((p["respawn_limit"] || p["respawn_delay"]) && !lp.respawn)
      throw ConfigError(at(p["respawn_limit"] ? p["respawn_limit"] : p["respawn_delay"]),
                        ctx + ": 'respawn_limit' and 'respawn_delay' need 'respawn: true'");
    if (YAML::Node n = p["ready"]) lp.ready = scalar(n, "'ready' of " + ctx);
    if (YAML::Node a = p["after"]) {
      if (!a.IsSequence()) throw ConfigError(at(a), "'after' of " + ctx + " must be a list of part names, e.g. [hand], got " + kind(a));
      for (const auto& i : a) {
        const std::string dep = scalar(i, "an item of 'after' of " + ctx);
        auto d = names.find(dep);
        if (d == names.end()) {
          std::vector<std::string> earlier;
          for (const auto& kv : names) earlier.push_back(kv.first);
          throw ConfigError(at(i), unknown_message("part", dep, " in 'after' of " + ctx + " (a part listed before it)", join(earlier)));
        }
        lp.after.push_back(d->second.first);
      }
    }
    names.emplace(lp.name, std::make_pair(names.size(), at(p["name"]).line));
    return lp;
  }

  std::string file_, self_, dir_;
};

}  // namespace

LaunchFile load_launch_file(const std::string& file, const std::string& self) { return LaunchLoader(file, self).load(); }

// A word as a POSIX shell reads it back (for --dry-run and the start lines).
std::string quoted(const std::string& s) {
  if (!s.empty() && s.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_-./=:,+@%") == std::string::npos)
    return s;
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}
std::string command_line(const std::vector<std::string>& argv) {
  std::string out;
  for (const auto& a : argv) out += (out.empty() ? "" : " ") + quoted(a);
  return out;
}

}  // namespace mca::tool
