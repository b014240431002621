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

void DataVector::declare(std::vector<ElementSpec> elements) {
  if (frozen_) throw std::logic_error("DataVector::declare after configuration");
  specs_.clear();
  values_.clear();
  blocks_.clear();
  // Checked with a set (a long interface list is not a quadratic scan), then appended.
  std::unordered_set<std::string_view> seen;
  for (const auto& e : elements) {
    if (e.name.empty()) throw std::invalid_argument("data vector element without a name");
    if (!seen.insert(e.name).second) throw std::invalid_argument("element '" + e.name + "' is declared twice");
  }
  specs_.reserve(elements.size());
  values_.reserve(elements.size());
  for (auto& e : elements) {
    values_.push_back(e.default_value);
    specs_.push_back(std::move(e));
  }
}

size_t DataVector::add(ElementSpec element) {
  if (frozen_) throw std::logic_error("DataVector::add after configuration");
  if (element.name.empty()) throw std::invalid_argument("data vector element without a name");
  if (find(element.name))
    throw std::invalid_argument("element '" + element.name + "' is declared twice");
  values_.push_back(element.default_value);
  specs_.push_back(std::move(element));
  return specs_.size() - 1;
}

size_t DataVector::add_block(const std::string& name, std::vector<ElementSpec> elements) {
  const size_t first = values_.size(), n = elements.size();
  for (auto& e : elements) add(std::move(e));
  if (!name.empty() && n > 1) blocks_.push_back(BlockSpec{name, first, n});
  return first;
}

std::optional<size_t> DataVector::find(std::string_view name) const {
  for (size_t i = 0; i < specs_.size(); ++i)
    if (specs_[i].name == name) return i;
  return std::nullopt;
}

std::string DataVector::names() const {
  if (specs_.empty()) return "(none: the vector is empty)";
  std::string s;
  for (const auto& e : specs_) {
    if (!s.empty()) s += ", ";
    s += e.name;
  }
  return s;
}

void DataVector::reset_to_defaults() {
  for (size_t i = 0; i < specs_.size(); ++i) values_[i] = specs_[i].default_value;
  changed_ = true;
}

}  // namespace mca
