// The estimator's parameters (`filter:` in config/estimator.yaml), shared by the particle
// filter, the exact reference filter, `cfid identify` and the cfid-estimator process.
// Loaded with unknown-key refusal and file:line:col messages; validated as a whole before
// anything runs (validate() lists every problem, not only the first).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "common/sample_rate.h"

namespace cfid::filter {

enum class MeasurementModel {
  kPaper,       // eq. 12: exp(-d), d the Euclidean wrench distance; 0 outside the friction cone
  kNoiseAware,  // d scaled by the sensor noise, normalised by the wrench magnitude, soft gate
};
enum class Resampling { kSystematic, kStratified };
enum class Engine {
  kParticle,  // particle filter (particle_filter.h): cost set by the particle count
  kExact,     // exact filter over the states that hold mass (exact_filter.h)
  kAuto,      // exact: in 2D every sample (~40 us a step), in 3D once per block of
              // kExactBlock3d samples (its 6-wrench likelihoods over every live state take
              // milliseconds a step); the particle filter is for what the exact one cannot hold
};
// The engine `engine` resolves to for a task of this dim (kAuto by dim, the others as named).
Engine resolve_engine(Engine engine, int dim);
struct FilterParams;
// The block params.decimate resolves to for a task of this dim (filter_params.h decimate).
int resolve_decimate(const FilterParams& params, int dim);
enum class MotionGate { kOff, kOn, kAuto };
enum class MotionWitness { kOff, kRotation, kPose };
enum class TorqueScale {
  kNoise,   // torques divided by sigma_torque, forces by sigma_force
  kLength,  // torques divided by sigma_force * characteristic_length
};

// Where a particle lands in the CF it moves to along a graph edge.
enum class NeighbourPose {
  kNearest,  // the new CF's pose sample nearest the particle's pose (contact changes are
             // continuous in B's pose: a block tilting flush lands on the flush pose)
  kUniform,  // a uniform pose sample of the new CF
};

// The per-step constants below (the system model's probabilities, pose_move, motion_every,
// occam_weight) are quoted for one step of kReferenceRateHz (common/sample_rate.h); each
// sample's log-likelihood counts as its share of such a step.
struct FilterParams {
  Engine engine = Engine::kParticle;  // the config ships auto
  // The input's sample rate (Hz); 0: not given, read as kReferenceRateHz. `cfid identify` and
  // `cfid eval` set it from a demonstration's timestamps, cfid-estimator from
  // process.nominal_rate_hz (config `auto`). The state space turns the per-step constants
  // into this rate's steps and weighs each sample's log-likelihood by step_share, so a 4 kHz
  // sensor and a 250 Hz one give the model the same evidence and the same dwell times per
  // second as 1 kHz does (state_space.h).
  double sample_rate_hz = 0;
  int particles = 10000;  // particle engine
  uint64_t seed = 1;      // particle engine
  // Samples per engine step (block_filter.h): the engine steps once per block of `decimate`
  // in-contact samples, on their mean, built for the block's rate. 0 (auto): 1 in 2D; in 3D
  // with the exact engine kExactBlock3d, the block whose step fits the stream (docs/results.md).
  int decimate = 0;
  static constexpr int kExactBlock3d = 8;
  // exact engine: a state whose posterior falls below exact_prune times the largest is
  // dropped (it would need -log(exact_prune) nats of evidence to matter); 0 keeps every state.
  double exact_prune = 1e-30;

