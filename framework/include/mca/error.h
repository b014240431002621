// Errors a user can act on. Configuration problems carry the file, line and column of the
// offending key, so that every message reads like a compiler diagnostic.
#pragma once
#include <stdexcept>
#include <string>

namespace mca {

struct SourceLocation {
  std::string file;  // empty when the item was built in code, not loaded from a file
  int line = 0;      // 1-based; 0 when unknown
  int column = 0;    // 1-based; 0 when unknown
  bool known() const { return !file.empty(); }
  std::string str() const;  // "file:line:col" or "<code>"
};

// Thrown while loading, validating or building a part. what() is the full diagnostic.
class ConfigError : public std::runtime_error {
 public:
  ConfigError(const SourceLocation& where, const std::string& message);
  explicit ConfigError(const std::string& message);
  const SourceLocation& where() const { return where_; }
  const std::string& message() const { return message_; }

 private:
  SourceLocation where_;
  std::string message_;
};

// "a, b, c" of any container of strings; used by "known: ..." hints.
template <class C>
std::string join(const C& items, const char* sep = ", ") {
  std::string out;
  for (const auto& s : items) {
    if (!out.empty()) out += sep;
    out += s;
  }
  return out;
}

// The one shape of every "unknown name" diagnostic:
//   unknown <what> '<name>'<context>; known: <known>
// `context` reads like " of module 'g.m' (control.Pid)"; an empty `known` prints `none`.
std::string unknown_message(const std::string& what, const std::string& name, const std::string& context,
                            const std::string& known, const std::string& none = "(none)");

}  // namespace mca
