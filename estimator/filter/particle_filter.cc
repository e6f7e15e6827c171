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

}  // namespace

void FilterWorkspace::allocate(int particles, const StateSpace& space) {
  const int n_states = space.n_states(), n_cf = space.n_cf();
  const size_t n = static_cast<size_t>(particles);
  memo.allocate(space);
  state.assign(n, 0);
  state_next.assign(n, 0);
  w.assign(n, 1.0 / particles);
  state_ll_main.assign(n_states, 0.0);
  state_w.assign(n_states, 0.0);
  state_step_stamp.assign(n_states, 0);
  state_scaled_lik.assign(n_states, 0.0);
  touched.assign(n_states, 0);
  touched_bits.assign((static_cast<size_t>(n_states) + 63) / 64, 0);
  state_mass.assign(n_states, 0.0);
  cf_partial.assign(static_cast<size_t>(kPartialSums) * (n_cf + 1), 0.0);
  cf_belief = Eigen::VectorXd::Zero(n_cf);
  have_last = false;
  p_none = 1;
  stamp = 0;
}

size_t FilterWorkspace::bytes_for(int particles, const StateSpace& space) {
  const int n_cf = space.n_cf();
  const size_t n = static_cast<size_t>(particles), s = static_cast<size_t>(space.n_states());
  return sizeof(FilterWorkspace) + LikelihoodMemo::bytes_for(space) +
         n * (2 * sizeof(int32_t) + sizeof(double)) +
         s * (4 * sizeof(double) + sizeof(uint32_t) + sizeof(int32_t)) +
         static_cast<size_t>(kPartialSums) * (n_cf + 1) * sizeof(double) +
         (s + 63) / 64 * sizeof(uint64_t) + static_cast<size_t>(n_cf) * sizeof(double);
}

size_t FilterWorkspace::bytes() const {
  return sizeof(FilterWorkspace) + memo.bytes() + state.capacity() * sizeof(int32_t) +
         state_next.capacity() * sizeof(int32_t) + w.capacity() * sizeof(double) +
         state_ll_main.capacity() * sizeof(double) +
         state_step_stamp.capacity() * sizeof(uint32_t) + state_w.capacity() * sizeof(double) +
         state_scaled_lik.capacity() * sizeof(double) + touched.capacity() * sizeof(int32_t) +
         state_mass.capacity() * sizeof(double) + cf_partial.capacity() * sizeof(double) +
         touched_bits.capacity() * sizeof(uint64_t) +
         static_cast<size_t>(cf_belief.size()) * sizeof(double);
}

MemoryReport ParticleFilter::memory_for(const StateSpace& space, const FilterParams& params) {
  MemoryReport r;
  r.state_tables = space.bytes();
  r.workspace = FilterWorkspace::bytes_for(params.particles, space);
  if (params.motion_witness != MotionWitness::kOff) {
    const size_t n = static_cast<size_t>(space.n_states());
    r.state_tables += PoseWitness::bytes_for(space.n_states());
    r.workspace += n * (sizeof(AnchorBelief) + sizeof(uint32_t) + sizeof(double));
  }
  r.total = r.state_tables + r.workspace;
  r.budget = params.memory_budget;
  return r;
}

ParticleFilter::ParticleFilter(const model::Model& model, const FilterParams& params)
    : model_(model), space_(model, params), n_(params.particles), rng_(params.seed),
      witness_(model, params) {
  memory_ = memory_for(space_, params);
  if (memory_.total > memory_.budget) {
    throw BudgetError(memory_.describe() + ": over budget by " +
                      std::to_string(memory_.total - memory_.budget) +
                      " bytes (raise filter.memory_budget or lower filter.particles)");
  }
  ws_.allocate(n_, space_);
  const FilterParams& p = space_.params();
  pose_mass_ = p.pose_move > 0 ? p.p_stay * p.pose_move : 0.0;
  // The movers' share as a sum of the parts it is split into (1 - stay_mass_ differs from it
  // by rounding, which would send a few movers past the last interval).
  move_mass_ = pose_mass_ + p.p_neighbour + p.p_through_none;
  if (witness_.enabled()) {
    const size_t n_states = static_cast<size_t>(space_.n_states());
    anchor_.assign(n_states, AnchorBelief{});
    anchor_stamp_.assign(n_states, 0);
    pose_ll_.assign(n_states, 0.0);
  }
  reset();
}

