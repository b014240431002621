// Internal to the framework library: what the config loader's files share (config.cpp reads
// the file set and runs the steps, config_text.cpp turns a file into one YAML document,
// config_graph.cpp reads loops, blackboards, groups, modules and edges).
#pragma once
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include "config_yaml.h"
#include "mca/error.h"
#include "mca/part.h"
#include "mca/registry.h"
#include "mca/time.h"

namespace mca::config_detail {

// Limits of what a config may ask for (docs/configuration.md, "Limits"): a hostile or broken file ends in a
// ConfigError, never in an exhausted machine.
inline constexpr std::uintmax_t kMaxFileBytes = 16u << 20;  // one config file
inline constexpr size_t kMaxFiles = 256;                    // files of a part, includes counted
inline constexpr size_t kMaxYamlNodes = 1000000;            // nodes of one file, aliases expanded
inline constexpr size_t kMaxDepth = 100;                    // nesting of lists and mappings
inline constexpr size_t kMaxModules = 10000;                // modules and groups of a part
inline constexpr size_t kMaxEdges = 100000;                 // edges of a part
inline constexpr size_t kMaxInterfaceElements = 10000;      // elements of one interface list
inline constexpr Duration kMaxLoopPeriod = std::chrono::hours(1);


// A config file as text (regular files of a sane size; CR-only and CRLF line endings become
// LF). Every problem is a ConfigError at `from` (the include line) or at the file itself.
std::string read_config_text(const std::string& file, const SourceLocation& from);
// `text` (the contents of `file`) as one YAML document, after a first pass over the parser's
// events: duplicate keys, keys that are not single values, nesting depth, the size with
// aliases expanded, a second document. Throws ConfigError at the place.
YAML::Node parse_config_text(const std::string& file, const std::string& text, const std::string& what = "a config file");

struct Doc {
  std::string file;
  YAML::Node root;
};

// The checked readers every step uses (each throws ConfigError at the node).
struct Reader {
  static SourceLocation at(const std::string& file, const YAML::Node& n) { return yaml_location(file, n); }

  // Two libraries registering one type name is an error, never a silent replacement.
  static void check_registry(const Registry& registry, const SourceLocation& where) {
    const auto& c = registry.conflicts();
    if (!c.empty()) throw ConfigError(where, join(c, "; "));
  }

  static std::string kind_of(const YAML::Node& n) { return yaml_kind(n); }

  static void expect_map(const std::string& file, const YAML::Node& n, const std::string& what) {
    if (!n.IsMap()) throw ConfigError(at(file, n), what + " must be a mapping (key: value), got " + kind_of(n));
  }

  static std::string scalar(const std::string& file, const YAML::Node& n, const std::string& what) {
    if (!n.IsScalar()) throw ConfigError(at(file, n), what + " must be a single value, got " + kind_of(n));
    return n.Scalar();
  }

  static void check_keys(const std::string& file, const YAML::Node& map, const std::vector<std::string>& known,
                         const std::string& what) {
    ConfigNodeAccess::make(file, map).check_keys(known, what);
  }

};

// The part's graph: loops, blackboards, groups with their modules and edges, part-level
// params. Counts modules and edges of the whole part against the limits.
struct GraphReader : Reader {
  size_t modules = 0, edge_count = 0;  // against kMaxModules, kMaxEdges
  static LoopConfig loop_config(const std::string& file, const YAML::Node& n, const std::string& name);
  static std::vector<ElementSpec> interface(const std::string& file, const YAML::Node& n, const std::string& what);
  void edges(const std::string& file, const YAML::Node& n, Group& g, const std::string& what);
  void group_body(Part& part, const std::string& file, const YAML::Node& n, Group& g);
  static void loops(Part& part, const Doc& d);
  static void blackboard(Part& part, const std::string& file, const std::string& n, const SourceLocation& w,
                         const YAML::Node& b);
  static void blackboards(Part& part, const Doc& d);
  void groups(Part& part, const Doc& d);
  static void part_params(Part& part, const Doc& d);
};

}  // namespace mca::config_detail
