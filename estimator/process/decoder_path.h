// CF_PATH from the online fixed-lag smoother of estimator/decode (fixed_lag.h): the process
// always decodes online with it, whatever `decoder.method` says for offline use.
#pragma once

#include <memory>

#include "estimator/decode/decoder.h"
#include "estimator/decode/fixed_lag.h"
#include "estimator/process/path_source.h"

namespace cfid::process {

class FixedLagPath final : public PathSource {
 public:
  FixedLagPath(const model::Model& model, const decode::DecoderParams& params)
      : decoder_(model, params) {}
  const char* name() const override { return "fixed-lag"; }
  bool push(double t, const Eigen::VectorXd& cf_belief, double p_none, bool in_contact,
            const Wrench& z) override {
    return decoder_.push(t, cf_belief, p_none, in_contact, z);
  }
  bool finish() override { return decoder_.finish(); }
  int n_steps() const override { return static_cast<int>(decoder_.steps().size()); }
  PathStep step(int i) const override {
    const decode::PlanStep& s = decoder_.steps()[static_cast<size_t>(i)];
    PathStep out;
    out.cf = s.cf;
    out.t_start = s.t_start;
    out.t_end = s.t_end;
    out.confidence = s.confidence;
    out.wrench_mean = s.wrench_mean;
    out.is_final = s.is_final;
    return out;
  }
  double t_last_contact() const override { return decoder_.t_last_contact(); }
  bool in_contact() const override { return decoder_.in_contact(); }
  size_t bytes() const override { return decoder_.bytes(); }
  const decode::FixedLagDecoder& decoder() const { return decoder_; }

 private:
  decode::FixedLagDecoder decoder_;
};

}  // namespace cfid::process