void ParticleFilter::reset() {
  rng_.reseed(space_.params().seed);
  std::fill(ws_.state.begin(), ws_.state.end(), 0);
  std::fill(ws_.w.begin(), ws_.w.end(), 1.0 / n_);
  ws_.cf_belief.setZero();
  ws_.p_none = 1;
  ws_.memo.invalidate();  // not needed for the values (the memo changes none), for the work
  ws_.have_last = false;
  all_none_ = true;
  counters_ = FilterCounters{};
  motion_seen_ = false;
  pose_countdown_ = 0;
  have_pose_ = false;
  for (auto& a : anchor_) a.known = false;
}

void ParticleFilter::pose_step(int32_t& s) {
  int count = 0;
  const int* nb = space_.pose_neighbours(s, count);
  if (count > 0) s = nb[rng_.below(static_cast<uint32_t>(count))];
}

namespace {

// Index floor(r * count) of a uniform r in [0, 1), and r's remainder, uniform in [0, 1) and
// independent of the index: one uniform serves a chain of choices.
int split(double& r, int count) {
  const double x = r * count;
  int k = static_cast<int>(x);
  if (k >= count) k = count - 1;  // r a rounding step below 1
  r = x - k;
  return k;
}

}  // namespace

int ParticleFilter::taken(int s, int to, double accept) {
  if (accept >= 1) return to;
  return rng_.uniform() < accept ? to : s;
}

int ParticleFilter::move(int s, double v) {
  CFID_DEMAND(s > 0);  // "no contact" particles all land at the contact onset in predict()
  const FilterParams& p = space_.params();
  const bool gated = space_.gated() && ws_.have_last;
  // Given no outright stay, x is uniform on the movers' mass, split as the kernel is: the pose
  // steps of the stay interval (pose_mass_), then p_neighbour, then p_through_none (its last
  // p_relocate lands anywhere). Every choice below reads the rest of the same uniform.
  double x = v * move_mass_;
  if (x < pose_mass_) {
    int count = 0;
    const int* nb = space_.pose_neighbours(s, count);
    if (count == 0) return s;
    double r = x / pose_mass_;
    const int k = split(r, count);
    return taken(s, nb[k], gated ? space_.gate(s, k, ws_.last) : 1.0);
  }
  x -= pose_mass_;
  if (x < p.p_neighbour) {
    int count = 0;
    const int* nb = space_.cf_neighbours(space_.cf_of(s), count);
    if (count == 0) return s;
    double r = x / p.p_neighbour;
    const int k = split(r, count);
    const int entry = space_.entry_state(s, k);
    if (entry < 0) return space_.first_state(nb[k]) + split(r, space_.n_poses(nb[k]));
    int pose_count = 0;
    space_.pose_neighbours(s, pose_count);
    double accept = space_.landing_accept(s, nb[k]);
    if (gated && accept > 0) accept *= space_.gate(s, pose_count + k, ws_.last);
    return taken(s, entry, accept);
  }
  x -= p.p_neighbour;
  if (!(p.p_through_none > 0)) return s;  // x past the last interval by rounding
  double r = std::min(x / p.p_through_none, 1.0);
  const int c = split(r, space_.n_cf());
  const double relocate = p.p_relocate / p.p_through_none;
  if (r >= 1 - relocate) {
    r = std::min((r - (1 - relocate)) / relocate, 1.0);
    return space_.first_state(c) + split(r, space_.n_poses(c));
  }
  const int landing = space_.through_none_state(s, c);
  if (landing >= 0) return taken(s, landing, space_.landing_accept(s, c));
  r /= 1 - relocate;
  return space_.first_state(c) + split(r, space_.n_poses(c));
}

