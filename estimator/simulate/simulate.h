// The demonstration simulator: wrench streams through a given CF sequence, drawn from each
// CF's wrench space along its pose samples, with the truth beside them (`cfid simulate`).
//
// What a demonstration looks like (1 kHz by default):
//   gap ─ ramp up ─ CF_0 (dwell) ─ blend ─ CF_1 (dwell) ─ ... ─ ramp down ─ gap
// - In a CF the pose random-walks through neighbouring pose samples (PoseSample::neighbours),
//   holding each for a while and blending to the next; the noise-free wrench is a positive
//   combination of the current pose cone's generators, every principal contact carrying a share
//   of the load, scaled to a force magnitude that varies smoothly.
// - With approach_share, before a change to a neighbouring CF the pose walks to where the two
//   CFs' pose sets meet; the next CF starts at its pose nearest the last one.
// - Between neighbouring CFs the wrench blends from one CF's wrench to the other's; the label
//   switches in the middle of the blend. "none" in the sequence is a no-contact gap: the force
//   ramps down to zero, stays there, and builds up again.
// - Labels are "none" whenever the noise-free force is below the task's force_threshold.
// - With grip_offset / grip_rpy the wrench is reported in a frame off B's true one, as a grip
//   transform known only approximately would do.
// - Sensor noise (Gaussian, per axis) and a constant residual bias are added on top; in dim 2
//   the unused columns (fz, tx, ty) carry only noise and bias, as a real sensor's would.
// Deterministic for a given model, sequence and params (own RNG, no std:: distributions).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "common/demo_csv.h"
#include "estimator/model/model.h"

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
  // CF's flattest tilt, whose cone lies inside the goal's (README, "Figures").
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

struct Segment {
  std::string cf;       // canonical name, never "none"
  double t_start = 0;   // s, first sample of the label run
  double t_end = 0;     // s, last sample of the label run
};

struct SimulatedDemo {
  std::vector<WrenchSample> samples;   // noisy, biased: what a sensor gives (demo CSV)
  std::vector<Wrench> clean;           // noise- and bias-free, per sample (after the grip error)
  std::vector<LabelSample> labels;     // per sample: CF name or "none"
  std::vector<int> cf_index;           // per sample: the CF whose wrench space the clean wrench
                                       // was drawn from, -1 when none (no force)
  std::vector<int> cf_blend;           // per sample: the other CF while blending between two
                                       // CFs, else -1
  std::vector<int> pose_index;         // per sample: current pose sample of cf_index (-1: none)
  std::vector<int> pose_blend;         // per sample: the pose being blended to, else -1
  std::vector<std::string> sequence;   // the requested sequence, "none" included
  std::vector<Segment> segments;       // label runs (in contact)
  Wrench bias = Wrench::Zero();
  double duration_s = 0;
};

// Splits "CF;CF;..." at ';', trimming blanks; empty entries are an InputError.
std::vector<std::string> parse_sequence(const std::string& text);

// Checks the sequence against the model: known names (or "none"), each step a graph edge
// (ContactFormation::neighbours) or through "none", no repeats, at least one CF. Throws
// cfid::InputError naming the step ("--sequence step 2 (A -> B): not a graph transition").
void check_sequence(const model::Model& model, const std::vector<std::string>& sequence);

// Simulates a demonstration; throws InputError from check_sequence/validate.
SimulatedDemo simulate(const model::Model& model, const std::vector<std::string>& sequence,
                       const SimParams& params);

// A random walk through the graph (CF names, "none" for gaps), deterministic per seed.
std::vector<std::string> random_walk(const model::Model& model, const SimParams& params,
                                     uint64_t seed);

// truth.json in the format of ../shared/data/physics-dev/*/demo_*.truth.json ("cfid-truth/1").
std::string format_truth_json(const SimulatedDemo& demo, const model::Model& model,
                              const std::string& demo_name, const std::string& csv_name,
                              const std::string& labels_name);

}  // namespace cfid::simulate
