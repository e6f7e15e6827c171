// The online fixed-lag smoother: the Viterbi trellis of trellis.h run one sample at a time;
// each sample is decided `lag_s` after it arrived by tracing back from the current best state,
// so a step is final at most lag_s after it ends. Memory is bounded and allocated once: the
// lag's back-pointers, beliefs and wrenches, and at most max_steps steps (the oldest final
// steps are dropped beyond that, counted in dropped_steps()).
//
// A decision that would make an invalid transition (two non-neighbour CFs with no contact
// loss between them: a later trace-back disagreeing with an earlier decision) continues the
// current step instead. A contact blip shorter than min_step_s between two no-contact periods
// is dropped. push() and finish() never allocate.
#pragma once

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <vector>

#include "estimator/decode/decoder.h"
#include "estimator/decode/trellis.h"

namespace cfid::decode {

class FixedLagDecoder {
 public:
  // Uses params.lag_s, min_step_s, transition_penalty, belief_floor, sample_rate_hz, max_steps.
  FixedLagDecoder(const model::Model& model, const DecoderParams& params);

  void reset();
  // One filter step; true when the steps changed (a sample decided into a step).
  bool push(double t, const Eigen::VectorXd& cf_belief, double p_none, bool in_contact,
            const Wrench& z);
  // The demonstration ended: decide every pending sample; every step becomes final.
  bool finish();

  // Final steps, then the open one (is_final false) if any.
  const std::vector<DecodedStep>& steps() const { return steps_; }
  uint64_t dropped_steps() const { return dropped_; }
  int lag_samples() const { return lag_; }
  double t_last_contact() const { return t_last_contact_; }
  bool in_contact() const { return in_contact_; }
  size_t bytes() const;
  // What a decoder with these params needs, in bytes (for the process's memory plan).
  static size_t bytes_for(const model::Model& model, const DecoderParams& params);

 private:
  bool decide(size_t slot, int cf);  // the label of the sample in ring slot `slot`
  void close_open_step(bool by_no_contact);

  const model::Model& model_;
  DecoderParams params_;
  Trellis trellis_;
  int lag_ = 1;
  int ring_ = 2;  // lag_ + 1 samples kept
  double dt_ = 1e-3;
  // Ring of the last ring_ samples.
  std::vector<double> delta_a_, delta_b_;
  std::vector<int32_t> ints_;
  std::vector<uint8_t> bytes_;
  std::vector<double> t_, belief_;
  std::vector<Wrench> wrench_;
  std::vector<char> contact_;
  uint64_t pushed_ = 0, decided_ = 0;
  std::vector<DecodedStep> steps_;
  bool open_ = false;           // steps_.back() is open
  bool gap_since_last_ = true;  // no-contact samples decided since the last step ended
  bool last_started_after_gap_ = true;
  double t_last_decided_ = 0;
  uint64_t dropped_ = 0;
  double t_last_contact_ = 0;
  bool in_contact_ = false;
};

}  // namespace cfid::decode