void ParticleFilter::predict() {
  int32_t* state = ws_.state.data();
  if (all_none_) {
    // From "no contact" every particle lands on a uniform CF and pose, drawn systematically
    // (the i-th particle at (i + u) / N of the CFs, its remainder picking the pose), so every
    // CF and pose gets its share to within one particle, sorted by state. The onset
    // distribution is carried by the weights (importance sampling with a uniform proposal):
    // landing by the onset distribution itself would leave a CF of two contacts a fraction of
    // a particle per pose, and the first wrenches that do fit one would find none there.
    const double u = rng_.uniform();
    for (int i = 0; i < n_; ++i) {
      double r = (i + u) / n_;
      const int c = split(r, space_.n_cf());
      state[i] = space_.first_state(c) + split(r, space_.n_poses(c));
      if (motion_seen_) inherit_anchor(0, state[i], ws_.stamp - 1);
    }
    if (!space_.uniform_onset()) {  // else the weights stay 1 / N
      double* w = ws_.w.data();
      double total = 0;
      for (int i = 0; i < n_; ++i) total += w[i] = space_.onset_probability(space_.cf_of(state[i]));
      const double scale = 1.0 / total;
      for (int i = 0; i < n_; ++i) w[i] *= scale;
    }
    all_none_ = false;
    return;
  }
  if (!(move_mass_ > 0)) return;  // nobody moves
  // Low-variance sampling of the moves (the transition's counterpart of systematic
  // resampling). A comb with teeth 1 / move_mass_ apart at a uniform offset picks the movers:
  // each particle moves with probability move_mass_, and their number is within one of
  // N move_mass_. Movers of one state in a row (the particles are sorted by state after
  // resampling) draw their moves from frac(W + j phi), j = 0, 1, ..., a low-discrepancy
  // sequence from a fresh uniform start W per run, so that they fill the kernel's proportions
  // (pose step, graph neighbour, CF through "no contact", pose) evenly rather than by
  // independent draws. W is new for every run and every step, so each mover's uniform is
  // independent of its state and of the past: each particle still moves exactly by the
  // kernel (a sequence across runs or steps would correlate a particle's next move with the
  // last, which the kernel test in test_particle_filter.cc catches).
  constexpr double kGolden = 0.6180339887498949;  // the most evenly spreading step (1 / phi)
  // At least 1: a move_mass_ a rounding step above 1 must not move a particle twice.
  const double spacing = std::max(1.0, 1.0 / move_mass_);
  int run_state = -1;
  double v = 0;
  for (double x = rng_.uniform() * spacing; x < n_; x += spacing) {
    const int i = static_cast<int>(x);
    if (state[i] != run_state) {
      run_state = state[i];
      v = rng_.uniform();
    } else {
      v += kGolden;
      if (v >= 1) v -= 1;
    }
    const int from = state[i];
    state[i] = move(from, v);
    if (motion_seen_ && state[i] != from) inherit_anchor(from, state[i], ws_.stamp - 1);
  }
}

void ParticleFilter::inherit_anchor(int from, int to, uint32_t occupied) {
  const uint32_t stamp = ws_.stamp;
  if (ws_.state_step_stamp[to] == occupied || anchor_stamp_[to] == stamp) return;
  anchor_[to] = anchor_[from];
  witness_.enter(from, to, anchor_[to]);
  anchor_stamp_[to] = stamp;
}

void ParticleFilter::leave_contact() {
  double* mass = ws_.state_mass.data();
  int32_t* states = ws_.touched.data();
  uint64_t* seen = ws_.touched_bits.data();  // all clear between uses
  int count = 0;
  for (int i = 0; i < n_; ++i) {
    const int s = ws_.state[i];
    const uint64_t bit = uint64_t(1) << (s & 63);
    if (!(seen[s >> 6] & bit)) {
      seen[s >> 6] |= bit;
      states[count++] = s;
      mass[s] = 0;
    }
    mass[s] += ws_.w[i];
  }
  for (int k = 0; k < count; ++k) seen[states[k] >> 6] = 0;
  AnchorBelief left;
  witness_.leave(states, count, mass, anchor_.data(), left);
  anchor_[0] = left;
  have_pose_ = false;
  pose_countdown_ = 0;
}

void ParticleFilter::marginals(StepStatus& status) {
  constexpr int kP = FilterWorkspace::kPartialSums;
  const int slots = space_.n_cf() + 1;  // slot 0: "no contact", slot c + 1: CF c
  double* partial = ws_.cf_partial.data();
  std::fill(ws_.cf_partial.begin(), ws_.cf_partial.end(), 0.0);
  double sum_sq[kP] = {};
  const double* w = ws_.w.data();
  const int32_t* state = ws_.state.data();
  int i = 0;
  for (; i + kP <= n_; i += kP) {
    for (int l = 0; l < kP; ++l) {
      const double wi = w[i + l];
      partial[l * slots + space_.cf_of(state[i + l]) + 1] += wi;
      sum_sq[l] += wi * wi;
    }
  }
  for (; i < n_; ++i) {
    const double wi = w[i];
    partial[space_.cf_of(state[i]) + 1] += wi;
    sum_sq[0] += wi * wi;
  }
  double none = 0;
  for (int l = 0; l < kP; ++l) none += partial[l * slots];
  for (int c = 0; c < space_.n_cf(); ++c) {
    double b = 0;
    for (int l = 0; l < kP; ++l) b += partial[l * slots + c + 1];
    ws_.cf_belief[c] = b;
  }
  double sq = 0;
  for (int l = 0; l < kP; ++l) sq += sum_sq[l];
  ws_.p_none = none;
  status.ess = sq > 0 ? 1.0 / sq : 0;
  status.set_most_likely(ws_.cf_belief, none);
}

