#include "estimator/simulate/simulate.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>

#include "common/demand.h"
#include "common/errors.h"
#include "common/rng.h"
#include "common/yaml_params.h"
#include "estimator/model/geometry.h"

namespace cfid::simulate {
namespace {

using model::ContactFormation;
using model::Model;
using model::PoseSample;
using Eigen::VectorXd;

// The simulator's distributions over the common generator (common/rng.h).
class Rng : public Xoshiro256 {
 public:
  explicit Rng(uint64_t seed) : Xoshiro256(seed) {}
  // (0, 1]: never 0, so that logs and powers are safe.
  double uniform() { return (static_cast<double>(next() >> 11) + 1.0) * (1.0 / 9007199254740992.0); }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  double uniform(const Range& r) { return uniform(r.lo, r.hi); }
  int below(int n) { return static_cast<int>(next() % static_cast<uint64_t>(n)); }
  double normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double u1 = uniform(), u2 = uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    spare_ = r * std::sin(2 * M_PI * u2);
    has_spare_ = true;
    return r * std::cos(2 * M_PI * u2);
  }

 private:
  double spare_ = 0;
  bool has_spare_ = false;
};

double smoothstep(double s) {
  s = std::clamp(s, 0.0, 1.0);
  return s * s * (3 - 2 * s);
}

// Force part of a model-layout wrench: (fx, fy) in dim 2, (fx, fy, fz) in dim 3.
double force_norm(const VectorXd& w) { return w.head(w.size() == 3 ? 2 : 3).norm(); }

// Which principal contact each generator column comes from: the column's torque must be
// the torque of its force at one of the pose's contact points (up to the contact location
// uncertainty eta the model may have expanded it by). -1: none found.
std::vector<int> attribute_columns(const PoseSample& pose, const Model& model) {
  const Eigen::MatrixXd& g = pose.cone.generators;
  const int d = static_cast<int>(g.rows());
  std::vector<int> principal(g.cols(), -1);
  const double eta = model.task.contact_uncertainty.norm();
  for (int j = 0; j < g.cols(); ++j) {
    Eigen::Vector3d f = Eigen::Vector3d::Zero();
    Eigen::Vector3d tau = Eigen::Vector3d::Zero();
    if (d == 3) {
      f.head<2>() = g.col(j).head<2>();
      tau.z() = g(2, j);
    } else {
      f = g.col(j).head<3>();
      tau = g.col(j).tail<3>();
    }
    const double fn = f.norm();
    if (fn < 1e-12) continue;
    double best = 1e-9 + fn * (2 * eta + 1e-4);
    for (const auto& c : pose.contacts) {
      if (f.dot(c.normal) <= 0) continue;
      Eigen::Vector3d predicted = c.point.cross(f);
      if (d == 3) predicted.head<2>().setZero();
      const double residual = (predicted - tau).norm();
      if (residual <= best) {
        best = residual;
        principal[j] = c.principal;
      }
    }
  }
  return principal;
}

// A random unit-force direction in the pose's cone: a positive combination of its generators
// in which every principal contact carries at least `load_share_min` of an even share.
VectorXd draw_direction(const PoseSample& pose, const std::vector<int>& principal,
                        const SimParams& params, Rng& rng) {
  const Eigen::MatrixXd& g = pose.cone.generators;
  std::map<int, std::vector<int>> groups;
  for (int j = 0; j < g.cols(); ++j)
    if (principal[j] >= 0) groups[principal[j]].push_back(j);
  if (groups.empty()) {  // contacts unknown: one group of all columns
    for (int j = 0; j < g.cols(); ++j) groups[-1].push_back(j);
  }
  VectorXd u = VectorXd::Zero(g.rows());
  double share_sum = 0;
  for (auto& [p, cols] : groups) {
    VectorXd part = VectorXd::Zero(g.rows());
    for (int j : cols) part += std::pow(rng.uniform(), params.generator_skew) * g.col(j);
    const double n = force_norm(part);
    if (n < 1e-12) continue;
    const double share = params.load_share_min + (1 - params.load_share_min) * rng.uniform();
    u += share * part / n;
    share_sum += share;
  }
  CFID_DEMAND(share_sum > 0);
  const double n = force_norm(u);
  CFID_DEMAND(n > 1e-12);
  return u / n;
}

double pose_distance(const model::Pose& a, const model::Pose& b, int dim) {
  if (dim == 2) return (a.head<2>() - b.head<2>()).norm() + 0.05 * std::abs(a[2] - b[2]);
  const double dot = std::min(1.0, std::abs(a.tail<4>().normalized().dot(b.tail<4>().normalized())));
  return (a.head<3>() - b.head<3>()).norm() + 0.05 * 2 * std::acos(dot);
}

struct PoseKey {
  int pose = 0;
  double t = 0;  // becomes current at t; blending to the next key ends at the next key's t
  VectorXd u;    // unit-force direction
};

// One stay in a CF: its pose walk covers [t_begin, t_end] (blends with neighbours included).
struct Visit {
  int cf = 0;
  double t_begin = 0, t_end = 0;
  double level = 0;          // N
  std::vector<PoseKey> keys;
};

// A maximal run of CFs between gaps: ramp up, visits with blends, ramp down.
struct Period {
  double t_begin = 0, t_end = 0;
  double phase = 0;           // of the slow force modulation
  std::vector<Visit> visits;
  std::vector<double> blend_begin;  // per visit boundary k -> k+1
};

class Walker {
 public:
  Walker(const Model& model, const SimParams& params, Rng& rng)
      : model_(model), params_(params), rng_(rng), attribution_(model.n_cf()) {}

