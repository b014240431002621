// Loading a part from YAML (see README, "Configuration"). One file describes a part and
// may include others. Every error is a ConfigError naming file, line, column, the key and
// what was expected or which names exist.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "mca/part.h"

namespace mca {

class Registry;

struct LoadOptions {
  std::vector<std::string> sets;  // "group.module.param=value", applied after the file's values
  bool build = true;              // call Part::build() (validate, configure, order)
  // The module, blackboard and section types to build from; nullptr: the process-wide
  // registry (Registry::instance(), what libraries and plugins register into).
  const Registry* registry = nullptr;
  // The main config's YAML text, when it is not read from `file` (bindings, tests): `file` then
  // only names it in messages ("<yaml>", say), and its relative paths are taken against the
  // current directory (the directory of a bare name). Includes are still read from files.
  const std::string* text = nullptr;
};

// Loads (and by default builds) the part described by `file`. Throws ConfigError naming
// file, line and column. Relative paths in a file (includes, plugins, module file
// parameters) are taken relative to that file's directory; --set values relative to the
// current directory (mca/paths.h).
std::unique_ptr<Part> load_part(const std::string& file, const LoadOptions& options = {});

}  // namespace mca
