#include "mca/blackboard.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>

#include "mca/module.h"
#include "module_state.h"

namespace mca {

BlackboardPortBase::BlackboardPortBase(Module* owner, std::string port, std::type_index type, bool writer,
                                       bool required, std::string description)
    : owner_(owner),
      name_(std::move(port)),
      type_(type),
      writer_(writer),
      required_(required),
      description_(std::move(description)) {
  if (owner_) detail::ModuleState::add_port(*owner_, this);
}

std::string BlackboardOptions::take(const std::string& key, const std::string& fallback) {
  auto it = values.find(key);
  if (it == values.end()) return fallback;
  std::string v = it->second;
  values.erase(it);
  return v;
}

double BlackboardOptions::take_number(const std::string& key, double fallback) {
  auto w = where.count(key) ? where.at(key) : board_where;
  std::string s = take(key, "");
  if (s.empty()) return fallback;
  char* end = nullptr;
  errno = 0;
  double v = std::strtod(s.c_str(), &end);
  if (*end != '\0') throw ConfigError(w, "blackboard option '" + key + "' expects a number, got '" + s + "'");
  if (std::isnan(v)) throw ConfigError(w, "blackboard option '" + key + "' expects a number, got '" + s + "': not a number");
  if (std::isinf(v) || (errno == ERANGE && std::fabs(v) > 1.0))
    throw ConfigError(w, "blackboard option '" + key + "' is too large: '" + s + "'");
  return v;
}

void BlackboardOptions::reject_unknown(const std::string& board_name, const std::vector<std::string>& known) const {
  for (const auto& kv : values) {
    if (kv.first == "type" || kv.first == "slots") continue;
    auto w = where.count(kv.first) ? where.at(kv.first) : board_where;
    throw ConfigError(w, "unknown option '" + kv.first + "' for blackboard '" + board_name + "'; known: " + join(known));
  }
}

}  // namespace mca