  const std::vector<int>& attribution(int cf, int pose) {
    auto& per_cf = attribution_[cf];
    if (per_cf.empty()) per_cf.resize(model_.cfs[cf].poses.size());
    auto& a = per_cf[pose];
    if (a.empty()) a = attribute_columns(model_.cfs[cf].poses[pose], model_);
    return a;
  }

  // Fills visit.keys from t_begin to t_end, starting near `previous` (or anywhere when null).
  // With a next CF (>= 0) and approach_share > 0, the last approach_share of the time before
  // t_switch walks the shortest way to the pose nearest the next CF's poses.
  void walk(Visit& visit, const model::Pose* previous, int next_cf, double t_switch) {
    const ContactFormation& cf = model_.cfs[visit.cf];
    const int n = static_cast<int>(cf.poses.size());
    int pose = rng_.below(n);
    if (previous) {
      double best = 1e300;
      for (int i = 0; i < n; ++i) {
        const double d = pose_distance(*previous, cf.poses[i].pose, model_.task.dim);
        if (d < best) best = d, pose = i;
      }
    }
    const bool approach = next_cf >= 0 && params_.approach_share > 0;
    const double t_approach =
        approach ? t_switch - params_.approach_share * (t_switch - visit.t_begin) : visit.t_end;
    double t = visit.t_begin;
    auto push = [&](double at) {
      PoseKey key;
      key.pose = pose;
      key.t = at;
      key.u = draw_direction(cf.poses[pose], attribution(visit.cf, pose), params_, rng_);
      visit.keys.push_back(key);
    };
    for (;;) {
      push(t);
      if (t > visit.t_end) return;
      const double next_t = t + params_.pose_blend_s + rng_.uniform(params_.pose_hold_s);
      if (approach && next_t >= t_approach) break;
      t = next_t;
      const auto& nb = cf.poses[pose].neighbours;
      if (!nb.empty()) pose = nb[rng_.below(static_cast<int>(nb.size()))];
    }
    // The approach: the shortest path over pose neighbours to the meeting pose, its steps
    // spread evenly over [t_approach, t_switch]; then the meeting pose until the end.
    const std::vector<int> path = path_to(visit.cf, pose, meeting_pose(visit.cf, next_cf));
    const double t0 = std::max(t, t_approach);
    const double step = path.size() > 1 ? (t_switch - t0) / static_cast<double>(path.size()) : 0;
    for (size_t k = 1; k < path.size(); ++k) {
      pose = path[k];
      const double at = t0 + step * static_cast<double>(k);
      if (at > visit.keys.back().t) push(at);
      else visit.keys.back().pose = pose, visit.keys.back().u = draw_direction(
               cf.poses[pose], attribution(visit.cf, pose), params_, rng_);
    }
  }

