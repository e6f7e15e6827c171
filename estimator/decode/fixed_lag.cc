#include "estimator/decode/fixed_lag.h"

#include <algorithm>
#include <cmath>

#include "common/sample_rate.h"

namespace cfid::decode {

namespace {
int lag_samples_of(const DecoderParams& p) {
  return std::max(1, static_cast<int>(std::lround(p.lag_s * p.sample_rate_hz)));
}
int min_samples_of(const DecoderParams& p) {
  return std::max(1, static_cast<int>(std::lround(p.min_step_s * p.sample_rate_hz)));
}
}  // namespace

FixedLagDecoder::FixedLagDecoder(const model::Model& model, const DecoderParams& params)
    : model_(model), params_(params),
      trellis_(model, min_samples_of(params), params.transition_penalty, params.belief_floor,
               step_share(params.sample_rate_hz)) {
  validate(params);
  lag_ = lag_samples_of(params);
  ring_ = lag_ + 1;
  dt_ = 1.0 / params.sample_rate_hz;
  const int n_cf = model.n_cf();
  delta_a_.assign(trellis_.n_states(), 0.0);
  delta_b_.assign(trellis_.n_states(), 0.0);
  ints_.assign(static_cast<size_t>(ring_) * trellis_.ints_per_slice(), 0);
  bytes_.assign(static_cast<size_t>(ring_) * std::max(1, trellis_.bytes_per_slice()), 0);
  t_.assign(ring_, 0.0);
  belief_.assign(static_cast<size_t>(ring_) * n_cf, 0.0);
  wrench_.assign(ring_, Wrench::Zero());
  contact_.assign(ring_, 0);
  steps_.reserve(params.max_steps);
  reset();
}

void FixedLagDecoder::reset() {
  pushed_ = decided_ = 0;
  steps_.clear();
  open_ = false;
  gap_since_last_ = true;
  last_started_after_gap_ = true;
  dropped_ = 0;
  t_last_contact_ = 0;
  in_contact_ = false;
}

size_t FixedLagDecoder::bytes_for(const model::Model& model, const DecoderParams& p) {
  const size_t ring = static_cast<size_t>(lag_samples_of(p)) + 1;
  const size_t states = 1 + static_cast<size_t>(model.n_cf()) * min_samples_of(p);
  const size_t n_cf = static_cast<size_t>(model.n_cf());
  return sizeof(FixedLagDecoder) + 2 * states * sizeof(double) +
         ring * ((n_cf + 1) * sizeof(int32_t) + std::max<size_t>(1, n_cf) + sizeof(double) +
                 n_cf * sizeof(double) + sizeof(Wrench) + 1) +
         static_cast<size_t>(p.max_steps) * sizeof(DecodedStep) + (1 + n_cf) * 2 * sizeof(int);
}

size_t FixedLagDecoder::bytes() const {
  return sizeof(*this) + (delta_a_.capacity() + delta_b_.capacity()) * sizeof(double) +
         ints_.capacity() * sizeof(int32_t) + bytes_.capacity() + t_.capacity() * sizeof(double) +
         belief_.capacity() * sizeof(double) + wrench_.capacity() * sizeof(Wrench) +
         contact_.capacity() + steps_.capacity() * sizeof(DecodedStep) +
         (1 + model_.n_cf()) * 2 * sizeof(int);
}

void FixedLagDecoder::close_open_step(bool by_no_contact) {
  if (!open_) return;
  DecodedStep& s = steps_.back();
  s.finish();
  s.is_final = true;
  open_ = false;
  const double length = s.t_end - s.t_start + dt_;
  if (by_no_contact && last_started_after_gap_ && length < params_.min_step_s) steps_.pop_back();
}

bool FixedLagDecoder::decide(size_t slot, int cf) {
  const double t = t_[slot];
  const Wrench& z = wrench_[slot];
  const double* belief = belief_.data() + slot * model_.n_cf();
  if (cf < 0) {
    const bool changed = open_;
    close_open_step(true);
    gap_since_last_ = true;
    return changed;
  }
  bool start = false;
  if (!open_) {
    start = true;
    last_started_after_gap_ = true;
  } else if (steps_.back().cf != cf) {
    if (model_.are_neighbours(steps_.back().cf, cf)) {
      close_open_step(false);
      start = true;
      last_started_after_gap_ = false;
    } else {
      cf = steps_.back().cf;  // an inconsistent late decision: continue the current step
    }
  }
  if (start) {
    if (static_cast<int>(steps_.size()) >= params_.max_steps) {
      steps_.erase(steps_.begin());
      ++dropped_;
    }
    steps_.emplace_back();
    steps_.back().cf = cf;
    steps_.back().is_final = false;
    open_ = true;
  }
  steps_.back().add(t, belief[cf], z);
  steps_.back().finish();
  gap_since_last_ = false;
  return true;
}

bool FixedLagDecoder::push(double t, const Eigen::VectorXd& cf_belief, double p_none,
                           bool in_contact, const Wrench& z) {
  (void)p_none;
  const int n_cf = model_.n_cf();
  const size_t slot = pushed_ % ring_;
  t_[slot] = t;
  for (int c = 0; c < n_cf; ++c) belief_[slot * n_cf + c] = cf_belief[c];
  wrench_[slot] = z;
  contact_[slot] = in_contact ? 1 : 0;
  in_contact_ = in_contact;
  if (in_contact) t_last_contact_ = t;
  const double* b = belief_.data() + slot * n_cf;
  if (pushed_ == 0) {
    trellis_.start(b, in_contact, delta_a_.data());
  } else {
    trellis_.step(b, in_contact, delta_a_.data(), delta_b_.data(),
                  ints_.data() + slot * trellis_.ints_per_slice(),
                  bytes_.data() + slot * trellis_.bytes_per_slice());
    delta_a_.swap(delta_b_);
  }
  ++pushed_;
  if (pushed_ <= static_cast<uint64_t>(lag_)) return false;
  // Decide sample u = pushed_ - 1 - lag_ by tracing back from the current best state.
  const uint64_t u = pushed_ - 1 - lag_;
  int state = trellis_.argmax(delta_a_.data());
  for (uint64_t j = pushed_ - 1; j > u; --j) {
    const size_t s = j % ring_;
    state = trellis_.back(state, ints_.data() + s * trellis_.ints_per_slice(),
                          bytes_.data() + s * trellis_.bytes_per_slice());
  }
  ++decided_;
  return decide(u % ring_, trellis_.cf_of(state));
}

bool FixedLagDecoder::finish() {
  bool changed = false;
  if (pushed_ > decided_) {
    // Decide the pending samples in time order, each by a trace-back from the best final
    // state: O(lag^2) back-pointer reads once per demonstration, and no storage for labels.
    const uint64_t first = decided_, last = pushed_ - 1;
    for (uint64_t target = first; target <= last; ++target) {
      int s = trellis_.argmax(delta_a_.data());
      for (uint64_t j = last; j > target; --j) {
        const size_t slot = j % ring_;
        s = trellis_.back(s, ints_.data() + slot * trellis_.ints_per_slice(),
                          bytes_.data() + slot * trellis_.bytes_per_slice());
      }
      changed = decide(target % ring_, trellis_.cf_of(s)) || changed;
      ++decided_;
    }
  }
  if (open_) {
    close_open_step(true);
    changed = true;
  }
  return changed;
}

}  // namespace cfid::decode
