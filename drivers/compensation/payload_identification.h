// Payload identification from static poses (for `cfid ft-calibrate`): per pose the sensor
// reads  f = m g + f_bias,  t = (m c) x g + t_bias  (g: gravity in the sensor frame).
// A linear least-squares solve of the stacked poses starts Ceres, which refines m, c and the
// bias under a robust (Cauchy) loss so that a few bad poses (touched, moving) do not pull the
// answer. Residuals are reported per pose.
#pragma once

#include <Eigen/Core>

#include <string>
#include <vector>

#include "common/wrench.h"

namespace cfid::drivers {

struct StaticPose {
  Eigen::Vector3d gravity = Eigen::Vector3d::Zero();  // sensor frame, m/s^2
  Wrench reading = Wrench::Zero();                    // mean reading at this pose
  int samples = 1;
};

struct PayloadIdParams {
  // Cauchy thresholds in units of the robust residual scale (from the linear solve's
  // residuals); 0 or less: plain least squares.
  double robust_k = 1.5;
  int max_iterations = 100;
};

struct PayloadEstimate {
  double mass = 0;
  Eigen::Vector3d com = Eigen::Vector3d::Zero();
  Wrench bias = Wrench::Zero();
  std::vector<Wrench> residuals;  // reading - model, per pose
  double rms_force = 0, rms_torque = 0;
  double force_scale = 0, torque_scale = 0;  // robust scales used (N, N m)
  int outliers = 0;                          // poses beyond the Cauchy threshold at the end
  std::string solver_summary;
};

// Throws cfid::InputError when the poses cannot determine the payload (fewer than 3, or
// gravity directions that do not span enough of the sphere).
PayloadEstimate identify_payload(const std::vector<StaticPose>& poses, const PayloadIdParams& params = {});

}  // namespace cfid::drivers
