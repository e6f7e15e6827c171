// The grip offset from the demonstration itself (offline, after a first identification).
//
// A grip off by dp reports every torque as tau + dp x f (docs/grip.md). dp is
// a constant, and a CF whose pose cones do not span the whole wrench space (a vertex on an
// edge, an edge on a face) admits only wrenches in that span: complement * w == 0
// (model::WrenchCone::complement). So with the identified steps, each sample of such a CF
// gives linear equations in dp: complement * (w + [f]x dp) == 0, where w + [f]x dp =
// (f, tau - dp x f) is the corrected wrench. Weighted least squares over the samples, each
// equation whitened by the noise the filter assumes (sigma_force, the torque scale; the rows
// of one pose together, by Cholesky), with the pose within the CF chosen per sample as the
// one the corrected wrench fits best, and Huber weights against the samples of
// misidentified steps; a few rounds of (pose choice, solve). Only CFs all of whose poses
// leave a complement count; NaN samples and those below the force threshold do not.
#pragma once

#include <Eigen/Core>

#include <vector>

#include "common/wrench.h"
#include "estimator/decode/decoder.h"
#include "estimator/filter/filter_params.h"
#include "estimator/model/model.h"

namespace cfid::offline {

struct GripEstimate {
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();  // m: dp, B's true origin in the assumed frame
  Eigen::Vector3d sigma = Eigen::Vector3d::Zero();   // m: its standard error per axis (noise only)
  int samples = 0;           // samples that constrain it (single-span CFs, inside their steps)
  double rms_before = 0;     // whitened residual off the spans, per equation, at dp = 0
  double rms_after = 0;      // ... at dp = offset
  // false: too few constraining samples (offset left at 0), or an offset beyond 3 times the
  // prior grip_sigma_position, which a misidentified step explains better than the grip
  // does (offset as computed; not to be used).
  bool ok = false;
  bool too_far = false;
};

// steps: the identified plan steps over `samples` (CF indices of `model`). Samples within
// `edge_s` of a step's ends (transitions) and below the force threshold are not used; fewer
// than kMinGripSamples leave the offset unestimated. params.grip_sigma_position is the prior
// (0: any offset is plausible, as when the steps are known to be right).
constexpr int kMinGripSamples = 200;
GripEstimate estimate_grip_offset(const model::Model& model, const filter::FilterParams& params,
                                  const std::vector<WrenchSample>& samples,
                                  const std::vector<decode::DecodedStep>& steps, double edge_s = 0.05);

// The samples as a grip `offset` away reports them corrected: tau <- tau - offset x f.
std::vector<WrenchSample> correct_grip(const std::vector<WrenchSample>& samples,
                                       const Eigen::Vector3d& offset);

// What the second identification of `--estimate-grip` runs on: the estimate, the samples
// corrected by it, and the filter params with the grip's position taken as known
// (grip_sigma_position 0; rotation as given). When the estimate failed, the input and the
// params as they were.
struct GripCorrection {
  GripEstimate grip;
  std::vector<WrenchSample> samples;
  filter::FilterParams params;
};
// `cfid identify|eval --estimate-grip`: identifies with `params` (their grip_sigma_position is
// the prior: how far off the grip may be), estimates the offset from those steps (decoded with
// `decoder`) and corrects the samples by it. Throws cfid::InputError when
// params.grip_sigma_position is 0 (no prior).
GripCorrection correct_grip_offset(const model::Model& model, const filter::FilterParams& params,
                                   const decode::DecoderParams& decoder,
                                   const std::vector<WrenchSample>& samples);

}  // namespace cfid::offline
