// Fixed-size latency histogram: log-linear buckets (64 per power of two, about 1.6 %
// resolution) from 1 ns to about 18 minutes. Recording never allocates.
#pragma once
#include <cstdint>
#include <cstring>

namespace mca {

class LatencyHistogram {
 public:
  static constexpr int kSub = 64;
  static constexpr int kOctaves = 40;
  // Adds one sample (negative counts as 0). Real-time safe: no allocation, no lock.
  void record(int64_t ns) {
    if (ns < 0) ns = 0;
    ++counts_[index(uint64_t(ns))];
    ++count_;
    if (ns > max_) max_ = ns;
    sum_ += double(ns);
  }
  uint64_t count() const { return count_; }                          // samples recorded
  int64_t max() const { return max_; }                               // largest sample, ns
  double mean() const { return count_ ? sum_ / double(count_) : 0.0; }  // ns
  // Value at quantile q in [0, 1] (upper edge of the bucket, clamped to max).
  int64_t quantile(double q) const;
  void reset() { *this = LatencyHistogram(); }
  // The samples recorded after `earlier`, a copy of this histogram taken before (a window of
  // a running loop's statistics, e.g. without its start-up). The window's max is not kept
  // sample by sample: it is the upper edge of its highest non-empty bucket, clamped to max().
  LatencyHistogram since(const LatencyHistogram& earlier) const;
  // Adds another histogram's samples (e.g. several runs into one summary).
  void merge(const LatencyHistogram& o) {
    for (int i = 0; i < kSub * kOctaves; ++i) counts_[i] += o.counts_[i];
    count_ += o.count_;
    sum_ += o.sum_;
    if (o.max_ > max_) max_ = o.max_;
  }

 private:
  // Octave o >= 1 holds values whose leading one is bit o + 5; the next 6 bits pick the bucket.
  static int index(uint64_t v) {
    if (v < uint64_t(kSub)) return int(v);
    int msb = 63 - __builtin_clzll(v);  // >= 6
    int idx = (msb - 5) * kSub + int((v >> (msb - 6)) & (kSub - 1));
    return idx < kSub * kOctaves ? idx : kSub * kOctaves - 1;
  }
  static uint64_t upper(int idx) {
    int octave = idx / kSub;
    if (octave == 0) return uint64_t(idx);
    int msb = octave + 5;
    uint64_t lower = (uint64_t(1) << msb) | (uint64_t(idx % kSub) << (msb - 6));
    return lower + (uint64_t(1) << (msb - 6)) - 1;
  }
  uint64_t counts_[kSub * kOctaves] = {};
  uint64_t count_ = 0;
  int64_t max_ = 0;
  double sum_ = 0;
};

}  // namespace mca
