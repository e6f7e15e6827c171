// The estimator's filter over hybrid (CF, pose sample) states, as the offline commands and the
// cfid-estimator process see it: one step per wrench sample, the CF marginals after it.
// Two engines implement it (filter_params.h engine): the particle filter (particle_filter.h)
// and the exact discrete filter over the states that hold mass (exact_filter.h).
#pragma once

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "common/motion.h"
#include "common/wrench.h"
#include "estimator/filter/filter_params.h"
#include "estimator/filter/state_space.h"
#include "estimator/model/model.h"

namespace cfid::filter {

// Why a wrench is no measurement: NaN or infinite, or beyond params.max_force / max_torque.
// Both engines skip such a sample (StepStatus.invalid_input) before any likelihood is
// evaluated; the estimator process asks the same to report which it was.
enum class InputProblem { kNone, kNotFinite, kImplausible };
InputProblem input_problem(const Wrench& z, const FilterParams& params);

struct StepStatus {
  uint64_t step = 0;          // 1-based count of step() calls
  bool invalid_input = false; // NaN, infinite or implausible sample: skipped, belief unchanged
  bool in_contact = false;    // |f| >= force_threshold (invalid input: the held belief's)
  int most_likely = -1;       // CF index of the largest marginal; -1: no contact
  double p_most_likely = 1;
  double ess = 0;             // effective sample size after the update
  bool resampled = false;
  bool restarted = false;        // every weight vanished: restarted from the likelihood
  bool no_state_admits = false;  // no state has a positive likelihood: update skipped

  // most_likely and p_most_likely from a CF marginal and P(no contact).
  void set_most_likely(const Eigen::VectorXd& cf_belief, double p_none) {
    most_likely = -1;
    p_most_likely = p_none;
    for (Eigen::Index c = 0; c < cf_belief.size(); ++c) {
      if (cf_belief[c] > p_most_likely) {
        p_most_likely = cf_belief[c];
        most_likely = static_cast<int>(c);
      }
    }
  }
};

struct FilterCounters {
  uint64_t steps = 0;
  uint64_t invalid = 0;      // samples skipped (input_problem), of which
  uint64_t implausible = 0;  //   beyond max_force / max_torque
  uint64_t in_contact = 0;
  uint64_t resamples = 0;
  uint64_t restarts = 0;
  uint64_t no_state_admits = 0;
  uint64_t states_evaluated = 0;  // likelihood evaluations (distinct occupied states per step)
};

struct MemoryReport {
  size_t state_tables = 0;  // StateSpace
  size_t workspace = 0;     // particles, caches, beliefs
  size_t total = 0;
  size_t budget = 0;
  std::string describe() const;  // "filter memory: 1.2 MiB (tables 0.3 MiB, ...) of 64 MiB"
};

// What the filter of these params needs for this model (builds the tables to measure them).
MemoryReport memory_report(const model::Model& model, const FilterParams& params);
size_t required_bytes(const model::Model& model, const FilterParams& params);

class Filter {
 public:
  virtual ~Filter() = default;
  // Back to "no contact" (and the particle filter's RNG to its seed).
  virtual void reset() = 0;
  // One wrench sample, with B's pose in the robot's base frame at the same time when the input
  // has one (pose_witness.h; nullptr: none, late or dropped: the wrench alone decides, as
  // without motion).
  virtual StepStatus step(const Wrench& z, const MotionSample* motion) = 0;
  StepStatus step(const Wrench& z) { return step(z, nullptr); }
  virtual const Eigen::VectorXd& cf_belief() const = 0;  // n_cf marginals after the last step
  virtual double p_none() const = 0;
  virtual const FilterCounters& counters() const = 0;
  virtual const StateSpace& states() const = 0;
  virtual const MemoryReport& memory() const = 0;
  virtual int particles() const = 0;  // 0 for the exact engine
};

// The engine params.engine names. Throws cfid::InputError (params do not fit the model) or
// cfid::BudgetError (over params.memory_budget).
std::unique_ptr<Filter> make_filter(const model::Model& model, const FilterParams& params);

}  // namespace cfid::filter
