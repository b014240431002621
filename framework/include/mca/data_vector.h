// DataVector: one of a module's four value vectors (SI, SO, CI, CO). A fixed number of
// contiguous doubles, each element declared with a name, unit and default. Modules index
// it with their own enum constants; configs and tools use the names. A changed flag tells
// edges and the receiving module whether anything new arrived.
#pragma once
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace mca {

// The four vectors of every module. Sensor data flows up (SI -> sense() -> SO), commands
// flow down (CI -> control() -> CO).
enum class VectorKind : unsigned char { kSI = 0, kSO = 1, kCI = 2, kCO = 3 };
inline constexpr int kVectorKinds = 4;
const char* to_string(VectorKind k);  // "si", "so", "ci", "co"
std::optional<VectorKind> parse_vector_kind(std::string_view s);
inline bool is_sense_side(VectorKind k) { return k == VectorKind::kSI || k == VectorKind::kSO; }
inline bool is_output(VectorKind k) { return k == VectorKind::kSO || k == VectorKind::kCO; }

struct ElementSpec {
  std::string name;
  std::string unit;
  double default_value = 0.0;
  std::string description;
};

class DataVector {
 public:
  // Declaration (configuration time only; throws std::logic_error once frozen).
  void declare(std::vector<ElementSpec> elements);
  size_t add(ElementSpec element);  // returns the new element's index
  void freeze() { frozen_ = true; }
  bool frozen() const { return frozen_; }

  size_t size() const { return values_.size(); }
  bool empty() const { return values_.empty(); }
  const ElementSpec& element(size_t i) const { return specs_[i]; }
  const std::vector<ElementSpec>& elements() const { return specs_; }
  std::optional<size_t> find(std::string_view name) const;
  std::string names() const;  // "a, b, c" for error messages

  // Real-time access. set() marks the vector changed when the value differs.
  double operator[](size_t i) const { return values_[i]; }
  double get(size_t i) const { return values_[i]; }
  void set(size_t i, double v) {
    double& slot = values_[i];
    if (!(slot == v)) {  // also true for NaN, which then always counts as new
      slot = v;
      changed_ = true;
    }
  }
  const double* data() const { return values_.data(); }
  double* mutable_data() { return values_.data(); }  // bulk writes: call mark_changed() after
  void mark_changed() { changed_ = true; }
  bool changed() const { return changed_; }
  void clear_changed() { changed_ = false; }
  void reset_to_defaults();

 private:
  std::vector<double> values_;  // hot: first
  bool changed_ = false;
  bool frozen_ = false;
  std::vector<ElementSpec> specs_;
};

}  // namespace mca
