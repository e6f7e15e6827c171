#include "estimator/filter/block_filter.h"

#include <utility>

#include "common/demand.h"

namespace cfid::filter {

BlockFilter::BlockFilter(std::unique_ptr<Filter> engine, int n) : engine_(std::move(engine)), n_(n) {
  CFID_DEMAND(engine_ != nullptr && n_ >= 2);
  reset();
}

void BlockFilter::reset() {
  engine_->reset();
  count_ = 0;
  sum_.setZero();
  have_motion_ = false;
  last_ = StepStatus{};
  last_.set_most_likely(engine_->cf_belief(), engine_->p_none());
  steps_ = in_contact_ = 0;
}

const FilterCounters& BlockFilter::counters() const {
  counters_ = engine_->counters();
  counters_.steps = steps_;
  counters_.in_contact = in_contact_;
  return counters_;
}

StepStatus BlockFilter::step(const Wrench& z, const MotionSample* motion) {
  ++steps_;
  const StateSpace& space = engine_->states();
  StepStatus status;
  if (!space.valid(z) || !space.in_contact(z)) {
    // Skipped by the engine (invalid), or contact ends: the open block goes with it.
    if (space.valid(z)) {
      count_ = 0;
      sum_.setZero();
      have_motion_ = false;
    }
    status = engine_->step(z, motion);
    if (!status.invalid_input) last_ = status;
  } else {
    ++in_contact_;
    sum_ += z;
    if (motion != nullptr) {
      motion_ = *motion;
      have_motion_ = true;
    }
    if (++count_ == n_) {
      const Wrench mean = sum_ / n_;
      // Forces that turned within the block can average below the threshold: the block says
      // nothing then (its samples were in contact; "no contact" would drop the belief).
      if (space.in_contact(mean)) last_ = engine_->step(mean, have_motion_ ? &motion_ : nullptr);
      count_ = 0;
      sum_.setZero();
      have_motion_ = false;
      status = last_;
    } else {
      // Inside a block: the last block's belief, in contact.
      status = last_;
      status.in_contact = true;
      status.resampled = status.restarted = status.no_state_admits = false;
      if (last_.most_likely < 0) status.set_most_likely(engine_->cf_belief(), engine_->p_none());
    }
  }
  status.step = steps_;
  return status;
}

}  // namespace cfid::filter
