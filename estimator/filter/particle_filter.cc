#include "estimator/filter/particle_filter.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "common/demand.h"
#include "common/errors.h"

namespace cfid::filter {

namespace {

constexpr double kNegInf = -std::numeric_limits<double>::infinity();

std::string mib(size_t bytes) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.2f MiB", static_cast<double>(bytes) / (1024.0 * 1024.0));
  return buf;
}

}  // namespace

std::string MemoryReport::describe() const {
  return "filter memory: " + mib(total) + " (" + std::to_string(total) + " bytes: state tables " +
         mib(state_tables) + ", workspace " + mib(workspace) + ") of a budget of " + mib(budget);
}

void FilterWorkspace::allocate(int particles, int n_states, int n_cf) {
  const size_t n = static_cast<size_t>(particles);
  state.assign(n, 0);
  state_next.assign(n, 0);
  w.assign(n, 1.0 / particles);
  ll_cache.assign(n_states, 0.0);
  ll_stamp.assign(n_states, 0);
  lik_cache.assign(n_states, 0.0);
  lik_stamp.assign(n_states, 0);
  state_mass.assign(n_states, 0.0);
  cf_belief = Eigen::VectorXd::Zero(n_cf);
  p_none = 1;
  stamp = 0;
}

size_t FilterWorkspace::bytes_for(int particles, int n_states, int n_cf) {
  const size_t n = static_cast<size_t>(particles), s = static_cast<size_t>(n_states);
  return sizeof(FilterWorkspace) + n * (2 * sizeof(int32_t) + sizeof(double)) +
         s * (3 * sizeof(double) + 2 * sizeof(uint32_t)) + static_cast<size_t>(n_cf) * sizeof(double);
}

size_t FilterWorkspace::bytes() const {
  return sizeof(FilterWorkspace) + state.capacity() * sizeof(int32_t) +
         state_next.capacity() * sizeof(int32_t) + w.capacity() * sizeof(double) +
         ll_cache.capacity() * sizeof(double) + ll_stamp.capacity() * sizeof(uint32_t) +
         lik_cache.capacity() * sizeof(double) + lik_stamp.capacity() * sizeof(uint32_t) +
         state_mass.capacity() * sizeof(double) +
         static_cast<size_t>(cf_belief.size()) * sizeof(double);
}

static MemoryReport report_for(const StateSpace& space, const FilterParams& params) {
  MemoryReport r;
  r.state_tables = space.bytes();
  r.workspace = FilterWorkspace::bytes_for(params.particles, space.n_states(), space.n_cf());
  r.total = r.state_tables + r.workspace;
  r.budget = params.memory_budget;
  return r;
}

MemoryReport memory_report(const model::Model& model, const FilterParams& params) {
  return report_for(StateSpace(model, params), params);
}

size_t required_bytes(const model::Model& model, const FilterParams& params) {
  return memory_report(model, params).total;
}

ParticleFilter::ParticleFilter(const model::Model& model, const FilterParams& params)
    : model_(model), space_(model, params), n_(params.particles), rng_(params.seed) {
  memory_ = report_for(space_, params);
  if (memory_.total > memory_.budget) {
    throw BudgetError(memory_.describe() + ": over budget by " +
                      std::to_string(memory_.total - memory_.budget) +
                      " bytes (raise filter.memory_budget or lower filter.particles)");
  }
  ws_.allocate(n_, space_.n_states(), space_.n_cf());
  reset();
}

void ParticleFilter::reset() {
  rng_.reseed(space_.params().seed);
  std::fill(ws_.state.begin(), ws_.state.end(), 0);
  std::fill(ws_.w.begin(), ws_.w.end(), 1.0 / n_);
  ws_.cf_belief.setZero();
  ws_.p_none = 1;
  counters_ = FilterCounters{};
}

void ParticleFilter::pose_step(int32_t& s) {
  int count = 0;
  const int* nb = space_.pose_neighbours(s, count);
  if (count > 0) s = nb[rng_.below(static_cast<uint32_t>(count))];
}

int ParticleFilter::transition(int s) {
  const FilterParams& p = space_.params();
  const int n_cf = space_.n_cf();
  auto uniform_state_of = [&](int c) {
    return space_.first_state(c) + static_cast<int>(rng_.below(space_.n_poses(c)));
  };
  if (s == 0) return uniform_state_of(static_cast<int>(rng_.below(n_cf)));
  const double u = rng_.uniform();
  if (u < p.p_stay) {
    int32_t out = s;
    if (p.pose_move > 0 && rng_.uniform() < p.pose_move) pose_step(out);
    return out;
  }
  if (u < p.p_stay + p.p_neighbour) {
    int count = 0;
    const int* nb = space_.cf_neighbours(space_.cf_of(s), count);
    if (count == 0) return s;
    const int k = static_cast<int>(rng_.below(static_cast<uint32_t>(count)));
    const int entry = space_.entry_state(s, k);
    return entry >= 0 ? entry : uniform_state_of(nb[k]);
  }
  // Through "no contact": the last p_relocate of the interval lands anywhere.
  const int c = static_cast<int>(rng_.below(n_cf));
  if (u >= 1 - p.p_relocate) return uniform_state_of(c);
  const int landing = space_.through_none_state(s, c);
  return landing >= 0 ? landing : uniform_state_of(c);
}

void ParticleFilter::marginals(StepStatus& status) {
  ws_.cf_belief.setZero();
  double none = 0, sum_sq = 0;
  for (int i = 0; i < n_; ++i) {
    const double w = ws_.w[i];
    const int c = space_.cf_of(ws_.state[i]);
    if (c < 0) none += w;
    else ws_.cf_belief[c] += w;
    sum_sq += w * w;
  }
  ws_.p_none = none;
  status.ess = sum_sq > 0 ? 1.0 / sum_sq : 0;
  status.most_likely = -1;
  status.p_most_likely = none;
  for (int c = 0; c < space_.n_cf(); ++c) {
    if (ws_.cf_belief[c] > status.p_most_likely) {
      status.p_most_likely = ws_.cf_belief[c];
      status.most_likely = c;
    }
  }
}

