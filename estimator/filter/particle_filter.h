// The particle filter over hybrid (CF, pose sample) states (paper section V), as one code path
// for `cfid identify` (offline) and the cfid-estimator process (online).
//
// Pinocchio style: the filter reads a `const Model&` through StateSpace tables built once, and
// writes only into a FilterWorkspace sized once at construction: step() never allocates.
// The constructor refuses to start (cfid::BudgetError) when the tables and the workspace
// would exceed params.memory_budget, saying by how much.
//
// Each step: invalid input (NaN / inf) is counted and skipped; below force_threshold the
// belief is "no contact"; otherwise predict (system model, sampled low-variance: a comb picks
// the particles that do not simply stay, and movers of one state share a stratified
// sequence), update (log-likelihoods evaluated
// once per distinct state, through a per-state memo that reads a few cache lines of a state's
// facet tables instead of all of them (state_space.h LikelihoodMemo); weights multiplied by
// the likelihood over a scale within log 2 of the best, one exp per state, then normalised,
// so nothing under- or overflows; the sum and CF marginals from per-state sums of the
// weights), and resample (systematic or stratified, over the states in order) when ESS / N
// < resample_threshold, then roughening.
// If every particle's likelihood vanishes (the paper's hard zero), the particles restart
// from the likelihood itself; if no state admits the measurement, the update is skipped.
#pragma once

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "common/rng.h"
#include "common/wrench.h"
#include "estimator/filter/filter.h"
#include "estimator/filter/filter_params.h"
#include "estimator/filter/pose_witness.h"
#include "estimator/filter/state_space.h"
#include "estimator/model/model.h"

namespace cfid::filter {


// Everything a step writes. Sized once; its vectors never grow.
struct FilterWorkspace {
  std::vector<int32_t> state, state_next;  // per particle
  std::vector<double> w;                   // per particle: normalised weight
  std::vector<double> state_ll_main;       // per state: this step's log-likelihood term above
                                           // the floor (StateSpace::log_likelihood_main)
  std::vector<uint32_t> state_step_stamp;  // per state: the step (`stamp`) that last set its
                                           // state_ll_main and state_w
  std::vector<double> state_w;             // per state: its particles' weights summed
  std::vector<double> state_scaled_lik;    // per state: this step's likelihood over the weights'
                                           // scale e^top, the factor of its particles' weights
  std::vector<int32_t> touched;            // the distinct states occupied this step
  std::vector<uint64_t> touched_bits;      // the same as a bit set: visits them in order
  std::vector<double> state_mass;          // per state: resampling's weights, restarts' masses
  std::vector<double> cf_partial;          // kPartialSums x (n_cf + 1): marginal partial sums
  Eigen::VectorXd cf_belief;               // per CF: marginal posterior
  LikelihoodMemo memo;                     // per state: what the last full reads found
  Measurement last;                        // the last in-contact measurement (the gate's)
  bool have_last = false;
  double p_none = 1;
  uint32_t stamp = 0;
  // Independent accumulators in the per-particle sums: a chain of dependent adds (or adds to
  // one memory slot) costs its latency per particle.
  static constexpr int kPartialSums = 4;

  void allocate(int particles, const StateSpace& space);
  size_t bytes() const;
  static size_t bytes_for(int particles, const StateSpace& space);
};

class ParticleFilter final : public Filter {
 public:
  // Throws cfid::InputError (params do not fit the model) or cfid::BudgetError.
  ParticleFilter(const model::Model& model, const FilterParams& params);

  // All particles to "no contact", the RNG to params.seed.
  void reset() override;
  StepStatus step(const Wrench& z, const MotionSample* motion) override;
  using Filter::step;

