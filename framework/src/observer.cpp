#include "mca/observer.h"

#include <stdexcept>

namespace mca {

Observer::Observer(std::vector<Probe> probes, size_t capacity)
    : probes_(std::move(probes)),
      capacity_(capacity),
      values_(capacity * (probes_.empty() ? 1 : probes_.size())),
      cycles_(capacity),
      times_(capacity) {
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

const double* Observer::peek(uint64_t& cycle, TimePoint& time) const {
  size_t tail = tail_.load(std::memory_order_relaxed);
  size_t head = head_.load(std::memory_order_acquire);
  if (tail == head) return nullptr;
  size_t slot = tail % capacity_;
  cycle = cycles_[slot];
  time = times_[slot];
  return values_.data() + slot * probes_.size();
}

void Observer::release() {
  size_t tail = tail_.load(std::memory_order_relaxed);
  if (tail != head_.load(std::memory_order_acquire)) tail_.store(tail + 1, std::memory_order_release);
}

bool Observer::pop(uint64_t& cycle, TimePoint& time, std::vector<double>& values) {
  size_t tail = tail_.load(std::memory_order_relaxed);
  size_t head = head_.load(std::memory_order_acquire);
  if (tail == head) return false;
  size_t slot = tail % capacity_;
  values.assign(values_.begin() + long(slot * probes_.size()), values_.begin() + long((slot + 1) * probes_.size()));
  cycle = cycles_[slot];
  time = times_[slot];
  tail_.store(tail + 1, std::memory_order_release);
  return true;
}

}  // namespace mca
