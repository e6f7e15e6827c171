// The simulator's parameters (`cfid simulate --params FILE`): timing, force, pose walk, grip
// error, noise and bias, and the lengths of random walks.
#pragma once

#include <array>
#include <cstdint>
#include <string>

namespace cfid::simulate {

struct Range {
  double lo = 0;
  double hi = 0;
};

struct SimParams {
  uint64_t seed = 1;
  double sample_rate_hz = 1000;
  Range force = {3.0, 15.0};        // N: noise-free force magnitude while pressing
  Range dwell_s = {0.8, 2.0};       // time in each CF (from the end of one blend to the next)
  double ramp_s = 0.3;              // force build-up from zero / release to zero
  double transition_s = 0.08;       // blend between neighbouring CFs
  Range start_gap_s = {0.5, 1.0};   // no contact at the start
  Range end_gap_s = {0.5, 1.0};     // no contact at the end
  Range gap_s = {0.3, 0.8};         // a "none" step in the sequence
  Range pose_hold_s = {0.15, 0.5};  // time at one pose sample before moving to a neighbour
  double pose_blend_s = 0.1;        // moving between two pose samples
  // Before a change to a neighbouring CF, B's pose walks (along PoseSample::neighbours, the
  // shortest way) to the pose of its CF nearest the next CF's poses, over this last share of
  // the stay: B's pose is continuous, so a block tilted on two vertices rotates flat before it
  // lies flush. 0 (the default): the walk stays random to the end and the next CF starts at
  // its pose nearest wherever B is, a jump when the two CFs' poses lie apart. The approach is
  // the more faithful and the harder case: the flush goal is then entered from the two-vertex
  // CF's flattest tilt, whose cone lies inside the goal's (docs/results.md).
  double approach_share = 0.0;
  double load_share_min = 0.25;     // each principal contact carries at least this share (0..1)
  // Within a principal contact, generator j gets weight u_j^skew (u_j uniform): 1 spreads the
  // load over the contact (a demonstrator pressing into it; the physics-dev demonstrations
  // sit deep inside their cones), larger values push wrenches to the cone's edges, where the
  // cones of sub-contacts lie (hard cases).
  double generator_skew = 1.0;
  // Grip error: B's true frame in the frame the sensor's wrench is expressed in (the grip
  // transform the driver assumes), translation in m and roll-pitch-yaw in rad (R = Rz Ry Rx).
  // The model's wrench, in B's true frame, is reported in the assumed one:
  //   f' = R f,  tau' = R tau + p x f'.
  // Zero (the default): the grip is known. The filter's grip_sigma_* model this error.
  std::array<double, 3> grip_offset = {0, 0, 0};
  std::array<double, 3> grip_rpy = {0, 0, 0};
  double force_noise = 0.05;        // N, sigma per axis
  double torque_noise = 0.002;      // N m, sigma per axis
  double force_bias_max = 0.1;      // N: residual bias drawn uniformly in [-max, max] per axis
  double torque_bias_max = 0.002;   // N m
  // --random: walks of this many CFs, passing through "none" with this probability per step.
  Range walk_length = {2, 6};
  double walk_gap_probability = 0.1;
};

// Reads a params file (`simulate:` keys as in SimParams, ranges as [lo, hi]); unknown keys,
// bad values and inverted ranges are cfid::InputError naming the file, line and key.
SimParams load_sim_params(const std::string& path);
// Throws cfid::InputError("PARAM: ...") for inconsistent or out-of-range values.
void validate(const SimParams& params);

}  // namespace cfid::simulate
