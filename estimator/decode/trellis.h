// The Viterbi trellis shared by the offline Viterbi decoder and the online fixed-lag
// smoother: states {no contact} + every CF as a chain of K sub-states (a minimum duration of
// K samples before the CF can be left for another CF; contact may end at any time).
//
// Scores (log domain): emission w log max(p_c, floor) for CF states (w the sample's share of a
// 1 kHz step), and for "no contact"
// 0 without contact / log floor in contact (so a non-neighbour jump can pass through it at a
// price); CF states are impossible without contact. Each change of state costs `penalty`.
// CF -> CF' only along graph edges. Back-pointers per sample: the predecessor of each CF's
// entry sub-state, of the last sub-state (self or chain) and of "no contact": O(n_cf) bytes,
// independent of K. No allocation after construction.
#pragma once

#include <cstdint>
#include <vector>

#include "estimator/model/model.h"

namespace cfid::decode {

class Trellis {
 public:
  // emission_weight: one sample's share of a 1 kHz step (common/sample_rate.h step_share):
  // the emissions are evidence per unit of time, the penalties per change.
  Trellis(const model::Model& model, int min_samples, double penalty, double floor,
          double emission_weight = 1.0);

  int n_states() const { return 1 + n_cf_ * k_; }
  int n_cf() const { return n_cf_; }
  int cf_of(int state) const { return state == 0 ? -1 : (state - 1) / k_; }
  int ints_per_slice() const { return n_cf_ + 1; }   // entry predecessors + none's
  int bytes_per_slice() const { return n_cf_; }      // last sub-state: self (1) or chain (0)

  // First sample: delta from nothing.
  void start(const double* belief, bool contact, double* delta) const;
  // One sample: next from prev, back-pointers into (ints, bytes).
  void step(const double* belief, bool contact, const double* prev, double* next, int32_t* ints,
            uint8_t* bytes) const;
  int argmax(const double* delta) const;
  // The predecessor (at the previous sample) of `state` given this sample's back-pointers.
  int back(int state, const int32_t* ints, const uint8_t* bytes) const;

 private:
  double emission(const double* belief, bool contact, int cf) const;
  int index(int cf, int k) const { return 1 + cf * k_ + k; }

  int n_cf_ = 0;
  int k_ = 1;
  double penalty_ = 0;
  double log_floor_ = 0;
  double floor_ = 0;
  double weight_ = 1;
  std::vector<int> nb_offset_, nb_;
};

}  // namespace cfid::decode