void ParticleFilter::resample() {
  // A particle is its state and nothing else, so resampling needs only the weight per state.
  // The comb runs over the states in ascending order (CF by CF, as the states are numbered),
  // so every state and every CF gets a count within one particle of N times its weight
  // (systematic resampling over the particles in their own order only bounds the total), and
  // the particles come out sorted by state, which predict()'s stratified moves rely on.
  // The weight per state: after an update, its particles' old weight sum times its scaled
  // likelihood (step() has both); after a restart, which placed the particles anew, summed
  // over all states (a rare path).
  const int32_t* touched = ws_.touched.data();
  double* mass = ws_.state_mass.data();
  int n_states = n_touched_;
  if (state_sums_valid_) {
    const double* state_w = ws_.state_w.data();
    const double* lik = ws_.state_scaled_lik.data();
    for (int t = 0; t < n_touched_; ++t) mass[touched[t]] = state_w[touched[t]] * lik[touched[t]];
  } else {
    n_states = space_.n_states();
    std::fill(ws_.state_mass.begin(), ws_.state_mass.end(), 0.0);
    for (int i = 0; i < n_; ++i) mass[ws_.state[i]] += ws_.w[i];
    for (int s = 0; s < n_states; ++s) ws_.touched[s] = s;
  }
  const bool stratified = space_.params().resampling == Resampling::kStratified;
  const double step = 1.0 / n_;
  const double u = stratified ? 0 : rng_.uniform() * step;
  int32_t* next = ws_.state_next.data();
  double cumulative = 0, target = stratified ? rng_.uniform() * step : u;  // tooth j
  int j = 0, last = -1;
  for (int t = 0; t < n_states && j < n_; ++t) {
    const int s = touched[t];
    if (!(mass[s] > 0)) continue;
    cumulative += mass[s];
    last = s;
    while (j < n_ && target < cumulative) {
      next[j++] = s;
      target = stratified ? (j + rng_.uniform()) * step : u + j * step;
    }
  }
  CFID_DEMAND(last >= 0);  // normalised weights: some state has mass
  for (; j < n_; ++j) next[j] = last;  // teeth past a total rounded below 1
  ws_.state.swap(ws_.state_next);
  std::fill(ws_.w.begin(), ws_.w.end(), step);
  const double rough = space_.params().roughening;
  if (rough > 0) {
    for (int k = 0; k < n_; ++k) {
      if (ws_.state[k] != 0 && rng_.uniform() < rough) {
        const int from = ws_.state[k];
        pose_step(ws_.state[k]);
        // After this step's update: the states occupied now keep their own belief.
        if (motion_seen_ && ws_.state[k] != from) inherit_anchor(from, ws_.state[k], ws_.stamp);
      }
    }
  }
}

