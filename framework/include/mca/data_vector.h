// DataVector: one of a module's four value vectors (SI, SO, CI, CO). A fixed number of
// contiguous doubles, each element declared with a name, unit and default. Modules index
// it with their own enum constants; configs and tools use the names. A changed flag tells
// edges and the receiving module whether anything new arrived.
#pragma once
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>
#ifdef __SSE2__
#include <emmintrin.h>
#endif

// Index checks on element access: on in builds without NDEBUG (Debug) and in sanitizer
// builds (CMake option MCA_BOUNDS_CHECK), off in Release where the loop must stay lean.
#if !defined(NDEBUG) && !defined(MCA_BOUNDS_CHECK)
#define MCA_BOUNDS_CHECK 1
#endif

namespace mca {

namespace detail {
// Throws std::out_of_range("<what> index i out of range (size n)").
[[noreturn]] void index_out_of_range(size_t i, size_t size, const char* what);
}  // namespace detail

// The four vectors of every module. Sensor data flows up (SI -> sense() -> SO), commands
// flow down (CI -> control() -> CO).
enum class VectorKind : unsigned char { kSI = 0, kSO = 1, kCI = 2, kCO = 3 };
inline constexpr int kVectorKinds = 4;
const char* to_string(VectorKind k);  // "si", "so", "ci", "co"
std::optional<VectorKind> parse_vector_kind(std::string_view s);
inline constexpr bool is_sense_side(VectorKind k) { return k == VectorKind::kSI || k == VectorKind::kSO; }
inline constexpr bool is_output(VectorKind k) { return k == VectorKind::kSO || k == VectorKind::kCO; }

// What a module declares about one element of a vector.
struct ElementSpec {
  std::string name;           // unique in its vector; configs and tools address it by this
  std::string unit;           // SI-style unit text ("m", "N", "px", "mm"); "" = dimensionless
  double default_value = 0.0; // value before anything arrives, and after reset_to_defaults()
  std::string description;    // one line for `mca modules` and docs/modules.md
};

// A named run of adjacent elements declared together (an ElementBlock): for tools that
// show 112 tactile cells as one line instead of 112.
struct BlockSpec {
  std::string name;
  size_t offset = 0;
  size_t size = 0;
};

class DataVector {
 public:
  DataVector() = default;
  DataVector(DataVector&&) = default;
  DataVector& operator=(DataVector&&) = default;

  // ---- declaration (configuration time only; throws std::logic_error once frozen) --------
  // Replaces all elements (generic code; modules declare with element handles, element.h).
  void declare(std::vector<ElementSpec> elements);
  // Appends one element and returns its index; throws std::invalid_argument on an empty or
  // duplicate name.
  size_t add(ElementSpec element);
  // Appends elements as one named block (name may be ""); returns the first index.
  size_t add_block(const std::string& name, std::vector<ElementSpec> elements);
  // Called by the part after configure(): the layout is final from then on.
  void freeze() { frozen_ = true; }
  bool frozen() const { return frozen_; }
  // Build time, frozen vectors only: moves the values to `dst` (size() doubles that live as
  // long as the vector: the loop's arena, laid out in execution order) and frees the own
  // storage. data() is `dst` from then on.
  void relocate(double* dst);
  bool relocated() const { return size_ != 0 && (!meta_ || data_ != meta_->own.data()); }

  // ---- introspection (any time; not for the loop) --------------------------------------
  size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  const ElementSpec& element(size_t i) const { return meta_->specs[i]; }
  const std::vector<ElementSpec>& elements() const;
  const std::vector<BlockSpec>& blocks() const;
  std::optional<size_t> find(std::string_view name) const;  // index of the element named so
  std::string names() const;  // "a, b, c" for error messages
  // Value of the element named so, for tools and tests (looks the name up: not for the loop,
  // which uses indices). Throws std::out_of_range naming the known elements when there is none.
  double at(std::string_view name) const;

  // ---- real-time access: inline, no allocation, no lock --------------------------------
  // Value of element i (checked under MCA_BOUNDS_CHECK).
  double operator[](size_t i) const { return data_[check(i)]; }
  double get(size_t i) const { return data_[check(i)]; }
  // Writes element i; marks the vector changed when the value differs.
  void set(size_t i, double v) {
    double& slot = data_[check(i)];
    if (!(slot == v)) {  // also true for NaN, which then always counts as new
      slot = v;
      changed_ = true;
    }
  }
  const double* data() const { return data_; }
  // Bulk write of `n` values from `v` at `offset` (a whole vector or a block), marked changed
  // once when any differs: cheaper than n set() calls. Real-time safe; bounds-checked like set().
  // (`v` must not overlap the vector's values.)
  void write(size_t offset, const double* v, size_t n) {
    if (n == 0) return;
    check(offset + n - 1);
    double* d = data_ + offset;
    size_t k = 0;
    bool diff = false;
#ifdef __SSE2__
    // two at a time: "not equal or unordered" is true for NaN, as in set()
    __m128d acc = _mm_setzero_pd();
    for (; k + 2 <= n; k += 2) {
      const __m128d x = _mm_loadu_pd(v + k);
      acc = _mm_or_pd(acc, _mm_cmpneq_pd(_mm_loadu_pd(d + k), x));
      _mm_storeu_pd(d + k, x);
    }
    diff = _mm_movemask_pd(acc) != 0;
#endif
    for (; k < n; ++k) {
      diff |= !(d[k] == v[k]);
      d[k] = v[k];
    }
    changed_ = changed_ || diff;
  }
  void write(const double* v, size_t n) { write(0, v, n); }
  double* mutable_data() { return data_; }  // bulk writes: call mark_changed() after
  void mark_changed() { changed_ = true; }
  // Whether a value changed since the last clear_changed() (the loop clears it after each hook).
  bool changed() const { return changed_; }
  void clear_changed() { changed_ = false; }
  // The changed flag itself, for the loop's compiled schedule (build time).
  bool* changed_flag() { return &changed_; }
  const bool* changed_flag() const { return &changed_; }
  // Every element back to its default; marks changed. Not real-time safe in general use.
  void reset_to_defaults();

 private:
  size_t check(size_t i) const {
#ifdef MCA_BOUNDS_CHECK
    if (i >= size_) detail::index_out_of_range(i, size_, "data vector");
#endif
    return i;
  }
  struct Meta {                     // what the loop never touches
    std::vector<ElementSpec> specs;
    std::vector<BlockSpec> blocks;
    std::vector<double> own;        // the values until relocate()
  };
  Meta& meta();                     // created on the first declaration

  // hot: 16 bytes, so that a module's four vectors share its first cache lines
  double* data_ = nullptr;
  uint32_t size_ = 0;
  bool changed_ = false;
  bool frozen_ = false;
  std::unique_ptr<Meta> meta_;
};

}  // namespace mca
