// The `doubles` blackboard type every part has: std::vector<double> of a fixed size.
#include <cmath>
#include <vector>

#include "mca/registry.h"

namespace mca {
namespace {

constexpr size_t kMaxDoublesSize = size_t(1) << 23;  // 64 MiB of doubles in each slot

std::unique_ptr<BlackboardBase> make_doubles(const std::string& name, BlackboardOptions& o) {
  const SourceLocation w = o.where.count("size") ? o.where.at("size") : o.board_where;
  const double n = o.take_number("size", 0);
  o.reject_unknown(name, {"type", "size"});
  // Compared as doubles before any conversion: a size of 1e19 or NaN never becomes a size_t.
  if (!(n >= 0) || n != std::floor(n))
    throw ConfigError(w, "doubles blackboard '" + name + "' needs an integer 'size' >= 0");
  if (n > double(kMaxDoublesSize))
    throw ConfigError(w, "doubles blackboard '" + name + "' size " + format_param(n) + " is too large (at most " +
                             std::to_string(kMaxDoublesSize) + " = 64 MiB a slot)");
  return std::make_unique<Blackboard<std::vector<double>>>(name, [=](std::vector<double>& v) { v.assign(size_t(n), 0.0); });
}

const detail::BlackboardRegistrar doubles_reg(BlackboardType{
    "doubles", "std::vector<double>; option: size", std::type_index(typeid(std::vector<double>)), &make_doubles});

}  // namespace
}  // namespace mca