void ParticleFilter::restart_from_likelihood(const Measurement& m, StepStatus& status) {
  const int n_states = space_.n_states();
  double best = kNegInf;
  // state_ll_main holds this step's main terms of the states evaluated already: turned into
  // log-likelihoods in place (the same values log_likelihood gives), the others evaluated.
  double* ll = ws_.state_ll_main.data();
  for (int s = 1; s < n_states; ++s) {
    if (ws_.state_step_stamp[s] != ws_.stamp) {
      ll[s] = space_.log_likelihood(s, m);
      ws_.state_step_stamp[s] = ws_.stamp;
    } else {
      ll[s] = space_.weighted(StateSpace::with_floor(ll[s], m));
    }
    best = std::max(best, ll[s]);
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
    total += std::exp(ll[s] - best);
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

void ParticleFilter::predict_and_gather() {
  // A new step stamp (state_ll_main and state_w of older stamps are stale); on wrap-around
  // clear the stamps.
  if (++ws_.stamp == 0) {
    std::fill(ws_.state_step_stamp.begin(), ws_.state_step_stamp.end(), 0);
    ws_.stamp = 1;
  }
  predict();
  // One pass over the particles: the distinct occupied states, and per state the sum of its
  // particles' weights. A particle's new weight is w_i lik(s_i) / sum, so the sum and the CF
  // marginals follow from these per-state sums and the likelihoods; the particles are visited
  // once more to write their weights (and the ESS).
  const int32_t* state = ws_.state.data();
  const double* w = ws_.w.data();
  double* state_w = ws_.state_w.data();
  uint32_t* state_step_stamp = ws_.state_step_stamp.data();
  int32_t* touched = ws_.touched.data();
  const uint32_t stamp = ws_.stamp;
  int n_touched = 0;
  for (int i = 0; i < n_; ++i) {
    const int s = state[i];
    if (state_step_stamp[s] != stamp) {
      state_step_stamp[s] = stamp;
      touched[n_touched++] = s;
      state_w[s] = 0;
    }
    state_w[s] += w[i];
  }
  counters_.states_evaluated += static_cast<uint64_t>(n_touched);
  n_touched_ = n_touched;
  // In ascending state order (through the bit set), so that the facet tables stream through
  // memory in order (the tables of the 3D models are tens of MiB: this loop is bound by
  // memory, not arithmetic), with the next states' tables prefetched.
  uint64_t* bits = ws_.touched_bits.data();
  for (int t = 0; t < n_touched; ++t) bits[touched[t] >> 6] |= uint64_t(1) << (touched[t] & 63);
  for (int word = 0, t = 0; t < n_touched; ++word) {
    for (uint64_t b = bits[word]; b != 0; b &= b - 1) touched[t++] = word * 64 + __builtin_ctzll(b);
    bits[word] = 0;
  }
}

double ParticleFilter::state_likelihoods(const Measurement& m) {
  // The likelihood once per distinct state, as its term above the outlier floor: log p =
  // log(e^main + e^floor) (state_space.h log_likelihood_main).
  constexpr int kPrefetchAhead = 2;
  const int32_t* touched = ws_.touched.data();
  const int n_touched = n_touched_;
  double* main = ws_.state_ll_main.data();
  const double* state_w = ws_.state_w.data();
  LikelihoodMemo& memo = ws_.memo;
  for (int t = 0; t < kPrefetchAhead && t < n_touched; ++t) space_.prefetch(touched[t], memo);
  const double floor = m.log_floor;
  double top = kNegInf;  // the largest max(main, floor) over live states: the weights' scale
  for (int t = 0; t < n_touched; ++t) {
    if (t + kPrefetchAhead < n_touched) space_.prefetch(touched[t + kPrefetchAhead], memo);
    const int s = touched[t];
    main[s] = s == 0 ? kNegInf : space_.log_likelihood_main(s, m, memo);
    const double hi = s == 0 ? kNegInf : (main[s] > floor ? main[s] : floor);
    if (state_w[s] > 0 && hi > top) top = hi;  // a state of live particles only
  }
  return top;
}

bool ParticleFilter::pose_likelihoods(const MotionSample* motion, double& pose_top) {
  // The pose's likelihood, a factor of its own (its floor is not the wrench's), over its
  // largest value among the live states.
  if (!(motion_seen_ && motion != nullptr && --pose_countdown_ <= 0)) return false;
  const PoseMeasurement previous = pose_;
  witness_.prepare(*motion, have_pose_ ? &previous : nullptr, pose_);
  have_pose_ = true;
  pose_countdown_ = space_.params().motion_every;
  pose_top = kNegInf;
  const int32_t* touched = ws_.touched.data();
  const double* state_w = ws_.state_w.data();
  for (int t = 0; t < n_touched_; ++t) {
    const int s = touched[t];
    if (s == 0 || !(state_w[s] > 0)) continue;
    pose_ll_[s] = witness_.update(s, pose_, anchor_[s], anchor_[s]);
    pose_top = std::max(pose_top, pose_ll_[s]);
  }
  return true;
}

double ParticleFilter::scaled_likelihoods(const Measurement& m, double top, bool measure_pose,
                                          double pose_top) {
  // Weights times exp(main - top) + exp(floor - top) (the likelihood over e^top: one exp per
  // state; top is within log 2 of the best log-likelihood, so nothing under- or overflows).
  const int32_t* touched = ws_.touched.data();
  const double* main = ws_.state_ll_main.data();
  const double* state_w = ws_.state_w.data();
  double* lik = ws_.state_scaled_lik.data();
  double sum = 0;
  double* cf_sum = ws_.cf_partial.data();  // n_cf + 1 slots: "no contact", then the CFs
  const int slots = space_.n_cf() + 1;
  std::fill(cf_sum, cf_sum + slots, 0.0);
  if (top > kNegInf) {
    const double floor_lik = std::exp(m.log_floor - top);  // 0 for the paper model
    const double weight = space_.evidence_weight();
    for (int t = 0; t < n_touched_; ++t) {
      const int s = touched[t];
      double l = s == 0 ? 0.0 : std::exp(main[s] - top) + floor_lik;
      if (weight != 1.0 && s != 0) l = std::pow(l, weight);  // evidence_weight (state_space.h)
      if (measure_pose && s != 0) l = state_w[s] > 0 ? l * std::exp(pose_ll_[s] - pose_top) : 0.0;
      lik[s] = l;
      const double mass = state_w[s] * l;
      sum += mass;
      cf_sum[space_.cf_of(s) + 1] += mass;
    }
  }
  return sum;
}

void ParticleFilter::reweight(double sum, StepStatus& status) {
  const int32_t* state = ws_.state.data();
  const int32_t* touched = ws_.touched.data();
  double* w = ws_.w.data();
  double* lik = ws_.state_scaled_lik.data();
  const double* cf_sum = ws_.cf_partial.data();
  const int n = n_;
  const double scale = 1.0 / sum;
  for (int t = 0; t < n_touched_; ++t) lik[touched[t]] *= scale;
  constexpr int kP = FilterWorkspace::kPartialSums;
  double sq_part[kP] = {};
  int i = 0;
  for (; i + kP <= n; i += kP) {
    for (int l = 0; l < kP; ++l) {
      const double wi = w[i + l] * lik[state[i + l]];
      w[i + l] = wi;
      sq_part[l] += wi * wi;
    }
  }
  for (; i < n; ++i) {
    const double wi = w[i] * lik[state[i]];
    w[i] = wi;
    sq_part[0] += wi * wi;
  }
  double sum_sq = 0;
  for (int l = 0; l < kP; ++l) sum_sq += sq_part[l];
  ws_.p_none = cf_sum[0] * scale;
  for (int c = 0; c < space_.n_cf(); ++c) ws_.cf_belief[c] = cf_sum[c + 1] * scale;
  status.set_most_likely(ws_.cf_belief, ws_.p_none);
  status.ess = sum_sq > 0 ? 1.0 / sum_sq : 0;
}

StepStatus ParticleFilter::step(const Wrench& z, const MotionSample* motion) {
  StepStatus status;
  status.step = ++counters_.steps;
  if (motion != nullptr && witness_.enabled() && !motion_seen_) {
    motion_seen_ = true;  // from now on every state carries its belief over A's pose
    anchor_[0].known = false;
    std::fill(anchor_stamp_.begin(), anchor_stamp_.end(), 0);
  }
  if (!space_.valid(z)) {
    if (input_problem(z, space_.params()) == InputProblem::kImplausible) ++counters_.implausible;
    // Skipped: the belief stays what the last step reported.
    status.invalid_input = true;
    ++counters_.invalid;
    status.in_contact = ws_.p_none < 1;
    status.set_most_likely(ws_.cf_belief, ws_.p_none);
    status.ess = last_ess_;
    return status;
  }
  if (!space_.in_contact(z)) {
    ws_.have_last = false;
    if (motion_seen_ && !all_none_) leave_contact();
    std::fill(ws_.state.begin(), ws_.state.end(), 0);
    std::fill(ws_.w.begin(), ws_.w.end(), 1.0 / n_);
    all_none_ = true;
    marginals(status);
    return status;
  }
  status.in_contact = true;
  ++counters_.in_contact;
  Measurement m;
  space_.prepare(z, m);

  predict_and_gather();
  const double top = state_likelihoods(m);
  double pose_top = 0;
  const bool measure_pose = pose_likelihoods(motion, pose_top);
  const double sum = scaled_likelihoods(m, top, measure_pose, pose_top);
  state_sums_valid_ = sum > 0 && std::isfinite(sum);
  if (!state_sums_valid_) {
    restart_from_likelihood(m, status);
    if (motion_seen_)  // the states the restart placed particles on, from what A's pose was
      for (int i = 0; i < n_; ++i) inherit_anchor(0, ws_.state[i], ws_.stamp - 1);
    marginals(status);
  } else {
    reweight(sum, status);
  }
  last_ess_ = status.ess;
  if (status.ess < space_.params().resample_threshold * n_) {
    resample();
    status.resampled = true;
    ++counters_.resamples;
  }
  ws_.last = m;
  ws_.have_last = true;
  return status;
}

}  // namespace cfid::filter