 private:
  // The pose of `cf` nearest any pose of `next`.
  int meeting_pose(int cf, int next) const {
    const auto& a = model_.cfs[cf].poses;
    const auto& b = model_.cfs[next].poses;
    int best_i = 0;
    double best = 1e300;
    for (size_t i = 0; i < a.size(); ++i)
      for (const auto& q : b) {
        const double d = pose_distance(a[i].pose, q.pose, model_.task.dim);
        if (d < best) best = d, best_i = static_cast<int>(i);
      }
    return best_i;
  }
  // Shortest path from -> to over PoseSample::neighbours (breadth first); {from} when `to`
  // cannot be reached.
  std::vector<int> path_to(int cf, int from, int to) const {
    const auto& poses = model_.cfs[cf].poses;
    std::vector<int> parent(poses.size(), -1);
    std::vector<int> queue = {from};
    parent[from] = from;
    for (size_t head = 0; head < queue.size() && parent[to] < 0; ++head)
      for (int j : poses[queue[head]].neighbours)
        if (j >= 0 && j < static_cast<int>(poses.size()) && parent[j] < 0) {
          parent[j] = queue[head];
          queue.push_back(j);
        }
    if (parent[to] < 0) return {from};
    std::vector<int> path = {to};
    while (path.back() != from) path.push_back(parent[path.back()]);
    return {path.rbegin(), path.rend()};
  }

  const Model& model_;
  const SimParams& params_;
  Rng& rng_;
  std::vector<std::vector<std::vector<int>>> attribution_;
};

// Direction of a visit at time t, with the current pose and the pose being blended to.
VectorXd direction_at(const Visit& v, double t, const SimParams& params, int& pose, int& blend_to) {
  size_t k = 0;
  while (k + 1 < v.keys.size() && v.keys[k + 1].t <= t) ++k;
  pose = v.keys[k].pose;
  blend_to = -1;
  if (k + 1 < v.keys.size()) {
    const double start = v.keys[k + 1].t - params.pose_blend_s;
    if (t > start && params.pose_blend_s > 0) {
      const double s = smoothstep((t - start) / params.pose_blend_s);
      if (v.keys[k + 1].pose != pose) blend_to = v.keys[k + 1].pose;
      return (1 - s) * v.keys[k].u + s * v.keys[k + 1].u;
    }
  }
  return v.keys[k].u;
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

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

std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      out += buf;
    } else {
      out += c;
    }
  }
  return out + "\"";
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

std::vector<std::string> parse_sequence(const std::string& text) {
  std::vector<std::string> out;
  std::string item;
  std::istringstream in(text);
  int index = 0;
  while (std::getline(in, item, ';')) {
    ++index;
    item = trim(item);
    if (item.empty())
      throw InputError("--sequence: step " + std::to_string(index) + " is empty");
    out.push_back(item);
  }
  if (!text.empty() && text.back() == ';')
    throw InputError("--sequence: step " + std::to_string(index + 1) + " is empty");
  if (out.empty()) throw InputError("--sequence: no steps given");
  return out;
}

void check_sequence(const Model& model, const std::vector<std::string>& seq) {
  if (model.n_cf() == 0) throw InputError("model: has no contact formations");
  int n_cf = 0;
  int prev = -2;  // -2: before the start, -1: none
  for (size_t k = 0; k < seq.size(); ++k) {
    const std::string step = "--sequence step " + std::to_string(k + 1);
    const int cf = seq[k] == "none" ? -1 : model.find_cf(seq[k]);
    if (cf == -1 && seq[k] != "none")
      throw InputError(step + ": unknown CF '" + seq[k] + "' (not in the model)");
    if (cf >= 0) {
      ++n_cf;
      if (model.cfs[cf].poses.empty())
        throw InputError(step + ": CF '" + seq[k] + "' has no pose samples in the model");
      for (const auto& p : model.cfs[cf].poses)
        if (p.cone.generators.cols() == 0 || p.cone.generators.rows() != model.wrench_dim())
          throw InputError(step + ": CF '" + seq[k] + "' has a pose sample without a wrench cone");
    }
    if (prev != -2) {
      const std::string transition = " (" + seq[k - 1] + " -> " + seq[k] + ")";
      if (prev == cf) throw InputError(step + transition + ": repeats the previous step");
      if (prev >= 0 && cf >= 0 && !model.are_neighbours(prev, cf))
        throw InputError(step + transition +
                         ": not a graph transition (neither contact set contains the other; "
                         "go through 'none' for a gap)");
    }
    prev = cf;
  }
  if (n_cf == 0) throw InputError("--sequence: no contact formation in it (only 'none')");
}

