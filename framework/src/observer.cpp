#include "mca/observer.h"

#include <algorithm>
#include <stdexcept>

namespace mca {

Observer::Observer(std::vector<Probe> probes, size_t capacity)
    : probes_(std::move(probes)),
      capacity_(capacity),
      values_(capacity * (probes_.empty() ? 1 : probes_.size())),
      cycles_(capacity),
      times_(capacity),
      popped_(probes_.size()) {
  if (capacity < 1) throw std::invalid_argument("observer capacity must be at least 1");
}

void Observer::capture(const CycleContext& ctx) {
  size_t head = head_.load(std::memory_order_relaxed);
  size_t tail = tail_.load(std::memory_order_acquire);
  if (head - tail >= capacity_) {
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  size_t slot = head % capacity_;
  double* out = &values_[slot * probes_.size()];
  for (size_t i = 0; i < probes_.size(); ++i) out[i] = probes_[i].vector->data()[probes_[i].index];
  cycles_[slot] = ctx.cycle;
  times_[slot] = ctx.now;
  head_.store(head + 1, std::memory_order_release);
}

std::optional<Sample> Observer::pop() {
  size_t tail = tail_.load(std::memory_order_relaxed);
  size_t head = head_.load(std::memory_order_acquire);
  if (tail == head) return std::nullopt;
  size_t slot = tail % capacity_;
  const double* in = values_.data() + slot * probes_.size();
  std::copy(in, in + probes_.size(), popped_.begin());
  Sample s{cycles_[slot], times_[slot], SampleValues(popped_.data(), probes_.size())};
  tail_.store(tail + 1, std::memory_order_release);
  return s;
}

}  // namespace mca
