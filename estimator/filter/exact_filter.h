// The exact discrete Bayes filter over the same states, system model and measurement model
// as the particle filter (state_space.h): the reference the particle filter is tested
// against, and an estimator of its own (filter.engine: exact). It works on the states that
// hold mass: a step costs O(active states * their moves) and a likelihood per state the
// prediction reaches, not a pass over every state. With `prune` > 0 a state whose posterior
// falls below prune times the largest is dropped (set to 0); prune 0 keeps every state that
// holds any mass, the exact filter to rounding. No allocation per step.
#pragma once

#include <Eigen/Core>

#include <vector>

#include "common/wrench.h"
#include "estimator/filter/filter.h"
#include "estimator/filter/pose_witness.h"
#include "estimator/filter/state_space.h"

namespace cfid::filter {

class ExactFilter final : public Filter {
 public:
  // Throws cfid::InputError (params do not fit the model) or cfid::BudgetError.
  ExactFilter(const model::Model& model, const FilterParams& params, double prune = 0);

  void reset() override;
  // Same status semantics as ParticleFilter::step (ess is n_states-free: 1 / sum p^2 over
  // states; resampled is always false).
  StepStatus step(const Wrench& z, const MotionSample* motion) override;
  using Filter::step;

  const Eigen::VectorXd& cf_belief() const override { return cf_belief_; }
  double p_none() const override { return p_none_; }
  const Eigen::VectorXd& state_belief() const { return belief_; }
  const StateSpace& states() const override { return space_; }
  const FilterCounters& counters() const override { return counters_; }
  const MemoryReport& memory() const override { return memory_; }
  int particles() const override { return 0; }
  static MemoryReport memory_for(const StateSpace& space, const FilterParams& params);

 private:
  void predict();
  void marginals(StepStatus& status);
  // predicted_[s] += mass from state `from`, s touched this step (with motion: s's belief over
  // A's pose comes from its largest contribution)
  void add(int s, double mass, int from);
  void to_none();                // every mass to "no contact"

  StateSpace space_;
  Eigen::VectorXd belief_, predicted_, ll_;  // per state; predicted_ and ll_ valid on touched_
  std::vector<int> active_;   // the CF states with belief > 0, ascending
  std::vector<int> touched_;  // the states this step's prediction reached
  std::vector<uint32_t> stamp_;  // per state: the generation that last touched it
  uint32_t generation_ = 0;
  double prune_ = 0;
  Eigen::VectorXd cf_mass_;  // per CF: mass arriving uniformly over its poses
  Eigen::VectorXd cf_belief_;
  double p_none_ = 1;
  FilterCounters counters_;
  MemoryReport memory_;
  Measurement last_;  // the last in-contact measurement (the motion gate's)
  bool have_last_ = false;
  // Motion (pose_witness.h): per state its belief over A's pose; anchor_[0] is what the last
  // contact left (A does not move while B is free). Untouched until a motion sample arrives.
  PoseWitness witness_;
  std::vector<AnchorBelief> anchor_, anchor_next_;
  std::vector<int> from_;          // per touched state: the source of its largest contribution
  std::vector<double> from_mass_;  // ... and its mass
  bool motion_seen_ = false;
  int pose_countdown_ = 0;  // in-contact samples until the next pose measurement
  PoseMeasurement pose_;  // the last pose measurement of this contact
  bool have_pose_ = false;
};

}  // namespace cfid::filter
