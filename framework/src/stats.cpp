#include "mca/stats.h"

#include <algorithm>

namespace mca {

int64_t LatencyHistogram::quantile(double q) const {
  if (count_ == 0) return 0;
  q = std::clamp(q, 0.0, 1.0);
  uint64_t rank = uint64_t(q * double(count_) + 0.5);
  if (rank < 1) rank = 1;
  if (rank > count_) rank = count_;
  uint64_t seen = 0;
  for (int i = 0; i < kSub * kOctaves; ++i) {
    seen += counts_[i];
    if (seen >= rank) return std::min<int64_t>(int64_t(upper(i)), max_);
  }
  return max_;
}

LatencyHistogram LatencyHistogram::since(const LatencyHistogram& earlier) const {
  LatencyHistogram d;
  for (int i = 0; i < kSub * kOctaves; ++i) {
    d.counts_[i] = counts_[i] >= earlier.counts_[i] ? counts_[i] - earlier.counts_[i] : 0;
    d.count_ += d.counts_[i];
    if (d.counts_[i]) d.max_ = std::min<int64_t>(int64_t(upper(i)), max_);
  }
  d.sum_ = sum_ >= earlier.sum_ ? sum_ - earlier.sum_ : 0.0;
  return d;
}

}  // namespace mca
