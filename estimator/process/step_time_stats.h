// The estimator's step times over one status period (CF_STATUS step_time_median_us and
// step_time_max_us), from every step, in memory sized once: the maximum exactly, the median
// from a uniform sample of the period's steps (reservoir sampling, Vitter's algorithm R). Up to
// `capacity` steps a period the sample is every step and the median exact; beyond, each step is
// in the sample with the same probability, so a burst of slow steps late in a period counts as
// much as one early in it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace cfid::process {

class StepTimeStats {
 public:
  // @throw std::bad_alloc only here: add() and take() never allocate.
  explicit StepTimeStats(size_t capacity);

  void add(float us);
  size_t count() const { return static_cast<size_t>(seen_); }  // steps since the last take()
  // The period's median (of the sample: the upper median for an even count) and maximum;
  // both 0 when no step was added. Starts the next period.
  void take(float& median_us, float& max_us);

 private:
  std::vector<float> sample_;
  size_t filled_ = 0;
  uint64_t seen_ = 0;
  float max_ = 0;
  uint64_t rng_ = 0x9e3779b97f4a7c15ull;  // xorshift64*: the sample's slots, not statistics
  uint64_t next_random();
};

}  // namespace cfid::process
