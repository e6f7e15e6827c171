// The robot's motion beside a simulated demonstration (`cfid simulate --motion-out`): B's pose
// in the robot's base frame per sample, T_B = T_A P with P the walk's pose sample (task.h:
// B in A's frame) and T_A A's pose in the base, drawn once per demonstration (dim 2: a
// rotation about z), with the arm's noise on every sample. Between contacts B holds the pose
// of the last contact (the first contact's before it): no pose is measured there.
#pragma once

#include <cstdint>
#include <vector>

#include "common/motion.h"
#include "estimator/model/model.h"
#include "estimator/simulate/simulate.h"

namespace cfid::simulate {

struct MotionParams {
  uint64_t seed = 1;
  double sigma_position = 0.00005;  // m per axis, white per sample
  double sigma_rotation = 0.0005;   // rad per axis, white per sample
};

// Throws cfid::InputError for negative or non-finite noise.
std::vector<MotionSample> simulate_motion(const model::Model& model, const SimulatedDemo& demo,
                                          const MotionParams& params);

}  // namespace cfid::simulate
