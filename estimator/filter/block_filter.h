// A filter that steps its engine once per block of n in-contact samples, on their mean
// (filter_params.h decimate): the engine is built for the block's rate (sample_rate_hz / n),
// so its system model and evidence weight are those of an n-sample step, and the mean of n
// samples weighed n times gives the Gaussian part of the n samples' likelihood exactly
// (sum_i |z_i - mu|^2 = n |mean - mu|^2 + a term free of mu). A step costs what one engine
// step costs, every n-th sample: the exact engine's 3D steps fit a 1 kHz stream.
//
// Between block ends the beliefs are the last block's. A sample out of contact ends the block
// early (its samples are dropped: contact is ending) and goes to the engine at once; invalid
// samples go to the engine too (it counts and skips them). No allocation per step.
#pragma once

#include <memory>

#include "estimator/filter/filter.h"

namespace cfid::filter {

class BlockFilter final : public Filter {
 public:
  // `engine` built for the block rate; n >= 2 samples a block.
  BlockFilter(std::unique_ptr<Filter> engine, int n);

  void reset() override;
  StepStatus step(const Wrench& z, const MotionSample* motion) override;
  using Filter::step;

  const Eigen::VectorXd& cf_belief() const override { return engine_->cf_belief(); }
  double p_none() const override { return engine_->p_none(); }
  // The engine's counters, with steps and in_contact counted in samples.
  const FilterCounters& counters() const override;
  const StateSpace& states() const override { return engine_->states(); }
  const MemoryReport& memory() const override { return engine_->memory(); }
  int particles() const override { return engine_->particles(); }
  int block() const { return n_; }

 private:
  std::unique_ptr<Filter> engine_;
  int n_ = 1;
  int count_ = 0;  // samples in the open block
  Wrench sum_ = Wrench::Zero();
  MotionSample motion_;  // the block's latest pose
  bool have_motion_ = false;
  StepStatus last_;      // the last engine step's status
  uint64_t steps_ = 0, in_contact_ = 0;
  mutable FilterCounters counters_;
};

}  // namespace cfid::filter
