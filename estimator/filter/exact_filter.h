// The exact discrete Bayes filter over the same states, system model and measurement model
// as the particle filter (state_space.h): the reference the particle filter is tested
// against, and usable offline where n_states is small. O(n_states * neighbours) per step,
// no allocation per step.
#pragma once

#include <Eigen/Core>

#include <vector>

#include "common/demo_csv.h"
#include "estimator/filter/particle_filter.h"
#include "estimator/filter/state_space.h"

namespace cfid::filter {

class ExactFilter {
 public:
  ExactFilter(const model::Model& model, const FilterParams& params);

  void reset();
  // Same status semantics as ParticleFilter::step (ess is n_states-free: 1 / sum p^2 over
  // states; resampled is always false).
  StepStatus step(const Wrench& z);

  const Eigen::VectorXd& cf_belief() const { return cf_belief_; }
  double p_none() const { return p_none_; }
  const Eigen::VectorXd& state_belief() const { return belief_; }
  const StateSpace& states() const { return space_; }
  const FilterCounters& counters() const { return counters_; }

 private:
  void predict();
  void marginals(StepStatus& status);

  StateSpace space_;
  Eigen::VectorXd belief_, predicted_, ll_;
  Eigen::VectorXd cf_mass_;  // per CF: mass arriving uniformly over its poses
  Eigen::VectorXd cf_belief_;
  double p_none_ = 1;
  FilterCounters counters_;
};

}  // namespace cfid::filter
