#include "mca/element.h"

#include "mca/module.h"

namespace mca::detail {

ElementHandle::ElementHandle(Module* owner, VectorKind kind) : vec_(&owner->vec(kind)), kind_(kind) {}

void ElementHandle::append(const std::string& block, std::vector<ElementSpec> elements) {
  const size_t n = elements.size();
  offset_ = uint32_t(vec_->add_block(block, std::move(elements)));
  size_ = uint32_t(n);
}

}  // namespace mca::detail
