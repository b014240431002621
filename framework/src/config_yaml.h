// Internal to the framework library: the YAML side of mca::ConfigNode, for the loader.
#pragma once
#include <yaml-cpp/yaml.h>

#include <string>

#include "mca/config_node.h"

namespace mca {

struct ConfigNode::Impl {
  std::string file;
  YAML::Node node;  // read through const references only (a non-const [] inserts)
};

struct ConfigNodeAccess {
  static ConfigNode make(const std::string& file, const YAML::Node& n);
  static const YAML::Node* yaml(const ConfigNode& c);  // nullptr when absent
};

// file:line:column of `n` (file:0:0 when the node has no mark).
SourceLocation yaml_location(const std::string& file, const YAML::Node& n);
std::string yaml_kind(const YAML::Node& n);  // "a mapping", "a list", "'text'", "nothing"

}  // namespace mca