void ParticleFilter::resample() {
  const bool stratified = space_.params().resampling == Resampling::kStratified;
  const double step = 1.0 / n_;
  double u = stratified ? 0 : rng_.uniform() * step;
  double cumulative = ws_.w[0];
  int i = 0;
  for (int j = 0; j < n_; ++j) {
    const double target = stratified ? (j + rng_.uniform()) * step : u + j * step;
    while (target > cumulative && i + 1 < n_) cumulative += ws_.w[++i];
    ws_.state_next[j] = ws_.state[i];
  }
  ws_.state.swap(ws_.state_next);
  std::fill(ws_.w.begin(), ws_.w.end(), step);
  const double rough = space_.params().roughening;
  if (rough > 0) {
    for (int j = 0; j < n_; ++j)
      if (ws_.state[j] != 0 && rng_.uniform() < rough) pose_step(ws_.state[j]);
  }
}

void ParticleFilter::restart_from_likelihood(const Measurement& m, StepStatus& status) {
  const int n_states = space_.n_states();
  double best = kNegInf;
  for (int s = 1; s < n_states; ++s) {
    if (ws_.ll_stamp[s] != ws_.stamp) {
      ws_.ll_cache[s] = space_.log_likelihood(s, m);
      ws_.ll_stamp[s] = ws_.stamp;
    }
    best = std::max(best, ws_.ll_cache[s]);
  }
  if (best == kNegInf) {
    // Nothing explains this sample: keep the predicted particles, skip the update.
    status.no_state_admits = true;
    ++counters_.no_state_admits;
      std::fill(ws_.w.begin(), ws_.w.end(), 1.0 / n_);
    return;
  }
  status.restarted = true;
  ++counters_.restarts;
  double total = 0;
  ws_.state_mass[0] = 0;
  for (int s = 1; s < n_states; ++s) {
    total += std::exp(ws_.ll_cache[s] - best);
    ws_.state_mass[s] = total;  // cumulative
  }
  const double step = total / n_;
  const double u = rng_.uniform() * step;
  int s = 1;
  for (int j = 0; j < n_; ++j) {
    const double target = u + j * step;
    while (ws_.state_mass[s] < target && s + 1 < n_states) ++s;
    ws_.state[j] = s;
  }
  std::fill(ws_.w.begin(), ws_.w.end(), 1.0 / n_);
}

StepStatus ParticleFilter::step(const Wrench& z) {
  StepStatus status;
  status.step = ++counters_.steps;
  if (!StateSpace::valid(z)) {
    // Skipped: the belief stays what the last step reported.
    status.invalid_input = true;
    ++counters_.invalid;
    status.in_contact = ws_.p_none < 1;
    status.most_likely = -1;
    status.p_most_likely = ws_.p_none;
    for (int c = 0; c < space_.n_cf(); ++c) {
      if (ws_.cf_belief[c] > status.p_most_likely) {
        status.p_most_likely = ws_.cf_belief[c];
        status.most_likely = c;
      }
    }
    status.ess = last_ess_;
    return status;
  }
  if (!space_.in_contact(z)) {
    std::fill(ws_.state.begin(), ws_.state.end(), 0);
      std::fill(ws_.w.begin(), ws_.w.end(), 1.0 / n_);
    marginals(status);
    return status;
  }
  status.in_contact = true;
  ++counters_.in_contact;
  Measurement m;
  space_.prepare(z, m);

  // A new cache generation; on wrap-around clear the stamps.
  if (++ws_.stamp == 0) {
    std::fill(ws_.ll_stamp.begin(), ws_.ll_stamp.end(), 0);
    std::fill(ws_.lik_stamp.begin(), ws_.lik_stamp.end(), 0);
    ws_.stamp = 1;
  }
  // Predict, and the likelihood once per distinct state; `best` over live particles scales
  // the weights (linear weights times exp(ll - best): one exp per state, not per particle).
  double best = kNegInf;
  for (int i = 0; i < n_; ++i) {
    const int s = transition(ws_.state[i]);
    ws_.state[i] = s;
    if (ws_.ll_stamp[s] != ws_.stamp) {
      ws_.ll_cache[s] = space_.log_likelihood(s, m);
      ws_.ll_stamp[s] = ws_.stamp;
    }
    if (ws_.w[i] > 0 && ws_.ll_cache[s] > best) best = ws_.ll_cache[s];
  }
  double sum = 0;
  if (best > kNegInf) {
    for (int i = 0; i < n_; ++i) {
      const int s = ws_.state[i];
      if (ws_.lik_stamp[s] != ws_.stamp) {
        ws_.lik_cache[s] = std::exp(ws_.ll_cache[s] - best);
        ws_.lik_stamp[s] = ws_.stamp;
      }
      const double w = ws_.w[i] * ws_.lik_cache[s];
      ws_.w[i] = w;
      sum += w;
    }
  }
  if (!(sum > 0) || !std::isfinite(sum)) {
    restart_from_likelihood(m, status);
  } else {
    const double inv = 1.0 / sum;
    for (int i = 0; i < n_; ++i) ws_.w[i] *= inv;
  }
  marginals(status);
  last_ess_ = status.ess;
  if (status.ess < space_.params().resample_threshold * n_) {
    resample();
    status.resampled = true;
    ++counters_.resamples;
  }
  return status;
}

}  // namespace cfid::filter