  // System model (paper eq. 10), per step of an in-contact particle; the three sum to 1.
  double p_stay = 0.995;           // stay in its CF
  double p_neighbour = 0.004;      // move to a graph neighbour (uniform among them)
  double p_through_none = 0.001;   // lose and regain contact unseen: any CF (uniform)
  // Of p_through_none, the part that lands on a uniform CF and pose: the filter's own loss of
  // track (the true state lies where the system model cannot take it). The rest lands as
  // through_none_pose says.
  double p_relocate = 1e-7;
  // Pose walk inside a CF: per step, move to a uniformly chosen PoseSample::neighbours entry.
  double pose_move = 0.003;
  NeighbourPose neighbour_pose = NeighbourPose::kNearest;
  // Where a particle lands when it loses and regains contact unseen (p_through_none -
  // p_relocate): kNearest, the new CF's pose nearest its own (B cannot move far in one
  // sample); kUniform, a uniform pose (every pose is one jump away).
  NeighbourPose through_none_pose = NeighbourPose::kNearest;
  // Motion gate (motion_cone.h): B makes a pose step or a CF change only in a way its contacts
  // allow, and the wrench shows it (slipping contacts push at their friction cone's edge,
  // separating ones not at all). A move from state s is taken with probability
  // motion_gate_floor + (1 - motion_gate_floor) exp(-d^2 / 2), d the distance of the last
  // in-contact wrench from the move's motion cone in noise units (as the likelihood's); else
  // the particle stays. kOff: every move is taken. kAuto: on with the exact engine only (a
  // particle filter cannot follow the gated moves: on physics-dev box_corner_3d its frame
  // accuracy falls from 0.57 to 0.30, docs/results.md).
  MotionGate motion_gate = MotionGate::kOff;
  double motion_gate_floor = 0.0;
  // The robot's motion as a second witness (pose_witness.h), used when the input carries B's
  // pose in the base frame (a motion file, OBJECT_POSE); without it nothing changes. One pose
  // measurement every motion_every in-contact samples: the pose's errors (a pose sample's
  // spacing, the contacts' compliance) hold for tens of milliseconds, as the wrench's do
  // (occam_weight), so one 1 kHz stream is not 1000 independent looks a second.
  // kPose: B's whole pose; kRotation: its orientation alone (A's orientation is pinned by
  // any flush contact, its position along a face only by a corner); kOff: the wrench alone.
  MotionWitness motion_witness = MotionWitness::kRotation;
  int motion_every = 20;
  double motion_position_sigma = 0.0005;  // m per axis: arm, grip and contact compliance
  double motion_rotation_sigma = 0.005;   // rad per axis
  double motion_outlier = 1e-6;           // likelihood floor of one pose measurement
  // Landing distance of CF changes (along graph edges and through "no contact"): a move into
  // CF c' lands on its pose nearest the particle's pose, and is taken with probability
  // exp(-(d / landing_distance)^2 / 2), d the pose distance (task.h pose_distance, m): B's pose
  // is continuous, so contact changes happen between poses that touch. 0: always taken.
  double landing_distance = 0.0;
  // Contact onset (from "no contact"): the weight of a CF of k principal contacts is
  // onset_multi_contact^(k - 1), normalised over the CFs; a pose is uniform within its CF.
  // First touch out of free space is one contact: two made within the same millisecond is a
  // coincidence of the demonstrator's motion. 1 gives every CF the same weight (the model's
  // graph: "none" linked to every CF). Neither p_through_none nor p_relocate uses it: those
  // are the filter's recovery, which must reach every CF. The particle filter lands
  // uniformly and carries the prior in its weights. Shipped off (README, "An onset prior").
  double onset_multi_contact = 1.0;

