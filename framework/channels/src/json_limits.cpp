#include "mca/json_limits.h"

namespace mca {

bool json_too_deep(std::string_view text, int limit) {
  int depth = 0;
  bool quoted = false, escaped = false;
  for (char c : text) {
    if (quoted) {
      if (escaped) escaped = false;
      else if (c == '\\') escaped = true;
      else if (c == '"') quoted = false;
      continue;
    }
    if (c == '"') quoted = true;
    else if ((c == '[' || c == '{') && ++depth > limit) return true;
    else if (c == ']' || c == '}') --depth;
  }
  return false;
}

}  // namespace mca
