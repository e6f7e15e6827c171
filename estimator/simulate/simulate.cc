#include "estimator/simulate/simulate.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>

#include "estimator/model/pose.h"
#include "estimator/simulate/sim_rng.h"
#include "estimator/simulate/walker.h"

namespace cfid::simulate {
namespace {

using Eigen::VectorXd;
using model::Model;

// The CF runs between "none" steps, as CF indices (empty runs dropped).
std::vector<std::vector<int>> contact_runs(const Model& model, const std::vector<std::string>& sequence) {
  std::vector<std::vector<int>> runs(1);
  for (const auto& name : sequence) {
    if (name == "none") {
      if (!runs.back().empty()) runs.emplace_back();
    } else {
      runs.back().push_back(model.find_cf(name));
    }
  }
  if (runs.back().empty()) runs.pop_back();
  return runs;
}

// The periods of contact between gaps, each visit's pose walk included; `duration` is the
// demonstration's length. The draws come in the order the layout needs them.
std::vector<Period> lay_out_periods(const Model& model, const std::vector<std::string>& sequence,
                                    const SimParams& params, SimRng& rng, Walker& walker,
                                    double& duration) {
  std::vector<Period> periods;
  double t = rng.uniform_in(params.start_gap_s);
  const double smallest_gap = params.gap_s.lo;
  const std::vector<std::vector<int>> runs = contact_runs(model, sequence);
  // A leading "none" lengthens the start gap.
  if (sequence.front() == "none") t += rng.uniform_in(params.gap_s);
  const model::Pose* previous_pose = nullptr;
  for (size_t r = 0; r < runs.size(); ++r) {
    Period period;
    period.t_begin = t;
    period.phase = rng.uniform_in(0, 2 * M_PI);
    const auto& run = runs[r];
    double cursor = t + params.ramp_s;
    for (size_t k = 0; k < run.size(); ++k) {
      Visit v;
      v.cf = run[k];
      v.level = rng.uniform_in(params.force);
      v.t_begin = k == 0 ? t : period.blend_begin.back();
      cursor += rng.uniform_in(params.dwell_s);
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
    t = cursor + (r + 1 < runs.size() ? std::max(smallest_gap, rng.uniform_in(params.gap_s))
                                      : rng.uniform_in(params.end_gap_s));
  }
  if (sequence.back() == "none") t += rng.uniform_in(params.gap_s);
  duration = t;
  return periods;
}

// Sample i of the demonstration inside period p: the noise-free contact wrench, its CF (and
// the CF blended with), its pose (and the pose blended to), and its label.
void draw_contact(const Model& model, const Period& p, const SimParams& params, long i, double ti,
                  SimulatedDemo& demo) {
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
  if (!(force > 0 && un > 1e-12)) return;
  const VectorXd w = (force / un) * u;
  Wrench& c = demo.clean[i];
  if (model.wrench_dim() == 3) {
    c[0] = w[0], c[1] = w[1], c[5] = w[2];
  } else {
    c = w;
  }
  demo.cf_index[i] = label_cf;
  demo.cf_blend[i] = other_cf;
  demo.pose_index[i] = pose;
  demo.pose_blend[i] = pose_to;
  if (force >= model.task.force_threshold) demo.labels[i].cf = model.cfs[label_cf].name;
}

// The label runs (in contact) of the demonstration.
std::vector<Segment> label_segments(const std::vector<LabelSample>& labels) {
  std::vector<Segment> segments;
  for (size_t i = 0; i < labels.size(); ++i) {
    const std::string& cf = labels[i].cf;
    if (cf == "none") continue;
    if (i > 0 && labels[i - 1].cf == cf) {
      segments.back().t_end = labels[i].t;
    } else {
      segments.push_back({cf, labels[i].t, labels[i].t});
    }
  }
  return segments;
}

}  // namespace

SimulatedDemo simulate(const Model& model, const std::vector<std::string>& sequence,
                       const SimParams& params) {
  validate(params);
  check_sequence(model, sequence);
  SimRng rng(params.seed);
  Walker walker(model, params, rng);
  double duration = 0;
  const std::vector<Period> periods = lay_out_periods(model, sequence, params, rng, walker, duration);

  SimulatedDemo demo;
  demo.sequence = sequence;
  for (int i = 0; i < 3; ++i) {
    demo.bias[i] = rng.uniform_in(-params.force_bias_max, params.force_bias_max);
    demo.bias[3 + i] = rng.uniform_in(-params.torque_bias_max, params.torque_bias_max);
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
    if (pi < periods.size() && periods[pi].t_begin < ti) draw_contact(model, periods[pi], params, i, ti, demo);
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
  demo.segments = label_segments(demo.labels);
  return demo;
}

}  // namespace cfid::simulate
