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
// Deterministic for a given model, sequence and params (common/rng.h, no std:: distributions).
#pragma once

#include <string>
#include <vector>

#include "common/demo_csv.h"
#include "common/wrench.h"
#include "estimator/model/model.h"
#include "estimator/simulate/sequence.h"
#include "estimator/simulate/sim_params.h"

namespace cfid::simulate {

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

// Simulates a demonstration; throws InputError from check_sequence/validate.
SimulatedDemo simulate(const model::Model& model, const std::vector<std::string>& sequence,
                       const SimParams& params);

}  // namespace cfid::simulate