  const Eigen::VectorXd& cf_belief() const override { return ws_.cf_belief; }  // n_cf
  double p_none() const override { return ws_.p_none; }
  const FilterCounters& counters() const override { return counters_; }
  const StateSpace& states() const override { return space_; }
  const FilterWorkspace& workspace() const { return ws_; }
  const model::Model& model() const { return model_; }
  const FilterParams& params() const { return space_.params(); }
  // The tables and workspace a particle filter of these params needs.
  static MemoryReport memory_for(const StateSpace& space, const FilterParams& params);
  const MemoryReport& memory() const override { return memory_; }
  int particles() const override { return n_; }
  // Bytes of the motion witness's tables and per-state beliefs (0 with motion_witness: off).
  size_t motion_bytes() const {
    return witness_.enabled() ? witness_.bytes() + anchor_.capacity() * sizeof(AnchorBelief) +
                                    anchor_stamp_.capacity() * sizeof(uint32_t) +
                                    pose_ll_.capacity() * sizeof(double)
                              : 0;
  }

 private:
  // The system model given that s does not simply stay, from one uniform v in [0, 1).
  int move(int s, double v);
  // A move from s to `to` taken with probability `accept` (the motion gate and the landing
  // distance): `to`, else s. Draws a uniform only when accept < 1.
  int taken(int s, int to, double accept);
  void predict();
  void pose_step(int32_t& s);
  void resample();
  void restart_from_likelihood(const Measurement& m, StepStatus& status);
  // The in-contact step's stages, in this order. The system model, then the distinct states
  // the particles occupy (ws_.touched, ascending; n_touched_) with their weights' sums.
  void predict_and_gather();
  // Each occupied state's log-likelihood above the floor (ws_.state_ll_main); returns the
  // largest max(main, floor) over live states, the weights' scale.
  double state_likelihoods(const Measurement& m);
  // With a motion sample due: each live state's pose log-likelihood (pose_ll_), their maximum
  // in pose_top; false when no pose is measured this step.
  bool pose_likelihoods(const MotionSample* motion, double& pose_top);
  // Each state's likelihood over e^top (ws_.state_scaled_lik) and the per-CF masses
  // (ws_.cf_partial); returns their sum (0 or not finite: no state explains the sample).
  double scaled_likelihoods(const Measurement& m, double top, bool measure_pose, double pose_top);
  // The particles' new weights, the CF marginals and the ESS from a valid sum.
  void reweight(double sum, StepStatus& status);
  // Motion: state `to`, newly reached this step from `from`, takes from's belief over A's pose
  // (a state occupied at step stamp `occupied` keeps its own: its stayers outweigh a mover).
  void inherit_anchor(int from, int to, uint32_t occupied);
  // What this contact knew of A's pose, for the next one (anchor_[0]).
  void leave_contact();
  // CF marginals and ESS of the current weights (the steps that set them uniform).
  void marginals(StepStatus& status);

  const model::Model& model_;
  StateSpace space_;
  int n_ = 0;
  FilterWorkspace ws_;
  MemoryReport memory_;
  Rng rng_;
  FilterCounters counters_;
  double last_ess_ = 0;
  int n_touched_ = 0;  // this step's distinct states, ascending in ws_.touched (resample())
  // ws_.state_w and ws_.state_scaled_lik give this step's weight per state (false after a
  // restart).
  bool state_sums_valid_ = false;
  // Every particle is in "no contact" (after reset() and below the force threshold); otherwise
  // none is, as every move from a CF state lands on a CF state.
  bool all_none_ = true;
  // The system model split for predict(): a particle keeps its state outright with
  // probability 1 - move_mass_ (p_stay (1 - pose_move)); the others ("movers": pose steps of
  // mass pose_mass_, graph and "no contact" moves) draw the rest of the kernel. The movers
  // are picked by a comb, so the work runs per mover, not per particle.
  double pose_mass_ = 0, move_mass_ = 0;
  // Motion (pose_witness.h): per state its belief over A's pose, as the exact filter's; a state
  // is its particles' common belief. Untouched until a motion sample arrives.
  PoseWitness witness_;
  std::vector<AnchorBelief> anchor_;
  std::vector<uint32_t> anchor_stamp_;  // per state: the step stamp its anchor was set at
  std::vector<double> pose_ll_;         // per state: this step's pose log-likelihood
  bool motion_seen_ = false;
  int pose_countdown_ = 0;
  PoseMeasurement pose_;
  bool have_pose_ = false;
};

}  // namespace cfid::filter
