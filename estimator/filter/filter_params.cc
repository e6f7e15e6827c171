#include "estimator/filter/filter_params.h"
#include "estimator/filter/filter_params_yaml.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "common/errors.h"
#include "common/yaml_params.h"

namespace cfid::filter {

namespace {

const char* const kContext = "filter";

std::string key_where(const YAML::Node& node, const char* key, const std::string& file) {
  return cfid::yaml::where(file, node[key]) + ": key 'filter." + key + "'";
}

// "67108864", "64MiB", "512 KiB", "1GB".
size_t parse_bytes(const YAML::Node& node, const char* key, const std::string& file) {
  const YAML::Node n = node[key];
  if (!n.IsScalar()) throw InputError(key_where(node, key, file) + ": expected a size in bytes");
  const std::string text = n.Scalar();
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  std::string unit(end);
  while (!unit.empty() && unit.front() == ' ') unit.erase(unit.begin());
  double scale = 0;
  if (unit.empty() || unit == "B") scale = 1;
  else if (unit == "KiB") scale = 1024.0;
  else if (unit == "MiB") scale = 1024.0 * 1024;
  else if (unit == "GiB") scale = 1024.0 * 1024 * 1024;
  else if (unit == "kB" || unit == "KB") scale = 1e3;
  else if (unit == "MB") scale = 1e6;
  else if (unit == "GB") scale = 1e9;
  if (end == text.c_str() || scale == 0 || !std::isfinite(v) || v < 0) {
    throw InputError(key_where(node, key, file) + ": '" + text +
                     "' is not a size (bytes, or a number with B, KiB, MiB, GiB, kB, MB, GB)");
  }
  return static_cast<size_t>(v * scale);
}

uint64_t parse_seed(const YAML::Node& node, const char* key, const std::string& file) {
  const YAML::Node n = node[key];
  const std::string text = n.IsScalar() ? n.Scalar() : std::string();
  char* end = nullptr;
  const unsigned long long v = std::strtoull(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || text[0] == '-') {
    throw InputError(key_where(node, key, file) + ": expected a non-negative integer");
  }
  return static_cast<uint64_t>(v);
}

template <typename E>
E parse_choice(const YAML::Node& node, const char* key, const std::string& file,
               std::initializer_list<std::pair<const char*, E>> choices, E fallback) {
  if (!node[key]) return fallback;
  const std::string v = cfid::yaml::get_string(node, key, file, kContext);
  std::string list;
  for (const auto& c : choices) {
    if (v == c.first) return c.second;
    list += (list.empty() ? "" : ", ") + std::string(c.first);
  }
  throw InputError(key_where(node, key, file) + ": '" + v + "' is not one of " + list);
}

}  // namespace

FilterParams parse_filter_params(const YAML::Node& document, const std::string& file) {
  // Constructed, never assigned: `node = ...` on a yaml-cpp node that aliases `document`
  // would overwrite the document itself (and hide the other sections from later parsers).
  const YAML::Node node =
      document.IsMap() && document["filter"] ? document["filter"] : document;
  FilterParams p;
  if (node.IsNull()) return p;
  cfid::yaml::check_keys(
      node, file, kContext,
      {"engine", "sample_rate_hz", "decimate", "exact_prune", "particles", "seed", "p_stay", "p_neighbour", "p_through_none", "p_relocate", "pose_move", "neighbour_pose",
       "through_none_pose", "motion_gate", "motion_gate_floor", "landing_distance",
       "motion_witness", "motion_every", "motion_position_sigma", "motion_rotation_sigma",
       "motion_outlier",
       "onset_multi_contact",
       "measurement", "use_resulting_cone", "force_threshold", "max_force", "max_torque", "friction_cone_margin",
       "sigma_force", "sigma_torque", "torque_scale", "characteristic_length", "relative_error",
       "grip_sigma_position", "grip_sigma_rotation", "grip_force",
       "gate_width", "outlier_probability", "occam", "occam_weight", "occam_extent_weight", "soft_membership", "occam_samples", "resampling", "resample_threshold", "roughening",
       "memory_budget"});
  using cfid::yaml::read;
  p.engine = parse_choice<Engine>(node, "engine", file,
                                 {{"particle", Engine::kParticle}, {"exact", Engine::kExact}, {"auto", Engine::kAuto}},
                                 p.engine);
  if (node["sample_rate_hz"] && node["sample_rate_hz"].IsScalar() &&
      node["sample_rate_hz"].Scalar() == "auto")
    p.sample_rate_hz = 0;
  else
    read(node, "sample_rate_hz", p.sample_rate_hz, file, kContext);
  if (node["decimate"] && node["decimate"].IsScalar() && node["decimate"].Scalar() == "auto")
    p.decimate = 0;
  else
    read(node, "decimate", p.decimate, file, kContext);
  read(node, "exact_prune", p.exact_prune, file, kContext);
  read(node, "particles", p.particles, file, kContext);
  if (node["seed"]) p.seed = parse_seed(node, "seed", file);
  read(node, "p_stay", p.p_stay, file, kContext);
  read(node, "p_neighbour", p.p_neighbour, file, kContext);
  read(node, "p_through_none", p.p_through_none, file, kContext);
  read(node, "p_relocate", p.p_relocate, file, kContext);
  read(node, "pose_move", p.pose_move, file, kContext);
  read(node, "onset_multi_contact", p.onset_multi_contact, file, kContext);
  p.neighbour_pose = parse_choice<NeighbourPose>(
      node, "neighbour_pose", file,
      {{"nearest", NeighbourPose::kNearest}, {"uniform", NeighbourPose::kUniform}},
      p.neighbour_pose);
  p.through_none_pose = parse_choice<NeighbourPose>(
      node, "through_none_pose", file,
      {{"nearest", NeighbourPose::kNearest}, {"uniform", NeighbourPose::kUniform}},
      p.through_none_pose);
  p.motion_gate = parse_choice<MotionGate>(
      node, "motion_gate", file,
      {{"false", MotionGate::kOff}, {"true", MotionGate::kOn}, {"auto", MotionGate::kAuto}},
      p.motion_gate);
  read(node, "motion_gate_floor", p.motion_gate_floor, file, kContext);
  read(node, "landing_distance", p.landing_distance, file, kContext);
  p.motion_witness = parse_choice<MotionWitness>(
      node, "motion_witness", file,
      {{"off", MotionWitness::kOff}, {"rotation", MotionWitness::kRotation}, {"pose", MotionWitness::kPose}},
      p.motion_witness);
  read(node, "motion_every", p.motion_every, file, kContext);
  read(node, "motion_position_sigma", p.motion_position_sigma, file, kContext);
  read(node, "motion_rotation_sigma", p.motion_rotation_sigma, file, kContext);
  read(node, "motion_outlier", p.motion_outlier, file, kContext);
  p.measurement = parse_choice<MeasurementModel>(
      node, "measurement", file,
      {{"paper", MeasurementModel::kPaper}, {"noise_aware", MeasurementModel::kNoiseAware}},
      p.measurement);
  read(node, "use_resulting_cone", p.use_resulting_cone, file, kContext);
  read(node, "force_threshold", p.force_threshold, file, kContext);
  read(node, "max_force", p.max_force, file, kContext);
  read(node, "max_torque", p.max_torque, file, kContext);
  read(node, "friction_cone_margin", p.friction_cone_margin, file, kContext);
  read(node, "sigma_force", p.sigma_force, file, kContext);
  read(node, "sigma_torque", p.sigma_torque, file, kContext);
  p.torque_scale = parse_choice<TorqueScale>(
      node, "torque_scale", file, {{"noise", TorqueScale::kNoise}, {"length", TorqueScale::kLength}},
      p.torque_scale);
  read(node, "characteristic_length", p.characteristic_length, file, kContext);
  read(node, "relative_error", p.relative_error, file, kContext);
  read(node, "grip_sigma_position", p.grip_sigma_position, file, kContext);
  read(node, "grip_sigma_rotation", p.grip_sigma_rotation, file, kContext);
  read(node, "grip_force", p.grip_force, file, kContext);
  read(node, "gate_width", p.gate_width, file, kContext);
  read(node, "outlier_probability", p.outlier_probability, file, kContext);
  read(node, "occam", p.occam, file, kContext);
  read(node, "occam_weight", p.occam_weight, file, kContext);
  read(node, "occam_extent_weight", p.occam_extent_weight, file, kContext);
  read(node, "soft_membership", p.soft_membership, file, kContext);
  read(node, "occam_samples", p.occam_samples, file, kContext);
  p.resampling = parse_choice<Resampling>(
      node, "resampling", file,
      {{"systematic", Resampling::kSystematic}, {"stratified", Resampling::kStratified}},
      p.resampling);
  read(node, "resample_threshold", p.resample_threshold, file, kContext);
  read(node, "roughening", p.roughening, file, kContext);
  if (node["memory_budget"]) p.memory_budget = parse_bytes(node, "memory_budget", file);
  validate(p, file);
  return p;
}

FilterParams load_filter_params(const std::string& path) {
  const YAML::Node doc = cfid::yaml::load_file(path);
  if (!doc.IsMap()) throw InputError(path + ": expected a mapping with a 'filter:' key");
  if (!doc["filter"]) throw InputError(path + ": no 'filter:' section");
  return parse_filter_params(doc, path);
}

void validate(const FilterParams& p, const std::string& where) {
  std::string problems;
  auto need = [&](bool ok, const std::string& what) {
    if (!ok) problems += (problems.empty() ? "" : "; ") + what;
  };
  auto num = [](double v) { return std::to_string(v); };
  auto probability = [&](double v, const char* name) {
    need(std::isfinite(v) && v >= 0 && v <= 1,
         std::string("filter.") + name + ": must be in [0, 1], got " + num(v));
  };
  need(std::isfinite(p.sample_rate_hz) && p.sample_rate_hz >= 0 && p.sample_rate_hz <= 1e6,
       "filter.sample_rate_hz: must be auto (0) or in (0, 1e6] Hz, got " + num(p.sample_rate_hz));
  need(p.decimate >= 0 && p.decimate <= 100,
       "filter.decimate: must be auto (0) or 1-100 samples a step, got " + std::to_string(p.decimate));
  need(std::isfinite(p.exact_prune) && p.exact_prune >= 0 && p.exact_prune < 1,
       "filter.exact_prune: must be in [0, 1), got " + num(p.exact_prune));
  need(p.particles >= 1, "filter.particles: must be >= 1, got " + std::to_string(p.particles));
  probability(p.p_stay, "p_stay");
  probability(p.p_neighbour, "p_neighbour");
  probability(p.p_through_none, "p_through_none");
  const double sum = p.p_stay + p.p_neighbour + p.p_through_none;
  need(std::abs(sum - 1) < 1e-9,
       "filter.p_stay + p_neighbour + p_through_none: must sum to 1, got " + num(sum));
  probability(p.p_relocate, "p_relocate");
  need(!(p.p_relocate > p.p_through_none),
       "filter.p_relocate: must be <= p_through_none (it is a part of it), got " +
           num(p.p_relocate) + " > " + num(p.p_through_none));
  probability(p.pose_move, "pose_move");
  need(std::isfinite(p.onset_multi_contact) && p.onset_multi_contact > 0 &&
           p.onset_multi_contact <= 1,
       "filter.onset_multi_contact: must be in (0, 1], got " + num(p.onset_multi_contact));
  need(std::isfinite(p.force_threshold),
       "filter.force_threshold: must be finite (< 0 means the task's)");
  need(std::isfinite(p.max_force) && p.max_force > 0 && p.max_force > p.force_threshold,
       "filter.max_force: must be finite, > 0 and above force_threshold, got " + num(p.max_force));
  need(std::isfinite(p.max_torque) && p.max_torque > 0,
       "filter.max_torque: must be finite and > 0, got " + num(p.max_torque));
  need(std::isfinite(p.friction_cone_margin) && p.friction_cone_margin >= 0 &&
           p.friction_cone_margin < 1.5,
       "filter.friction_cone_margin: must be in [0, 1.5) rad, got " + num(p.friction_cone_margin));
  need(std::isfinite(p.sigma_force) && p.sigma_force > 0,
       "filter.sigma_force: must be > 0, got " + num(p.sigma_force));
  need(std::isfinite(p.sigma_torque) && p.sigma_torque > 0,
       "filter.sigma_torque: must be > 0, got " + num(p.sigma_torque));
  need(std::isfinite(p.characteristic_length) && p.characteristic_length > 0,
       "filter.characteristic_length: must be > 0, got " + num(p.characteristic_length));
  need(std::isfinite(p.relative_error) && p.relative_error >= 0,
       "filter.relative_error: must be >= 0, got " + num(p.relative_error));
  // Beyond 0.1 m or 0.5 rad the grip is not "uncertain" but unknown: the small-angle error
  // model above no longer holds.
  need(std::isfinite(p.grip_sigma_position) && p.grip_sigma_position >= 0 &&
           p.grip_sigma_position <= 0.1,
       "filter.grip_sigma_position: must be in [0, 0.1] m, got " + num(p.grip_sigma_position));
  need(std::isfinite(p.grip_sigma_rotation) && p.grip_sigma_rotation >= 0 &&
           p.grip_sigma_rotation <= 0.5,
       "filter.grip_sigma_rotation: must be in [0, 0.5] rad, got " + num(p.grip_sigma_rotation));
  need(std::isfinite(p.grip_force) && p.grip_force > 0 && p.grip_force <= 1e4,
       "filter.grip_force: must be in (0, 10000] N, got " + num(p.grip_force));
  need(std::isfinite(p.gate_width) && p.gate_width > 0,
       "filter.gate_width: must be > 0, got " + num(p.gate_width));
  need(std::isfinite(p.outlier_probability) && p.outlier_probability > 0 &&
           p.outlier_probability < 1,
       "filter.outlier_probability: must be in (0, 1), got " + num(p.outlier_probability));
  need(std::isfinite(p.occam_weight) && p.occam_weight > 0 && p.occam_weight <= 1,
       "filter.occam_weight: must be in (0, 1], got " + num(p.occam_weight));
  need(std::isfinite(p.occam_extent_weight) && p.occam_extent_weight <= 1,
       "filter.occam_extent_weight: must be <= 1 (< 0: occam_weight), got " +
           num(p.occam_extent_weight));
  probability(p.motion_gate_floor, "motion_gate_floor");
  need(std::isfinite(p.landing_distance) && p.landing_distance >= 0 && p.landing_distance <= 1,
       "filter.landing_distance: must be in [0, 1] m, got " + num(p.landing_distance));
  need(p.motion_every >= 1 && p.motion_every <= 100000,
       "filter.motion_every: must be in 1..100000 samples, got " + std::to_string(p.motion_every));
  need(std::isfinite(p.motion_position_sigma) && p.motion_position_sigma > 0 &&
           p.motion_position_sigma <= 0.1,
       "filter.motion_position_sigma: must be in (0, 0.1] m, got " + num(p.motion_position_sigma));
  need(std::isfinite(p.motion_rotation_sigma) && p.motion_rotation_sigma > 0 &&
           p.motion_rotation_sigma <= 1,
       "filter.motion_rotation_sigma: must be in (0, 1] rad, got " + num(p.motion_rotation_sigma));
  need(std::isfinite(p.motion_outlier) && p.motion_outlier > 0 && p.motion_outlier < 1,
       "filter.motion_outlier: must be in (0, 1), got " + num(p.motion_outlier));
  need(p.occam_samples >= 10 && p.occam_samples <= 1000000,
       "filter.occam_samples: must be in 10..1000000, got " + std::to_string(p.occam_samples));
  probability(p.resample_threshold, "resample_threshold");
  probability(p.roughening, "roughening");
  need(p.memory_budget > 0, "filter.memory_budget: must be > 0");
  if (!problems.empty()) throw InputError(where + ": " + problems);
}

FilterParams per_sample_constants(const FilterParams& params) {
  const double k = step_share(params.sample_rate_hz);
  if (k == 1.0) return params;
  FilterParams p = params;
  const auto per_sample = [k](double q) { return -std::expm1(k * std::log1p(-q)); };
  p.p_neighbour = per_sample(params.p_neighbour);
  p.p_through_none = per_sample(params.p_through_none);
  p.p_relocate = params.p_through_none > 0
                     ? params.p_relocate * (p.p_through_none / params.p_through_none)
                     : 0.0;
  p.p_stay = 1.0 - p.p_neighbour - p.p_through_none;
  p.pose_move = per_sample(params.pose_move);
  p.motion_every = std::max(1, static_cast<int>(std::lround(params.motion_every / k)));
  return p;
}

double sensor_torque_sigma(const FilterParams& p) {
  return p.torque_scale == TorqueScale::kNoise ? p.sigma_torque
                                               : p.sigma_force * p.characteristic_length;
}

const char* to_string(MeasurementModel m) {
  return m == MeasurementModel::kPaper ? "paper" : "noise_aware";
}
const char* to_string(Engine e) {
  return e == Engine::kExact ? "exact" : e == Engine::kAuto ? "auto" : "particle";
}

int resolve_decimate(const FilterParams& params, int dim) {
  if (params.decimate > 0) return params.decimate;
  return dim == 3 && resolve_engine(params.engine, dim) == Engine::kExact
             ? FilterParams::kExactBlock3d
             : 1;
}

Engine resolve_engine(Engine engine, int dim) {
  (void)dim;  // both dims: the exact engine (in 3D in blocks, resolve_decimate)
  return engine == Engine::kAuto ? Engine::kExact : engine;
}
const char* to_string(Resampling r) {
  return r == Resampling::kSystematic ? "systematic" : "stratified";
}

}  // namespace cfid::filter