std::vector<std::string> random_walk(const Model& model, const SimParams& params, uint64_t seed) {
  if (model.n_cf() == 0) throw InputError("model: has no contact formations");
  Rng rng(seed ^ 0x5eed5eed5eedULL);
  const int lo = static_cast<int>(std::ceil(params.walk_length.lo));
  const int hi = std::max(lo, static_cast<int>(std::floor(params.walk_length.hi)));
  const int length = lo + rng.below(hi - lo + 1);
  std::vector<std::string> seq;
  int cf = rng.below(model.n_cf());
  seq.push_back(model.cfs[cf].name);
  for (int k = 1; k < length; ++k) {
    const auto& nb = model.cfs[cf].neighbours;
    const bool gap = nb.empty() || rng.uniform() < params.walk_gap_probability;
    if (gap) {
      if (model.n_cf() == 1) break;
      seq.push_back("none");
      int next = rng.below(model.n_cf() - 1);
      cf = next >= cf ? next + 1 : next;
    } else {
      cf = nb[rng.below(static_cast<int>(nb.size()))];
    }
    seq.push_back(model.cfs[cf].name);
  }
  return seq;
}

SimulatedDemo simulate(const Model& model, const std::vector<std::string>& sequence,
                       const SimParams& params) {
  validate(params);
  check_sequence(model, sequence);
  Rng rng(params.seed);
  Walker walker(model, params, rng);
  const int d = model.wrench_dim();

  // Lay out the periods of contact between gaps.
  std::vector<Period> periods;
  double t = rng.uniform(params.start_gap_s);
  const double smallest_gap = params.gap_s.lo;
  std::vector<std::vector<int>> runs(1);
  for (const auto& name : sequence) {
    if (name == "none") {
      if (!runs.back().empty()) runs.emplace_back();
    } else {
      runs.back().push_back(model.find_cf(name));
    }
  }
  if (runs.back().empty()) runs.pop_back();
  // A leading "none" lengthens the start gap.
  if (sequence.front() == "none") t += rng.uniform(params.gap_s);
  const model::Pose* previous_pose = nullptr;
  for (size_t r = 0; r < runs.size(); ++r) {
    Period period;
    period.t_begin = t;
    period.phase = rng.uniform(0, 2 * M_PI);
    const auto& run = runs[r];
    double cursor = t + params.ramp_s;
    for (size_t k = 0; k < run.size(); ++k) {
      Visit v;
      v.cf = run[k];
      v.level = rng.uniform(params.force);
      v.t_begin = k == 0 ? t : period.blend_begin.back();
      cursor += rng.uniform(params.dwell_s);
      if (k + 1 < run.size()) {
        period.blend_begin.push_back(cursor);
        cursor += params.transition_s;
        v.t_end = cursor;
      } else {
        cursor += params.ramp_s;
        v.t_end = cursor;
      }
      period.visits.push_back(std::move(v));
    }
    period.t_end = cursor;
    for (size_t k = 0; k < period.visits.size(); ++k) {
      Visit& v = period.visits[k];
      const int next_cf = k + 1 < period.visits.size() ? period.visits[k + 1].cf : -1;
      walker.walk(v, previous_pose, next_cf, v.t_end - params.transition_s);
      // The next CF starts near where this one is at the start of the blend.
      const double t_switch = v.t_end - params.transition_s;
      size_t key = 0;
      while (key + 1 < v.keys.size() && v.keys[key + 1].t <= t_switch) ++key;
      previous_pose = &model.cfs[v.cf].poses[v.keys[key].pose].pose;
    }
    periods.push_back(std::move(period));
    t = cursor + (r + 1 < runs.size() ? std::max(smallest_gap, rng.uniform(params.gap_s))
                                      : rng.uniform(params.end_gap_s));
  }
  if (sequence.back() == "none") t += rng.uniform(params.gap_s);
  const double duration = t;

  SimulatedDemo demo;
  demo.sequence = sequence;
  const double threshold = model.task.force_threshold;
  for (int i = 0; i < 3; ++i) {
    demo.bias[i] = rng.uniform(-params.force_bias_max, params.force_bias_max);
    demo.bias[3 + i] = rng.uniform(-params.torque_bias_max, params.torque_bias_max);
  }
  const long n = static_cast<long>(std::floor(duration * params.sample_rate_hz)) + 1;
  demo.samples.resize(n);
  demo.clean.assign(n, Wrench::Zero());
  demo.labels.resize(n);
  demo.cf_index.assign(n, -1);
  demo.cf_blend.assign(n, -1);
  demo.pose_index.assign(n, -1);
  demo.pose_blend.assign(n, -1);
  // The grip error (SimParams::grip_offset, grip_rpy): R = Rz(yaw) Ry(pitch) Rx(roll).
  const Eigen::Vector3d grip_p(params.grip_offset[0], params.grip_offset[1], params.grip_offset[2]);
  const Eigen::Matrix3d grip_r =
      model::rotation_from_rpy(params.grip_rpy[0], params.grip_rpy[1], params.grip_rpy[2]);
  const bool grip_error = grip_p.squaredNorm() > 0 || params.grip_rpy[0] != 0 ||
                          params.grip_rpy[1] != 0 || params.grip_rpy[2] != 0;
  size_t pi = 0;
  for (long i = 0; i < n; ++i) {
    const double ti = static_cast<double>(i) / params.sample_rate_hz;
    demo.samples[i].t = ti;
    demo.labels[i] = {ti, "none"};
    while (pi < periods.size() && periods[pi].t_end <= ti) ++pi;
    if (pi < periods.size() && periods[pi].t_begin < ti) {
      const Period& p = periods[pi];
      const double envelope = smoothstep((ti - p.t_begin) / params.ramp_s) *
                              smoothstep((p.t_end - ti) / params.ramp_s);
      // Which visit, and the blend towards the next one.
      size_t k = 0;
      while (k < p.blend_begin.size() && p.blend_begin[k] + params.transition_s <= ti) ++k;
      double s = 0;
      if (k < p.blend_begin.size() && ti > p.blend_begin[k])
        s = params.transition_s > 0 ? smoothstep((ti - p.blend_begin[k]) / params.transition_s) : 1;
      const Visit& a = p.visits[k];
      int pose_a, blend_a;
      VectorXd u = direction_at(a, ti, params, pose_a, blend_a);
      double level = a.level;
      int label_cf = a.cf, other_cf = -1, pose = pose_a, pose_to = blend_a;
      if (s > 0) {
        const Visit& b = p.visits[k + 1];
        int pose_b, blend_b;
        const VectorXd ub = direction_at(b, ti, params, pose_b, blend_b);
        u = (1 - s) * u + s * ub;
        level = (1 - s) * a.level + s * b.level;
        other_cf = b.cf;
        if (s >= 0.5) {
          label_cf = b.cf, other_cf = a.cf, pose = pose_b, pose_to = blend_b;
        }
      }
      const double force = envelope * level * (1 + 0.15 * std::sin(2 * M_PI * ti / 1.7 + p.phase));
      const double un = force_norm(u);
      if (force > 0 && un > 1e-12) {
        const VectorXd w = (force / un) * u;
        Wrench& c = demo.clean[i];
        if (d == 3) {
          c[0] = w[0], c[1] = w[1], c[5] = w[2];
        } else {
          c = w;
        }
        demo.cf_index[i] = label_cf;
        demo.cf_blend[i] = other_cf;
        demo.pose_index[i] = pose;
        demo.pose_blend[i] = pose_to;
        if (force >= threshold) demo.labels[i].cf = model.cfs[label_cf].name;
      }
    }
    if (grip_error) {
      Wrench& c = demo.clean[i];
      const Eigen::Vector3d f = grip_r * c.head<3>();
      const Eigen::Vector3d tau = grip_r * c.tail<3>() + grip_p.cross(f);
      c << f, tau;
    }
    Wrench noisy = demo.clean[i] + demo.bias;
    for (int j = 0; j < 3; ++j) {
      noisy[j] += params.force_noise * rng.normal();
      noisy[3 + j] += params.torque_noise * rng.normal();
    }
    demo.samples[i].w = noisy;
  }
  demo.duration_s = demo.samples.back().t;

  for (long i = 0; i < n; ++i) {
    const std::string& cf = demo.labels[i].cf;
    if (cf == "none") continue;
    if (i > 0 && demo.labels[i - 1].cf == cf) {
      demo.segments.back().t_end = demo.labels[i].t;
    } else {
      demo.segments.push_back({cf, demo.labels[i].t, demo.labels[i].t});
    }
  }
  return demo;
}

