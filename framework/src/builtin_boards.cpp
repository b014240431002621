// The `doubles` blackboard type every part has: std::vector<double> of a fixed size.
#include <vector>

#include "mca/registry.h"

namespace mca {
namespace {

std::unique_ptr<BlackboardBase> make_doubles(const std::string& name, BlackboardOptions& o) {
  const double n = o.take_number("size", 0);
  o.reject_unknown(name, {"type", "size"});
  if (n < 0 || n != double(size_t(n)))
    throw ConfigError(o.board_where, "doubles blackboard '" + name + "' needs an integer 'size' >= 0");
  return std::make_unique<Blackboard<std::vector<double>>>(name, [=](std::vector<double>& v) { v.assign(size_t(n), 0.0); });
}

const detail::BlackboardRegistrar doubles_reg(BlackboardType{
    "doubles", "std::vector<double>; option: size", std::type_index(typeid(std::vector<double>)), &make_doubles});

}  // namespace
}  // namespace mca
