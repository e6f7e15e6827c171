#include "estimator/simulate/sim_params.h"

#include <cmath>
#include <sstream>

#include "common/errors.h"
#include "common/yaml_params.h"

namespace cfid::simulate {
namespace {

void check_range(const Range& r, const char* name, double min_lo, bool positive) {
  if (!(std::isfinite(r.lo) && std::isfinite(r.hi)) || r.lo > r.hi || r.lo < min_lo ||
      (positive && r.lo <= 0)) {
    std::ostringstream m;
    m << name << ": expected [lo, hi] with " << (positive ? "0 < " : "") << "lo <= hi"
      << (min_lo > -1e300 && !positive ? ", lo >= " + std::to_string(min_lo) : std::string())
      << ", got [" << r.lo << ", " << r.hi << "]";
    throw InputError(m.str());
  }
}

void check_value(double v, const char* name, double lo, double hi, bool open_lo) {
  if (!std::isfinite(v) || v < lo || v > hi || (open_lo && v == lo)) {
    std::ostringstream m;
    m << name << ": must be in " << (open_lo ? "(" : "[") << lo << ", " << hi << "], got " << v;
    throw InputError(m.str());
  }
}

}  // namespace

void validate(const SimParams& p) {
  check_value(p.sample_rate_hz, "sample_rate_hz", 1, 1e6, false);
  check_range(p.force, "force", 0, true);
  check_range(p.dwell_s, "dwell_s", 0, true);
  check_value(p.ramp_s, "ramp_s", 0, 60, true);
  check_value(p.transition_s, "transition_s", 0, 60, false);
  check_range(p.start_gap_s, "start_gap_s", 0, true);
  check_range(p.end_gap_s, "end_gap_s", 0, true);
  check_range(p.gap_s, "gap_s", 0, true);
  check_range(p.pose_hold_s, "pose_hold_s", 0, true);
  check_value(p.pose_blend_s, "pose_blend_s", 0, 60, false);
  check_value(p.approach_share, "approach_share", 0, 1, false);
  check_value(p.load_share_min, "load_share_min", 0, 1, true);
  check_value(p.generator_skew, "generator_skew", 0.1, 10, true);
  const char* offset_keys[3] = {"grip_offset[0]", "grip_offset[1]", "grip_offset[2]"};
  const char* rpy_keys[3] = {"grip_rpy[0]", "grip_rpy[1]", "grip_rpy[2]"};
  for (int j = 0; j < 3; ++j) {
    check_value(p.grip_offset[j], offset_keys[j], -1, 1, false);  // m
    check_value(p.grip_rpy[j], rpy_keys[j], -M_PI, M_PI, false);  // rad
  }
  check_value(p.force_noise, "force_noise", 0, 1e3, false);
  check_value(p.torque_noise, "torque_noise", 0, 1e3, false);
  check_value(p.force_bias_max, "force_bias_max", 0, 1e3, false);
  check_value(p.torque_bias_max, "torque_bias_max", 0, 1e3, false);
  check_range(p.walk_length, "walk_length", 1, false);
  check_value(p.walk_gap_probability, "walk_gap_probability", 0, 1, false);
  // Each phase must last at least a few samples, or a step would vanish between samples.
  const double dt = 1.0 / p.sample_rate_hz;
  if (p.dwell_s.lo < 5 * dt)
    throw InputError("dwell_s: must last at least 5 samples (" + std::to_string(5 * dt) + " s)");
  if (p.gap_s.lo < 5 * dt || p.start_gap_s.lo < 5 * dt || p.end_gap_s.lo < 5 * dt)
    throw InputError("gap_s, start_gap_s, end_gap_s: must last at least 5 samples");
}

SimParams load_sim_params(const std::string& path) {
  YAML::Node root = yaml::load_file(path);
  SimParams p;
  if (!root || root.IsNull()) return p;
  if (!root.IsMap()) throw InputError(path + ": expected a map of simulator parameters");
  yaml::check_keys(root, path, "",
                   {"seed", "sample_rate_hz", "force", "dwell_s", "ramp_s", "transition_s",
                    "start_gap_s", "end_gap_s", "gap_s", "pose_hold_s", "pose_blend_s", "approach_share",
                    "load_share_min", "generator_skew", "grip_offset", "grip_rpy", "force_noise", "torque_noise", "force_bias_max",
                    "torque_bias_max", "walk_length", "walk_gap_probability"});
  auto range = [&](const char* key, Range& r) {
    if (!root[key]) return;
    auto v = yaml::get_doubles(root, key, path, "", 2);
    r = {v[0], v[1]};
    try {
      check_range(r, key, -1e300, false);
    } catch (const InputError& e) {
      throw InputError(yaml::where(path, root[key]) + ": " + e.what());
    }
  };
  if (root["seed"]) {
    const int s = yaml::get_int(root, "seed", path, "");
    if (s < 0) throw InputError(yaml::where(path, root["seed"]) + ": 'seed': must be >= 0");
    p.seed = static_cast<uint64_t>(s);
  }
  yaml::read(root, "sample_rate_hz", p.sample_rate_hz, path, "");
  range("force", p.force);
  range("dwell_s", p.dwell_s);
  yaml::read(root, "ramp_s", p.ramp_s, path, "");
  yaml::read(root, "transition_s", p.transition_s, path, "");
  range("start_gap_s", p.start_gap_s);
  range("end_gap_s", p.end_gap_s);
  range("gap_s", p.gap_s);
  range("pose_hold_s", p.pose_hold_s);
  yaml::read(root, "pose_blend_s", p.pose_blend_s, path, "");
  yaml::read(root, "approach_share", p.approach_share, path, "");
  yaml::read(root, "load_share_min", p.load_share_min, path, "");
  yaml::read(root, "generator_skew", p.generator_skew, path, "");
  auto triple = [&](const char* key, std::array<double, 3>& a) {
    if (!root[key]) return;
    const auto v = yaml::get_doubles(root, key, path, "", 3);
    for (int j = 0; j < 3; ++j) a[j] = v[j];
  };
  triple("grip_offset", p.grip_offset);
  triple("grip_rpy", p.grip_rpy);
  yaml::read(root, "force_noise", p.force_noise, path, "");
  yaml::read(root, "torque_noise", p.torque_noise, path, "");
  yaml::read(root, "force_bias_max", p.force_bias_max, path, "");
  yaml::read(root, "torque_bias_max", p.torque_bias_max, path, "");
  range("walk_length", p.walk_length);
  yaml::read(root, "walk_gap_probability", p.walk_gap_probability, path, "");
  try {
    validate(p);
  } catch (const InputError& e) {
    throw InputError(path + ": " + e.what());
  }
  return p;
}

}  // namespace cfid::simulate
