#include "estimator/decode/trellis.h"

#include <cmath>
#include <limits>

namespace cfid::decode {

namespace {
constexpr double kNegInf = -std::numeric_limits<double>::infinity();
}

Trellis::Trellis(const model::Model& model, int min_samples, double penalty, double floor,
                 double emission_weight)
    : n_cf_(model.n_cf()), k_(min_samples < 1 ? 1 : min_samples), penalty_(penalty),
      log_floor_(std::log(floor)), floor_(floor), weight_(emission_weight) {
  nb_offset_.push_back(0);
  for (const auto& cf : model.cfs) {
    for (int j : cf.neighbours)
      if (j >= 0 && j < n_cf_) nb_.push_back(j);
    nb_offset_.push_back(static_cast<int>(nb_.size()));
  }
}

double Trellis::emission(const double* belief, bool contact, int cf) const {
  // Above the force threshold the part is in contact: "no contact" is not a way round the graph
  // (a one-sample hop through it would make every CF a neighbour of every other).
  if (cf < 0) return contact ? kNegInf : 0.0;
  if (!contact) return kNegInf;
  const double p = belief[cf];
  const double e = p > floor_ ? std::log(p) : log_floor_;
  return weight_ == 1.0 ? e : weight_ * e;
}

void Trellis::start(const double* belief, bool contact, double* delta) const {
  for (int s = 0; s < n_states(); ++s) delta[s] = kNegInf;
  delta[0] = emission(belief, contact, -1);
  for (int c = 0; c < n_cf_; ++c) delta[index(c, 0)] = emission(belief, contact, c) - penalty_;
}

void Trellis::step(const double* belief, bool contact, const double* prev, double* next,
                   int32_t* ints, uint8_t* bytes) const {
  // "No contact": stay, or leave any CF sub-state.
  double best_any = kNegInf;
  int best_any_state = -1;
  for (int s = 1; s < n_states(); ++s) {
    if (prev[s] > best_any) {
      best_any = prev[s];
      best_any_state = s;
    }
  }
  {
    const double stay = prev[0], leave = best_any - penalty_;
    next[0] = emission(belief, contact, -1) + (stay >= leave ? stay : leave);
    ints[n_cf_] = stay >= leave ? -1 : best_any_state;
  }
  for (int c = 0; c < n_cf_; ++c) {
    const double e = emission(belief, contact, c);
    double entry = prev[0] - penalty_;
    int from = -1;
    for (int i = nb_offset_[c]; i < nb_offset_[c + 1]; ++i) {
      const double v = prev[index(nb_[i], k_ - 1)] - penalty_;
      if (v > entry) {
        entry = v;
        from = nb_[i];
      }
    }
    ints[c] = from;
    const int last = index(c, k_ - 1);
    if (k_ == 1) {
      const double self = prev[last];
      bytes[c] = self >= entry ? 1 : 0;
      next[last] = e + (self >= entry ? self : entry);
      continue;
    }
    // Chain: last sub-state from itself or from k-2 (read before overwriting anything: next
    // and prev are different buffers).
    const double self = prev[last], chain = prev[last - 1];
    bytes[c] = self >= chain ? 1 : 0;
    next[last] = e + (self >= chain ? self : chain);
    for (int k = k_ - 2; k >= 1; --k) next[index(c, k)] = e + prev[index(c, k - 1)];
    next[index(c, 0)] = e + entry;
  }
}

int Trellis::argmax(const double* delta) const {
  int best = 0;
  for (int s = 1; s < n_states(); ++s)
    if (delta[s] > delta[best]) best = s;
  return best;
}

int Trellis::back(int state, const int32_t* ints, const uint8_t* bytes) const {
  if (state == 0) return ints[n_cf_] < 0 ? 0 : ints[n_cf_];
  const int c = (state - 1) / k_, k = (state - 1) % k_;
  auto entry_from = [&]() { return ints[c] < 0 ? 0 : index(ints[c], k_ - 1); };
  if (k == k_ - 1) {
    if (bytes[c]) return state;
    return k_ == 1 ? entry_from() : state - 1;
  }
  if (k == 0) return entry_from();
  return state - 1;
}

}  // namespace cfid::decode
