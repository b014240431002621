// Edges copy values from one module's vector into another's: whole vectors, single
// elements, index ranges, lists (a permutation is just a list), name matching, or an
// explicit element map. The kind follows the phases of source and target:
//   SO -> SI   sense edge: the source's sense() runs before the target's in the same cycle
//   CO -> CI   control edge: likewise in the control phase
//   SO -> CI   the sense result feeds control in the same cycle (no ordering needed)
//   CO -> SI   arrives at the next cycle's sense phase: a one-cycle delay
// A group's own vectors are `self.si` (source) and `self.so` (target) inside the group.
// Copies happen only when the source vector changed. Between modules of different loops
// the copy goes through a lock-free latest-value mailbox, inserted automatically.
#pragma once
#include <atomic>
#include <cstdint>
#include <cstring>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "mca/data_vector.h"
#include "mca/error.h"

namespace mca {

// An edge as written in a config or in code, before it is resolved.
struct EdgeSpec {
  std::string from;  // "module.so", "module.so.x", "group.module.so[0:4]", "self.si[a, b]"
  std::string to;
  std::vector<std::pair<std::string, std::string>> map;  // element map: from-element -> to-element
  bool match_names = false;                              // copy all elements with equal names
  SourceLocation where;
};

enum class EdgeKind { kSense, kControl, kSenseToControl, kControlToSense };
const char* to_string(EdgeKind k);  // "sense", "control", "sense->control", "control->sense (1-cycle delay)"

// Parsed endpoint text.
struct Endpoint {
  std::vector<std::string> path;  // module path tokens, relative to the group; {"self"} for the group itself
  VectorKind kind = VectorKind::kSO;
  bool has_selection = false;
  std::vector<std::string> items;  // element names, indices "3" or ranges "0:4"
  std::string text;
};
// Throws ConfigError(where, ...) on malformed text.
Endpoint parse_endpoint(const std::string& text, const SourceLocation& where);

// Single-writer, single-reader latest-value mailbox (a triple buffer): the writer never
// waits, the reader always gets the newest complete set of values.
class Mailbox {
 public:
  explicit Mailbox(size_t n);  // n doubles per message; allocates once
  size_t size() const { return n_; }
  // Writer (source loop, real-time safe): fill write_buffer(), then publish() it.
  double* write_buffer() { return &buf_[size_t(back_) * n_]; }
  void publish();
  // Returns the newest values if something new was published since the last call, else nullptr.
  const double* take();
  uint64_t published() const { return published_.load(std::memory_order_relaxed); }  // messages so far; any thread

 private:
  static constexpr uint32_t kFresh = 4;
  size_t n_;
  std::vector<double> buf_;
  uint32_t back_ = 0, front_ = 1;
  std::atomic<uint32_t> middle_{2};
  std::atomic<uint64_t> published_{0};
};

// The compiled, real-time form of an edge.
class EdgeCopy {
 public:
  EdgeCopy(const DataVector* src, DataVector* dst, std::vector<uint32_t> src_idx,
           std::vector<uint32_t> dst_idx);
  // Copies when the source changed (or hands the values to the mailbox of a cross-loop edge).
  void run() {
    if (!src_->changed()) return;
    if (mailbox_) {
      double* out = mailbox_->write_buffer();
      const double* s = src_->data();
      for (size_t k = 0; k < n_; ++k) out[k] = s[src_idx_[k]];
      mailbox_->publish();
      return;
    }
    if (contiguous_) {
      const double* s = src_->data() + src_off_;
      double* d = dst_->mutable_data() + dst_off_;
      if (n_ > 16) std::memcpy(d, s, n_ * sizeof(double));
      else
        for (size_t k = 0; k < n_; ++k) d[k] = s[k];  // small: cheaper than a call
    } else {
      const double* s = src_->data();
      double* d = dst_->mutable_data();
      for (size_t k = 0; k < n_; ++k) d[dst_idx_[k]] = s[src_idx_[k]];
    }
    dst_->mark_changed();
  }
  // Target side of a cross-loop edge, at the start of the target loop's cycle.
  void receive() {
    const double* in = mailbox_->take();
    if (!in) return;
    double* d = dst_->mutable_data();
    for (size_t k = 0; k < n_; ++k) d[dst_idx_[k]] = in[k];
    dst_->mark_changed();
  }
  void make_cross_loop();  // build time: route the copy through a new mailbox
  bool cross_loop() const { return mailbox_ != nullptr; }
  const Mailbox* mailbox() const { return mailbox_.get(); }  // nullptr for a same-loop edge
  size_t size() const { return n_; }  // elements copied
  // The compiled form, for the loop's flat schedule (build time).
  const DataVector* source() const { return src_; }
  DataVector* target() const { return dst_; }
  bool contiguous() const { return contiguous_; }
  uint32_t source_offset() const { return src_off_; }
  uint32_t target_offset() const { return dst_off_; }
  const uint32_t* source_index() const { return src_idx_.data(); }
  const uint32_t* target_index() const { return dst_idx_.data(); }

 private:
  const DataVector* src_;
  DataVector* dst_;
  std::vector<uint32_t> src_idx_, dst_idx_;
  size_t n_;
  bool contiguous_;
  uint32_t src_off_ = 0, dst_off_ = 0;
  std::unique_ptr<Mailbox> mailbox_;
};

// A resolved edge, kept for tools (graph, summaries) and error messages.
struct EdgeInfo {
  EdgeSpec spec;
  std::string from_module, to_module;  // full paths
  VectorKind from_kind, to_kind;
  EdgeKind kind;
  std::vector<std::pair<std::string, std::string>> elements;  // element name pairs, in copy order
  bool cross_loop = false;
  std::string from_loop, to_loop;
  EdgeCopy* copy = nullptr;
  std::string label() const;  // "x->y, a"; beyond 6 elements "56 elements: a->b .. y->z"
};

}  // namespace mca
