#include "estimator/filter/exact_filter.h"

#include <cmath>
#include <limits>

namespace cfid::filter {

ExactFilter::ExactFilter(const model::Model& model, const FilterParams& params)
    : space_(model, params) {
  const int n = space_.n_states();
  belief_ = Eigen::VectorXd::Zero(n);
  predicted_ = Eigen::VectorXd::Zero(n);
  ll_ = Eigen::VectorXd::Zero(n);
  cf_mass_ = Eigen::VectorXd::Zero(space_.n_cf());
  cf_belief_ = Eigen::VectorXd::Zero(space_.n_cf());
  reset();
}

void ExactFilter::reset() {
  belief_.setZero();
  belief_[0] = 1;
  cf_belief_.setZero();
  p_none_ = 1;
  counters_ = FilterCounters{};
}

void ExactFilter::predict() {
  const FilterParams& p = space_.params();
  const int n = space_.n_states(), n_cf = space_.n_cf();
  predicted_.setZero();
  cf_mass_.setZero();
  // Mass that lands on a uniform CF and pose: the jumps through "no contact" that are uniform
  // (through_none_pose: uniform, or p_relocate). The contact onset (from "no contact") lands
  // by the onset distribution.
  double jump = 0;
  const double onset = belief_[0];
  for (int s = 1; s < n; ++s) {
    const double m = belief_[s];
    if (m == 0) continue;
    int count = 0;
    const int* nb = space_.pose_neighbours(s, count);
    const double stay = m * p.p_stay;
    if (count > 0 && p.pose_move > 0) {
      predicted_[s] += stay * (1 - p.pose_move);
      const double each = stay * p.pose_move / count;
      for (int k = 0; k < count; ++k) predicted_[nb[k]] += each;
    } else {
      predicted_[s] += stay;
    }
    int cf_count = 0;
    const int* cf_nb = space_.cf_neighbours(space_.cf_of(s), cf_count);
    if (cf_count > 0) {
      const double each = m * p.p_neighbour / cf_count;
      for (int k = 0; k < cf_count; ++k) {
        const int entry = space_.entry_state(s, k);
        if (entry >= 0) predicted_[entry] += each;
        else cf_mass_[cf_nb[k]] += each;
      }
    } else {
      predicted_[s] += m * p.p_neighbour;
    }
    if (space_.through_none_state(s, 0) >= 0) {
      const double each = m * (p.p_through_none - p.p_relocate) / n_cf;
      for (int c = 0; c < n_cf; ++c) predicted_[space_.through_none_state(s, c)] += each;
      jump += m * p.p_relocate;
    } else {
      jump += m * p.p_through_none;
    }
  }
  for (int c = 0; c < n_cf; ++c) {
    const double mass = cf_mass_[c] + jump / n_cf + onset * space_.onset_probability(c);
    const int first = space_.first_state(c), count = space_.n_poses(c);
    for (int k = 0; k < count; ++k) predicted_[first + k] += mass / count;
  }
}

void ExactFilter::marginals(StepStatus& status) {
  cf_belief_.setZero();
  double sum_sq = 0;
  for (int s = 1; s < space_.n_states(); ++s) {
    cf_belief_[space_.cf_of(s)] += belief_[s];
    sum_sq += belief_[s] * belief_[s];
  }
  p_none_ = belief_[0];
  sum_sq += p_none_ * p_none_;
  status.ess = sum_sq > 0 ? 1.0 / sum_sq : 0;
  status.set_most_likely(cf_belief_, p_none_);
}

StepStatus ExactFilter::step(const Wrench& z) {
  StepStatus status;
  status.step = ++counters_.steps;
  if (!StateSpace::valid(z)) {
    status.invalid_input = true;
    ++counters_.invalid;
    marginals(status);
    return status;
  }
  if (!space_.in_contact(z)) {
    belief_.setZero();
    belief_[0] = 1;
    marginals(status);
    return status;
  }
  status.in_contact = true;
  ++counters_.in_contact;
  Measurement m;
  space_.prepare(z, m);
  predict();
  const int n = space_.n_states();
  double best = -std::numeric_limits<double>::infinity();
  for (int s = 1; s < n; ++s) {
    ll_[s] = space_.log_likelihood(s, m);
    if (predicted_[s] > 0) best = std::max(best, ll_[s] + std::log(predicted_[s]));
  }
  if (best == -std::numeric_limits<double>::infinity()) {
    // The particle filter's restart: the posterior from the likelihood alone.
    double top = -std::numeric_limits<double>::infinity();
    for (int s = 1; s < n; ++s) top = std::max(top, ll_[s]);
    if (top == -std::numeric_limits<double>::infinity()) {
      status.no_state_admits = true;
      ++counters_.no_state_admits;
      belief_ = predicted_;
    } else {
      status.restarted = true;
      ++counters_.restarts;
      belief_[0] = 0;
      for (int s = 1; s < n; ++s) belief_[s] = std::exp(ll_[s] - top);
    }
  } else {
    belief_[0] = 0;
    for (int s = 1; s < n; ++s)
      belief_[s] = predicted_[s] > 0 ? std::exp(ll_[s] + std::log(predicted_[s]) - best) : 0;
  }
  belief_ /= belief_.sum();
  marginals(status);
  return status;
}

}  // namespace cfid::filter
