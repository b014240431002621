// Config sections: a library that adds a top-level section to the part config (a recorder's
// `record:`, a live view's `live:`, remote edges' `remote:`, or a plugin's own) registers its
// parser and checker here. The loader knows no section but its own (part, include, plugins,
// realtime, loops, blackboards, groups, edges, params): it hands every registered key's value
// to its parser, with the file:line context, and lists the registered keys in its
// "unknown key" message. What a section reads is kept on the Part in an extension slot
// (Part::extension<T>()), not in a member of Part.
//
//   MCA_REGISTER_CONFIG_SECTION(record_section());  // at namespace scope, in the library
#pragma once
#include <functional>
#include <string>
#include <vector>

#include "mca/config_node.h"

namespace mca {

class Part;

struct ConfigSection {
  std::string key;      // the top-level key, "record"
  std::string library;  // who parses it, for messages ("mcakit::record")
  // When the parser runs: before the loops and groups are read (settings only), or after the
  // groups, so that it may add modules to them (remote subscriptions do).
  enum class Stage { kBeforeGroups, kAfterGroups };
  Stage stage = Stage::kBeforeGroups;
  // Called once per file that has the key (includes first, the main file last).
  std::function<void(Part& part, const ConfigNode& value)> parse;
  // Optional: checks the built part against what was parsed (after Part::build()), throwing
  // ConfigError at the section's lines.
  std::function<void(Part& part)> check;
};

// Registration (static initialisation of a library). A key registered twice is recorded as a
// conflict (Registry::conflicts) and the first one is kept.
void register_config_section(ConfigSection section);
const ConfigSection* find_config_section(const std::string& key);
std::vector<const ConfigSection*> config_sections();  // sorted by key

namespace detail {
#ifndef MCA_CONCAT
#define MCA_CONCAT_INNER(a, b) a##b
#define MCA_CONCAT(a, b) MCA_CONCAT_INNER(a, b)
#endif
struct ConfigSectionRegistrar {
  explicit ConfigSectionRegistrar(ConfigSection s) { register_config_section(std::move(s)); }
};
}  // namespace detail

#define MCA_REGISTER_CONFIG_SECTION(section)                                                   \
  namespace {                                                                                  \
  const ::mca::detail::ConfigSectionRegistrar MCA_CONCAT(mca_section_registrar_, __LINE__)(section); \
  }

}  // namespace mca