  // Measurement model.
  MeasurementModel measurement = MeasurementModel::kNoiseAware;
  bool use_resulting_cone = false;  // the CF's resulting cone instead of each pose's own
  double force_threshold = -1;      // N; |f| below is "no contact"; < 0: the task's value
  // Plausibility: a wrench with |f| above max_force or |tau| above max_torque is no
  // measurement (a corrupted message, a hostile sender, a unit error) and is skipped like a
  // NaN one (StepStatus.invalid_input, FilterCounters.implausible).
  double max_force = 1e4;           // N
  double max_torque = 1e3;          // N m
  // paper: angular margin (rad) of the friction-cone gate (0 = the paper's hard zero).
  double friction_cone_margin = 0.0;
  // noise_aware:
  double sigma_force = 0.05;            // N, sensor noise per axis
  double sigma_torque = 0.002;          // N m, sensor noise per axis
  TorqueScale torque_scale = TorqueScale::kNoise;
  double characteristic_length = 0.05;  // m, for torque_scale: length
  double relative_error = 0.05;         // model error as a fraction of |wrench| (normalisation)
  // Uncertainty of the grip transform (B's frame as the driver assumes it against B's true
  // frame), 1 sigma per axis. A grip off by dp and dtheta turns B's wrench (f, tau) into
  // (f + dtheta x f, tau + dtheta x tau + dp x f). dp x f is a torque error only, and a large
  // one (2 mm at 10 N is 10 torque sigmas of a good sensor): it widens the torque scale to
  // sqrt(sigma_t^2 + (grip_sigma_position grip_force)^2), at the typical contact force. The
  // rotation's error grows with the whole wrench, as relative_error's does: sigma_eff^2 =
  // 1 + (relative_error^2 + grip_sigma_rotation^2) |z_s|^2. 0: the grip is known.
  // noise_aware only (like relative_error); `cfid identify --estimate-grip` reads
  // grip_sigma_position as its prior.
  double grip_sigma_position = 0.0;     // m
  double grip_sigma_rotation = 0.0;     // rad
  double grip_force = 10.0;             // N, typical contact force (grip_sigma_position)
  double gate_width = 0.1;              // soft friction-cone gate: sine of the angle at 1 sigma
  double outlier_probability = 1e-6;    // floor of the likelihood: no state ever gets zero
  // Normalise each state's likelihood as a density over its own wrench cone (an Occam factor:
  // of two cones that both contain the wrench, the narrower or lower-dimensional one explains
  // it better), instead of exp(-d) alone, which favours the widest cone.
  bool occam = true;
  // noise_aware: a wrench's likelihood inside a cone falls to one half on a facet and below
  // outside (the cone's indicator convolved with the noise: Phi of the signed distance to the
  // nearest facet) instead of staying at its full value right up to the facet.
  bool soft_membership = false;
  // Weight of the Occam factor per sample: the wrench's place inside a cone changes slowly
  // (the demonstrator pushes steadily), so that evidence is one draw per correlation time
  // tau rather than one per sample: occam_weight = sample period / tau.
  double occam_weight = 0.05;  // 1 ms samples, tau = 20 ms
  // Weight of the Occam factor's solid-angle term (the density over a cone's span; the rank
  // terms, for cones that miss dimensions, keep occam_weight). < 0: occam_weight. Nested
  // cones of one rank (a tilted two-vertex CF inside a flush one) both hold a wrench that
  // stays put for seconds, and that evidence does not grow with the samples as the noise's
  // does.
  double occam_extent_weight = -1;
  int occam_samples = 2000;             // Monte Carlo directions per state for the cone's solid angle

  // Resampling.
  Resampling resampling = Resampling::kSystematic;
  double resample_threshold = 0.9;  // resample when ESS / N falls below
  double roughening = 0.0;          // after resampling, P(a particle takes one extra pose step)

  size_t memory_budget = 256u << 20;  // bytes: the process plans model + tables + workspace
};

// Loads `filter:` from a file (config/estimator.yaml); other top-level keys are left to
// their owners (e.g. `process:`), unknown keys inside `filter:` are refused. (The reader of a
// parsed YAML document, parse_filter_params, is in filter_params_yaml.h.)
FilterParams load_filter_params(const std::string& path);

// Throws cfid::InputError listing every inconsistent or out-of-range value ("filter.particles:
// must be >= 1, got 0; filter.p_stay + ...").  `where` prefixes the message (a file name).
void validate(const FilterParams& params, const std::string& where = "filter");

// `params` with its per-step constants turned from one reference step into one sample at
// params.sample_rate_hz (share k = step_share): a probability q of leaving per reference step
// becomes 1 - (1 - q)^k per sample (p_neighbour, p_through_none, pose_move; p_relocate keeps
// its part of p_through_none, p_stay the rest), motion_every counts samples of the same
// duration. The evidence weight k itself is applied by the state space. At the reference
// rate (k = 1) `params` unchanged, to the bit.
FilterParams per_sample_constants(const FilterParams& params);

// The sensor's torque noise scale of the noise-aware model: sigma_torque, or sigma_force *
// characteristic_length with torque_scale: length (before any grip widening).
double sensor_torque_sigma(const FilterParams& params);

const char* to_string(MeasurementModel m);
const char* to_string(Resampling r);
const char* to_string(Engine e);

}  // namespace cfid::filter
