// ConfigNode: one value of a loaded config file (a mapping, a list, a single value or
// nothing) with its file:line:column, and checked readers that throw ConfigError there with
// a message naming what was expected. The loader hands one to every config section
// (mca/config_section.h), so that a feature library parses its own section without seeing
// the YAML library and every error reads the same.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "mca/error.h"
#include "mca/time.h"

namespace mca {

class ConfigNode {
 public:
  ConfigNode();  // an absent value: operator bool is false
  ~ConfigNode();
  ConfigNode(const ConfigNode&);
  ConfigNode& operator=(const ConfigNode&);

  explicit operator bool() const;  // present in the file (even when its value is empty)
  bool is_map() const;
  bool is_list() const;
  bool is_scalar() const;
  bool is_null() const;
  const std::string& file() const;
  SourceLocation where() const;    // file:line:column of the value
  std::string kind() const;        // "a mapping", "a list", "'text'", "nothing" for messages

  // A mapping's value of `key` (absent when there is none or this is no mapping).
  ConfigNode operator[](const std::string& key) const;
  struct Entry;
  std::vector<Entry> entries() const;   // a mapping's keys and values, in file order
  std::vector<ConfigNode> items() const;  // a list's items; a single value is a list of one

  // Checked readers; `what` names the value in messages ("live.port").
  void expect_map(const std::string& what) const;
  // Every key of this mapping must be one of `known` ("unknown key 'x' in <what>; known: ...").
  void check_keys(const std::vector<std::string>& known, const std::string& what) const;
  std::string scalar(const std::string& what) const;
  bool boolean(const std::string& what) const;                        // true/false/yes/no/on/off/1/0
  double number(const std::string& what, double lo, double hi) const;  // a finite number in [lo, hi]
  long long integer(const std::string& what, long long lo, long long hi) const;
  // "5ms", "2 s" in [lo, hi]; `range` is how the bounds read in the message ("1 ms .. 1 h").
  Duration duration(const std::string& what, Duration lo, Duration hi, const std::string& range = "") const;
  // A path, relative ones taken against the directory of this value's file (mca/paths.h).
  std::string path(const std::string& what) const;

  struct Impl;

 private:
  explicit ConfigNode(std::shared_ptr<const Impl> impl);
  friend struct ConfigNodeAccess;
  std::shared_ptr<const Impl> impl_;
};

struct ConfigNode::Entry {
  std::string key;
  SourceLocation key_where;
  ConfigNode value;
};

}  // namespace mca
