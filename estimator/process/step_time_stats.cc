#include "estimator/process/step_time_stats.h"

#include <algorithm>

#include "common/demand.h"

namespace cfid::process {

StepTimeStats::StepTimeStats(size_t capacity) : sample_(capacity, 0.f) { CFID_DEMAND(capacity > 0); }

uint64_t StepTimeStats::next_random() {
  rng_ ^= rng_ >> 12;
  rng_ ^= rng_ << 25;
  rng_ ^= rng_ >> 27;
  return rng_ * 0x2545f4914f6cdd1dull;
}

void StepTimeStats::add(float us) {
  if (seen_ == 0 || us > max_) max_ = us;
  ++seen_;
  if (filled_ < sample_.size()) {
    sample_[filled_++] = us;
    return;
  }
  // Step number seen_ replaces a uniform slot with probability capacity / seen_.
  const uint64_t j = next_random() % seen_;
  if (j < sample_.size()) sample_[static_cast<size_t>(j)] = us;
}

void StepTimeStats::take(float& median_us, float& max_us) {
  median_us = 0;
  max_us = 0;
  if (filled_ > 0) {
    float* begin = sample_.data();
    std::nth_element(begin, begin + filled_ / 2, begin + filled_);
    median_us = begin[filled_ / 2];
    max_us = max_;
  }
  filled_ = 0;
  seen_ = 0;
  max_ = 0;
}

}  // namespace cfid::process
