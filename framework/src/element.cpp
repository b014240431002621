#include "mca/element.h"

#include "mca/module.h"

#include <stdexcept>

namespace mca::detail {

ElementHandle::ElementHandle(Module* owner, VectorKind kind) : vec_(&owner->vec(kind)), kind_(kind) {}

void ElementHandle::append(const std::string& block, std::vector<ElementSpec> elements) {
  const size_t n = elements.size();
  try {
    offset_ = uint32_t(vec_->add_block(block, std::move(elements)));
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string(to_string(kind_)) + ": " + e.what());
  }
  size_ = uint32_t(n);
}

}  // namespace mca::detail
