#include "estimator/simulate/walker.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <map>

#include "common/demand.h"

namespace cfid::simulate {

using Eigen::VectorXd;
using model::ContactFormation;
using model::Model;
using model::PoseSample;

double smoothstep(double s) {
  s = std::clamp(s, 0.0, 1.0);
  return s * s * (3 - 2 * s);
}

// Force part of a model-layout wrench: (fx, fy) in dim 2, (fx, fy, fz) in dim 3.
double force_norm(const VectorXd& w) { return w.head(w.size() == 3 ? 2 : 3).norm(); }

namespace {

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
                        const SimParams& params, SimRng& rng) {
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
    for (int j : cols) part += std::pow(rng.uniform_positive(), params.generator_skew) * g.col(j);
    const double n = force_norm(part);
    if (n < 1e-12) continue;
    const double share = params.load_share_min + (1 - params.load_share_min) * rng.uniform_positive();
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

}  // namespace

const std::vector<int>& Walker::attribution(int cf, int pose) {
  auto& per_cf = attribution_[cf];
  if (per_cf.empty()) per_cf.resize(model_.cfs[cf].poses.size());
  auto& a = per_cf[pose];
  if (a.empty()) a = attribute_columns(model_.cfs[cf].poses[pose], model_);
  return a;
}

void Walker::walk(Visit& visit, const model::Pose* previous, int next_cf, double t_switch) {
  const ContactFormation& cf = model_.cfs[visit.cf];
  const int n = static_cast<int>(cf.poses.size());
  int pose = rng_.pick(n);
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
    const double next_t = t + params_.pose_blend_s + rng_.uniform_in(params_.pose_hold_s);
    if (approach && next_t >= t_approach) break;
    t = next_t;
    const auto& nb = cf.poses[pose].neighbours;
    if (!nb.empty()) pose = nb[rng_.pick(static_cast<int>(nb.size()))];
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

// The pose of `cf` nearest any pose of `next`.
int Walker::meeting_pose(int cf, int next) const {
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
std::vector<int> Walker::path_to(int cf, int from, int to) const {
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

}  // namespace cfid::simulate
