// Loading a part from YAML (see README, "Configuration"). One file describes a part and
// may include others. Every error is a ConfigError naming file, line, column, the key and
// what was expected or which names exist.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "mca/part.h"

namespace mca {

struct LoadOptions {
  std::vector<std::string> sets;  // "group.module.param=value", applied after the file's values
  bool build = true;              // call Part::build() (validate, configure, order)
};

// Throws ConfigError. Relative paths in the file (includes, plugins) are taken relative to it.
std::unique_ptr<Part> load_part(const std::string& file, const LoadOptions& options = {});

// Directory of the project's sources (for default configs), as compiled in.
std::string source_dir();
// `path` as given if it exists, else relative to source_dir() if that exists, else as given.
std::string resolve_data_path(const std::string& path);

}  // namespace mca
