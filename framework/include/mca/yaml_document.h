// One YAML file read as the part's config loader reads its own: duplicate keys, keys that are
// not single values, nesting deeper than 100 levels, more than a million values with aliases
// expanded (an alias bomb) and a second document are refused with a ConfigError at file:line,
// before anything is built. For the project's other YAML files (launch files).
#pragma once
#include <string>

namespace YAML {
class Node;
}

namespace mca {

// `text` (the contents of `file`) as one checked document; `what` names the file's kind in
// the messages ("a launch file").
YAML::Node parse_yaml_document(const std::string& file, const std::string& text, const std::string& what);

}  // namespace mca
