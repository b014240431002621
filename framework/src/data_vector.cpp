#include "mca/data_vector.h"

#include <stdexcept>
#include <string_view>
#include <unordered_set>

namespace mca {

const char* to_string(VectorKind k) {
  switch (k) {
    case VectorKind::kSI: return "si";
    case VectorKind::kSO: return "so";
    case VectorKind::kCI: return "ci";
    case VectorKind::kCO: return "co";
  }
  return "?";
}

std::optional<VectorKind> parse_vector_kind(std::string_view s) {
  if (s == "si") return VectorKind::kSI;
  if (s == "so") return VectorKind::kSO;
  if (s == "ci") return VectorKind::kCI;
  if (s == "co") return VectorKind::kCO;
  return std::nullopt;
}

namespace detail {
void index_out_of_range(size_t i, size_t size, const char* what) {
  throw std::out_of_range(std::string(what) + " index " + std::to_string(i) + " out of range (size " +
                          std::to_string(size) + ")");
}
}  // namespace detail

DataVector::Meta& DataVector::meta() {
  if (!meta_) meta_ = std::make_unique<Meta>();
  return *meta_;
}

const std::vector<ElementSpec>& DataVector::elements() const {
  static const std::vector<ElementSpec> none;
  return meta_ ? meta_->specs : none;
}

const std::vector<BlockSpec>& DataVector::blocks() const {
  static const std::vector<BlockSpec> none;
  return meta_ ? meta_->blocks : none;
}

void DataVector::declare(std::vector<ElementSpec> elements) {
  if (frozen_) throw std::logic_error("DataVector::declare after configuration");
  Meta& m = meta();
  m.specs.clear();
  m.own.clear();
  m.blocks.clear();
  // Checked with a set (a long interface list is not a quadratic scan), then appended.
  std::unordered_set<std::string_view> seen;
  for (const auto& e : elements) {
    if (e.name.empty()) throw std::invalid_argument("data vector element without a name");
    if (!seen.insert(e.name).second) throw std::invalid_argument("element '" + e.name + "' is declared twice");
  }
  m.specs.reserve(elements.size());
  m.own.reserve(elements.size());
  for (auto& e : elements) {
    m.own.push_back(e.default_value);
    m.specs.push_back(std::move(e));
  }
  data_ = m.own.data();
  size_ = uint32_t(m.own.size());
}

size_t DataVector::add(ElementSpec element) {
  if (frozen_) throw std::logic_error("DataVector::add after configuration");
  if (element.name.empty()) throw std::invalid_argument("data vector element without a name");
  if (find(element.name))
    throw std::invalid_argument("element '" + element.name + "' is declared twice");
  Meta& m = meta();
  m.own.push_back(element.default_value);
  m.specs.push_back(std::move(element));
  data_ = m.own.data();
  size_ = uint32_t(m.own.size());
  return m.specs.size() - 1;
}

size_t DataVector::add_block(const std::string& name, std::vector<ElementSpec> elements) {
  const size_t first = size_, n = elements.size();
  for (auto& e : elements) add(std::move(e));
  if (!name.empty() && n > 1) meta().blocks.push_back(BlockSpec{name, first, n});
  return first;
}

void DataVector::relocate(double* dst) {
  if (!frozen_) throw std::logic_error("DataVector::relocate before the layout is frozen");
  for (size_t i = 0; i < size_; ++i) dst[i] = data_[i];
  data_ = dst;
  if (meta_) std::vector<double>().swap(meta_->own);
}

std::optional<size_t> DataVector::find(std::string_view name) const {
  if (!meta_) return std::nullopt;
  const auto& specs = meta_->specs;
  for (size_t i = 0; i < specs.size(); ++i)
    if (specs[i].name == name) return i;
  return std::nullopt;
}

std::string DataVector::names() const {
  if (size_ == 0) return "(none: the vector is empty)";
  std::string s;
  for (const auto& e : meta_->specs) {
    if (!s.empty()) s += ", ";
    s += e.name;
  }
  return s;
}

double DataVector::at(std::string_view name) const {
  if (auto i = find(name)) return data_[*i];
  throw std::out_of_range("no element '" + std::string(name) + "' in this vector; known: " + names());
}

void DataVector::reset_to_defaults() {
  for (size_t i = 0; i < size_; ++i) data_[i] = meta_->specs[i].default_value;
  changed_ = true;
}

}  // namespace mca