std::string format_truth_json(const SimulatedDemo& demo, const Model& model,
                              const std::string& demo_name, const std::string& csv_name,
                              const std::string& labels_name) {
  constexpr double kMinRun = 0.03;  // as the physics demonstrations: shorter runs are left out
  std::vector<std::string> seq;
  for (const auto& s : demo.segments)
    if (s.t_end - s.t_start >= kMinRun && (seq.empty() || seq.back() != s.cf)) seq.push_back(s.cf);
  std::vector<std::string> label_cfs;
  for (const auto& l : demo.labels) label_cfs.push_back(l.cf);
  std::sort(label_cfs.begin(), label_cfs.end());
  label_cfs.erase(std::unique(label_cfs.begin(), label_cfs.end()), label_cfs.end());
  std::ostringstream o;
  char buf[64];
  auto num = [&](double v) {
    std::snprintf(buf, sizeof buf, "%.4f", v);
    return std::string(buf);
  };
  o << "{\n \"demo\": " << json_string(demo_name) << ",\n";
  o << " \"model_hash\": " << json_string(model.hash) << ",\n";
  o << " \"task\": " << json_string(model.task.name) << ",\n";
  o << " \"csv\": " << json_string(csv_name) << ",\n";
  o << " \"labels\": " << json_string(labels_name) << ",\n";
  o << " \"requested_sequence\": [";
  for (size_t i = 0; i < demo.sequence.size(); ++i)
    o << (i ? ", " : "") << json_string(demo.sequence[i]);
  o << "],\n \"sequence\": [";
  for (size_t i = 0; i < seq.size(); ++i) o << (i ? ",\n  " : "\n  ") << json_string(seq[i]);
  o << (seq.empty() ? "" : "\n ") << "],\n \"segments\": [";
  for (size_t i = 0; i < demo.segments.size(); ++i) {
    const auto& s = demo.segments[i];
    o << (i ? "," : "") << "\n  {\n   \"cf\": " << json_string(s.cf) << ",\n   \"t_start\": "
      << num(s.t_start) << ",\n   \"t_end\": " << num(s.t_end) << "\n  }";
  }
  o << (demo.segments.empty() ? "" : "\n ") << "],\n";
  o << " \"goal\": " << json_string(seq.empty() ? std::string() : seq.back()) << ",\n";
  o << " \"min_run_s\": " << kMinRun << ",\n";
  o << " \"duration_s\": " << num(demo.duration_s) << ",\n";
  o << " \"label_cfs\": [";
  for (size_t i = 0; i < label_cfs.size(); ++i)
    o << (i ? ",\n  " : "\n  ") << json_string(label_cfs[i]);
  o << "\n ],\n \"bias\": [";
  for (int i = 0; i < 6; ++i) {
    std::snprintf(buf, sizeof buf, "%.6f", demo.bias[i]);
    o << (i ? ", " : "") << buf;
  }
  o << "],\n \"format\": \"cfid-truth/1\"\n}\n";
  return o.str();
}

}  // namespace cfid::simulate
