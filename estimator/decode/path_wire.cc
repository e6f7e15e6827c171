#include "estimator/decode/path_wire.h"

namespace cfid::decode {

void to_wire(const DecodedStep& step, cfid::cf_path_step_t& out) {
  out.cf = step.cf;
  out.t_start = step.t_start;
  out.t_end = step.t_end;
  out.confidence = step.confidence;
  for (int k = 0; k < 6; ++k) out.wrench_mean[k] = step.wrench_mean[k];
  out.is_final = step.is_final;
}

DecodedStep from_wire(const cfid::cf_path_step_t& in) {
  DecodedStep step;
  step.cf = in.cf;
  step.t_start = in.t_start;
  step.t_end = in.t_end;
  step.confidence = in.confidence;
  for (int k = 0; k < 6; ++k) step.wrench_mean[k] = in.wrench_mean[k];
  step.is_final = in.is_final;
  return step;
}

}  // namespace cfid::decode
