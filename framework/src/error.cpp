#include "mca/error.h"

namespace mca {

std::string SourceLocation::str() const {
  if (file.empty()) return "<code>";
  std::string s = file;
  if (line > 0) s += ":" + std::to_string(line);
  if (column > 0) s += ":" + std::to_string(column);
  return s;
}

ConfigError::ConfigError(const SourceLocation& where, const std::string& message)
    : std::runtime_error(where.str() + ": " + message), where_(where), message_(message) {}

ConfigError::ConfigError(const std::string& message)
    : std::runtime_error(message), message_(message) {}

std::string unknown_message(const std::string& what, const std::string& name, const std::string& context,
                            const std::string& known, const std::string& none) {
  return "unknown " + what + " '" + name + "'" + context + "; known: " + (known.empty() ? none : known);
}

}  // namespace mca
