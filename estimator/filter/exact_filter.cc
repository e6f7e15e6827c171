#include "estimator/filter/exact_filter.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "common/errors.h"

namespace cfid::filter {

MemoryReport ExactFilter::memory_for(const StateSpace& space, const FilterParams& params) {
  const size_t n = static_cast<size_t>(space.n_states()), n_cf = static_cast<size_t>(space.n_cf());
  MemoryReport r;
  r.state_tables = space.bytes();
  r.workspace = sizeof(ExactFilter) + n * (3 * sizeof(double) + 2 * sizeof(int) + sizeof(uint32_t)) +
                2 * n_cf * sizeof(double);
  if (params.motion_witness != MotionWitness::kOff) {
    r.state_tables += PoseWitness::bytes_for(space.n_states());
    r.workspace += n * (2 * sizeof(AnchorBelief) + sizeof(int) + sizeof(double));
  }
  r.total = r.state_tables + r.workspace;
  r.budget = params.memory_budget;
  return r;
}

ExactFilter::ExactFilter(const model::Model& model, const FilterParams& params, double prune)
    : space_(model, params), prune_(prune), witness_(model, params) {
  memory_ = memory_for(space_, params);
  if (memory_.total > memory_.budget)
    throw BudgetError(memory_.describe() + ": over budget by " +
                      std::to_string(memory_.total - memory_.budget) +
                      " bytes (raise filter.memory_budget)");
  const int n = space_.n_states();
  belief_ = Eigen::VectorXd::Zero(n);
  predicted_ = Eigen::VectorXd::Zero(n);
  ll_ = Eigen::VectorXd::Zero(n);
  cf_mass_ = Eigen::VectorXd::Zero(space_.n_cf());
  cf_belief_ = Eigen::VectorXd::Zero(space_.n_cf());
  stamp_.assign(static_cast<size_t>(n), 0);
  active_.reserve(static_cast<size_t>(n));
  touched_.reserve(static_cast<size_t>(n));
  if (witness_.enabled()) {
    anchor_.assign(static_cast<size_t>(n), AnchorBelief{});
    anchor_next_.assign(static_cast<size_t>(n), AnchorBelief{});
    from_.assign(static_cast<size_t>(n), 0);
    from_mass_.assign(static_cast<size_t>(n), 0);
  }
  reset();
}

void ExactFilter::reset() {
  belief_.setZero();
  belief_[0] = 1;
  predicted_.setZero();
  active_.clear();
  touched_.clear();
  cf_belief_.setZero();
  p_none_ = 1;
  have_last_ = false;
  counters_ = FilterCounters{};
  motion_seen_ = false;
  pose_countdown_ = 0;
  have_pose_ = false;
  for (auto& a : anchor_) a.known = false;
}

void ExactFilter::add(int s, double mass, int from) {
  if (stamp_[s] != generation_) {
    stamp_[s] = generation_;
    predicted_[s] = 0;
    touched_.push_back(s);
    if (motion_seen_) {
      from_[s] = from;
      from_mass_[s] = mass;
    }
  } else if (motion_seen_ && mass > from_mass_[s]) {
    from_[s] = from;
    from_mass_[s] = mass;
  }
  predicted_[s] += mass;
}

void ExactFilter::predict() {
  const FilterParams& p = space_.params();
  const int n_cf = space_.n_cf();
  // A new generation of touched states (on wrap-around the stamps start over).
  if (++generation_ == 0) {
    std::fill(stamp_.begin(), stamp_.end(), 0);
    generation_ = 1;
  }
  touched_.clear();
  cf_mass_.setZero();
  // Mass that lands on a uniform CF and pose: the jumps through "no contact" that are uniform
  // (through_none_pose: uniform, or p_relocate). The contact onset (from "no contact") lands
  // by the onset distribution.
  double jump = 0;
  const double onset = belief_[0];
  const bool gated = space_.gated() && have_last_;
  for (const int s : active_) {
    const double m = belief_[s];
    int count = 0;
    const int* nb = space_.pose_neighbours(s, count);
    const double stay = m * p.p_stay;
    if (count > 0 && p.pose_move > 0) {
      add(s, stay * (1 - p.pose_move), s);
      const double each = stay * p.pose_move / count;
      for (int k = 0; k < count; ++k) {
        const double g = gated ? space_.gate(s, k, last_) : 1.0;
        if (g > 0) add(nb[k], each * g, s);
        add(s, each * (1 - g), s);
      }
    } else {
      add(s, stay, s);
    }
    int cf_count = 0;
    const int* cf_nb = space_.cf_neighbours(space_.cf_of(s), cf_count);
    if (cf_count > 0) {
      const double each = m * p.p_neighbour / cf_count;
      for (int k = 0; k < cf_count; ++k) {
        const int entry = space_.entry_state(s, k);
        if (entry < 0) {
          cf_mass_[cf_nb[k]] += each;
          continue;
        }
        double accept = space_.landing_accept(s, cf_nb[k]);
        if (gated && accept > 0) accept *= space_.gate(s, count + k, last_);
        if (accept > 0) add(entry, each * accept, s);
        add(s, each * (1 - accept), s);
      }
    } else {
      add(s, m * p.p_neighbour, s);
    }
    if (space_.through_none_state(s, 0) >= 0) {
      const double each = m * (p.p_through_none - p.p_relocate) / n_cf;
      for (int c = 0; c < n_cf; ++c) {
        const double accept = space_.landing_accept(s, c);
        if (accept > 0) add(space_.through_none_state(s, c), each * accept, s);
        add(s, each * (1 - accept), s);
      }
      jump += m * p.p_relocate;
    } else {
      jump += m * p.p_through_none;
    }
  }
  for (int c = 0; c < n_cf; ++c) {
    const double mass = cf_mass_[c] + jump / n_cf + onset * space_.onset_probability(c);
    if (!(mass > 0)) continue;
    const int first = space_.first_state(c), count = space_.n_poses(c);
    // Mass from anywhere (the onset, uniform jumps) carries what the last contact knew of A.
    for (int k = 0; k < count; ++k) add(first + k, mass / count, 0);
  }
}

void ExactFilter::marginals(StepStatus& status) {
  cf_belief_.setZero();
  double sum_sq = 0;
  for (const int s : active_) {
    cf_belief_[space_.cf_of(s)] += belief_[s];
    sum_sq += belief_[s] * belief_[s];
  }
  p_none_ = belief_[0];
  sum_sq += p_none_ * p_none_;
  status.ess = sum_sq > 0 ? 1.0 / sum_sq : 0;
  status.set_most_likely(cf_belief_, p_none_);
}

void ExactFilter::to_none() {
  if (motion_seen_ && !active_.empty()) {
    // What the contact that ended knew of A's pose, for the next one.
    AnchorBelief left;
    witness_.leave(active_.data(), static_cast<int>(active_.size()), belief_.data(), anchor_.data(),
                   left);
    anchor_[0] = left;
    have_pose_ = false;
  }
  pose_countdown_ = 0;
  for (const int s : active_) belief_[s] = 0;
  active_.clear();
  belief_[0] = 1;
}

StepStatus ExactFilter::step(const Wrench& z, const MotionSample* motion) {
  StepStatus status;
  status.step = ++counters_.steps;
  if (motion != nullptr && witness_.enabled() && !motion_seen_) {
    // From the first motion sample on, every state carries its belief over A's pose.
    motion_seen_ = true;
    anchor_[0].known = false;
  }
  if (!space_.valid(z)) {
    if (input_problem(z, space_.params()) == InputProblem::kImplausible) ++counters_.implausible;
    status.invalid_input = true;
    ++counters_.invalid;
    marginals(status);
    return status;
  }
  if (!space_.in_contact(z)) {
    have_last_ = false;
    to_none();
    marginals(status);
    return status;
  }
  status.in_contact = true;
  ++counters_.in_contact;
  Measurement m;
  space_.prepare(z, m);
  predict();
  bool measure_pose = false;
  if (motion_seen_) {
    for (const int s : touched_) {
      anchor_next_[s] = anchor_[from_[s]];
      witness_.enter(from_[s], s, anchor_next_[s]);
    }
    anchor_next_[0] = anchor_[0];
    if (motion != nullptr && --pose_countdown_ <= 0) {
      const PoseMeasurement previous = pose_;
      witness_.prepare(*motion, have_pose_ ? &previous : nullptr, pose_);
      have_pose_ = true;
      measure_pose = true;
      pose_countdown_ = space_.params().motion_every;
    }
  }
  constexpr double kNegInf = -std::numeric_limits<double>::infinity();
  double best = kNegInf;
  for (const int s : touched_) {
    ll_[s] = predicted_[s] > 0 ? space_.log_likelihood(s, m) : kNegInf;
    if (measure_pose && predicted_[s] > 0)
      ll_[s] += witness_.update(s, pose_, anchor_next_[s], anchor_next_[s]);
    if (predicted_[s] > 0) best = std::max(best, ll_[s] + std::log(predicted_[s]));
  }
  counters_.states_evaluated += touched_.size();
  for (const int s : active_) belief_[s] = 0;
  belief_[0] = 0;
  active_.clear();
  if (best == kNegInf) {
    // The particle filter's restart: the posterior from the likelihood alone, over every state.
    const int n = space_.n_states();
    double top = kNegInf;
    for (int s = 1; s < n; ++s) top = std::max(top, ll_[s] = space_.log_likelihood(s, m));
    if (top == kNegInf) {
      status.no_state_admits = true;
      ++counters_.no_state_admits;
      for (const int s : touched_) belief_[s] = predicted_[s];
    } else {
      status.restarted = true;
      ++counters_.restarts;
      for (int s = 1; s < n; ++s) belief_[s] = std::exp(ll_[s] - top);
      touched_.clear();
      for (int s = 1; s < n; ++s) touched_.push_back(s);
      if (motion_seen_)
        for (int s = 1; s < n; ++s) {
          anchor_next_[s] = anchor_[0];
          witness_.enter(0, s, anchor_next_[s]);
        }
    }
  } else {
    for (const int s : touched_)
      belief_[s] = predicted_[s] > 0 ? std::exp(ll_[s] + std::log(predicted_[s]) - best) : 0;
  }
  // Normalise, and drop the states below prune_ times the largest (their mass would need
  // -log(prune_) nats of evidence to matter; the states left are the next step's work).
  double sum = 0, top = 0;
  for (const int s : touched_) {
    sum += belief_[s];
    top = std::max(top, belief_[s]);
  }
  const double cut = prune_ * top;
  double kept = 0;
  for (const int s : touched_) {
    if (belief_[s] > cut && belief_[s] > 0) {
      active_.push_back(s);
      kept += belief_[s];
    } else {
      belief_[s] = 0;
    }
  }
  (void)sum;
  const double scale = kept > 0 ? 1.0 / kept : 0;
  for (const int s : active_) belief_[s] *= scale;
  std::sort(active_.begin(), active_.end());
  if (motion_seen_) anchor_.swap(anchor_next_);
  marginals(status);
  last_ = m;
  have_last_ = true;
  return status;
}

}  // namespace cfid::filter
