// Element handles: each element of a module's data vectors is declared once, as a member,
// and the member is what the module reads and writes. No enum to keep in step with a
// name list, no offsets counted by hand (the role of Drake's port handles and Finroc's
// typed port members).
//
//   class Pid : public mca::Module {
//     mca::SiElement measured{this, "measured", "m", 0.0, "measured position"};
//     mca::CiElement setpoint{this, "setpoint", "m"};
//     mca::CoElement output{this, "output", "N", 0.0, "command"};
//     void control() override { output.set(kp() * (setpoint() - measured())); }
//   };
//
// Members are constructed in declaration order, so a vector's layout is the order of its
// handle members: contiguous, and edges copy ranges of it as before. A block declares
// several adjacent elements at once (the 112 cells of two tactile pads, a list of named
// values); a struct of handles is a record (the fields of one finger), an array of such
// structs is a table of records, each record contiguous.
//
// Reading (`x()`, `x.get()`, `block[i]`) works for all four vectors; writing (`set`) only
// for outputs (SO, CO) - inputs are written by edges. All access is real-time safe: no
// allocation, no lock, inline. Under MCA_BOUNDS_CHECK (on in builds without NDEBUG and in
// sanitizer builds) block indices are checked and a bad one throws std::out_of_range,
// which the loop reports as a module fault. Handles can neither be copied nor moved: they
// belong to their module.
#pragma once
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "mca/data_vector.h"

namespace mca {

class Module;

namespace detail {
// Common part of all handles: the vector they live in and their place in it.
class ElementHandle {
 public:
  ElementHandle(const ElementHandle&) = delete;
  ElementHandle& operator=(const ElementHandle&) = delete;

  // Index of the (first) element in its vector; stable once declared.
  size_t index() const { return offset_; }
  // Number of elements (1 for a single element; 0 for a block not declared yet).
  size_t size() const { return size_; }
  VectorKind kind() const { return kind_; }
  // The vector the handle lives in (generic code, tools).
  const DataVector& vector() const { return *vec_; }

 protected:
  ElementHandle(Module* owner, VectorKind kind);
  // Appends the elements to the owner's vector (configuration time only; throws
  // std::logic_error once frozen, std::invalid_argument on a duplicate or empty name).
  void append(const std::string& block, std::vector<ElementSpec> elements);

  DataVector* vec_;
  uint32_t offset_ = 0;
  uint32_t size_ = 0;
  VectorKind kind_;
};
}  // namespace detail

// One element of vector K (K = VectorKind::kSI, kSO, kCI or kCO).
template <VectorKind K>
class Element : public detail::ElementHandle {
 public:
  // Declares the element `name` (unique in its vector) with its unit, default value
  // (what the element holds before anything arrives) and a one-line description.
  Element(Module* owner, std::string name, std::string unit = "", double default_value = 0.0,
          std::string description = "")
      : ElementHandle(owner, K) {
    append("", {ElementSpec{std::move(name), std::move(unit), default_value, std::move(description)}});
  }
  // The current value. Real-time safe.
  double get() const { return vec_->get(offset_); }
  double operator()() const { return get(); }
  // Writes an output element; marks the vector changed when the value differs. Real-time safe.
  void set(double v) {
    static_assert(is_output(K), "only outputs (SO, CO) are written by their module; inputs are written by edges");
    vec_->set(offset_, v);
  }
  const ElementSpec& spec() const { return vec_->element(offset_); }
  const std::string& name() const { return spec().name; }
};

// Several adjacent elements of vector K, declared together and indexed 0..size()-1.
template <VectorKind K>
class ElementBlock : public detail::ElementHandle {
 public:
  // A block named `name` with the given elements (each name unique in the vector).
  ElementBlock(Module* owner, std::string name, std::vector<ElementSpec> elements) : ElementHandle(owner, K) {
    append(name, std::move(elements));
  }
  // `n` elements named prefix0 .. prefix<n-1>, all with the same unit, default and description.
  ElementBlock(Module* owner, const std::string& prefix, size_t n, const std::string& unit = "",
               double default_value = 0.0, const std::string& description = "")
      : ElementHandle(owner, K) {
    std::vector<ElementSpec> e;
    e.reserve(n);
    for (size_t i = 0; i < n; ++i) e.push_back(ElementSpec{prefix + std::to_string(i), unit, default_value, description});
    append(prefix, std::move(e));
  }
  // A block whose elements depend on static parameters: call declare() once in configure().
  // Until then it is empty; its elements follow those declared before declare() is called.
  explicit ElementBlock(Module* owner) : ElementHandle(owner, K) {}
  void declare(std::vector<ElementSpec> elements, const std::string& name = "") {
    if (size_) throw std::logic_error("element block '" + name + "' declared twice");
    append(name, std::move(elements));
  }

  // Reading, real-time safe. i < size().
  double get(size_t i) const { return vec_->get(at(i)); }
  double operator[](size_t i) const { return get(i); }
  const double* data() const { return vec_->data() + offset_; }

  // Writing outputs, real-time safe; the vector is marked changed when a value differs.
  void set(size_t i, double v) {
    static_assert(is_output(K), "only outputs (SO, CO) are written by their module; inputs are written by edges");
    vec_->set(at(i), v);
  }
  // Copies size() values from `src` (not overlapping the block); marks changed when any differs.
  void assign(const double* src) {
    static_assert(is_output(K), "only outputs (SO, CO) are written by their module; inputs are written by edges");
    double* dst = vec_->mutable_data() + offset_;
    const size_t bytes = size_t(size_) * sizeof(double);
    if (std::memcmp(dst, src, bytes) != 0) {
      std::memcpy(dst, src, bytes);
      vec_->mark_changed();
    }
  }
  // Bulk writing in place: write through the pointer, then call mark_changed().
  double* mutable_data() {
    static_assert(is_output(K), "only outputs (SO, CO) are written by their module; inputs are written by edges");
    return vec_->mutable_data() + offset_;
  }
  void mark_changed() { vec_->mark_changed(); }
  const ElementSpec& spec(size_t i) const { return vec_->element(at(i)); }

 private:
  size_t at(size_t i) const {
#ifdef MCA_BOUNDS_CHECK
    if (i >= size_) detail::index_out_of_range(i, size_, "element block");
#endif
    return offset_ + i;
  }
};

// The names modules use.
using SiElement = Element<VectorKind::kSI>;  // sensor input: from sensors or modules below
using SoElement = Element<VectorKind::kSO>;  // sensor output: what sense() produces, flows up
using CiElement = Element<VectorKind::kCI>;  // controller input: commands from above
using CoElement = Element<VectorKind::kCO>;  // controller output: what control() produces, flows down
using SiBlock = ElementBlock<VectorKind::kSI>;
using SoBlock = ElementBlock<VectorKind::kSO>;
using CiBlock = ElementBlock<VectorKind::kCI>;
using CoBlock = ElementBlock<VectorKind::kCO>;

// "cu" + 1 -> "cu1": names of the fields of record i.
inline std::string indexed(const std::string& name, size_t i) { return name + std::to_string(i); }

}  // namespace mca
