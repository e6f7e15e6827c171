// cfid-bench-similarity: facet counts of typical 3D pose cones and the cost of the whole
// similarity (gamma_f, gamma, gamma_iou) for a 3D model of ~30 CFs, on one core.
//
// The CFs are synthetic but shaped like a box pushed into a three-face corner: principal
// contacts vertex/face (1 point, normal tilting with 2 rotational DoF), edge/face (2 points,
// turning about the edge) and face/face (4 corners, constant normal in B's frame) against a
// floor and two walls, 24 pose samples each, graph edges by the subset rule.
//
//   cfid-bench-similarity [--sides N] [--hull-sides N] [--samples N] [--cfs N] [--reps N]
//                         [--exact 1]
#include <Eigen/Geometry>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "estimator/model/cone_facets.h"
#include "estimator/model/similarity.h"
#include "estimator/model/wrench_space.h"

using namespace cfid::model;

namespace {

const Eigen::Vector3d kHalf(0.04, 0.03, 0.02);

struct Principal {
  int wall;  // 0 floor (+z), 1 wall (+x), 2 wall (+y)
  int kind;  // 0 vertex/face, 1 edge/face, 2 face/face
};

// B's points touching `wall` for a kind, in B's frame (B sits near the corner in its home pose).
std::vector<Eigen::Vector3d> touching_points(const Principal& p) {
  const int axis = p.wall == 0 ? 2 : (p.wall == 1 ? 0 : 1);
  const int u = (axis + 1) % 3, v = (axis + 2) % 3;
  std::vector<Eigen::Vector3d> pts;
  auto corner = [&](double su, double sv) {
    Eigen::Vector3d c;
    c(axis) = -kHalf(axis);
    c(u) = su * kHalf(u);
    c(v) = sv * kHalf(v);
    return c;
  };
  if (p.kind == 0) pts = {corner(-1, -1)};
  if (p.kind == 1) pts = {corner(-1, -1), corner(1, -1)};
  if (p.kind == 2) pts = {corner(-1, -1), corner(1, -1), corner(1, 1), corner(-1, 1)};
  return pts;
}

Eigen::Vector3d wall_normal(int wall) {
  return wall == 0 ? Eigen::Vector3d::UnitZ()
                   : (wall == 1 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY());
}

ContactFormation make_cf(const std::vector<Principal>& contacts, int poses, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  ContactFormation cf;
  for (const auto& c : contacts) {
    const char* kinds[] = {"v", "e", "f"};
    cf.contacts.push_back("B." + std::string(kinds[c.kind]) + "/A.f" + std::to_string(c.wall));
  }
  std::sort(cf.contacts.begin(), cf.contacts.end());
  for (const auto& s : cf.contacts) cf.name += (cf.name.empty() ? "" : " + ") + s;
  // Rotational freedom shrinks with the contacts: the most constrained contact decides.
  int max_kind = 0;
  for (const auto& c : contacts) max_kind = std::max(max_kind, c.kind);
  const double freedom = contacts.size() == 1 ? 0.35 : 0.15;
  for (int k = 0; k < poses; ++k) {
    PoseSample s;
    const Eigen::Matrix3d R = (Eigen::AngleAxisd(freedom * u(rng), Eigen::Vector3d::UnitX()) *
                               Eigen::AngleAxisd(freedom * u(rng), Eigen::Vector3d::UnitY()))
                                  .toRotationMatrix();
    for (size_t i = 0; i < contacts.size(); ++i) {
      const Principal& c = contacts[i];
      Eigen::Vector3d n = wall_normal(c.wall);
      if (c.kind == 0 && max_kind == 0) n = R.transpose() * n;                  // tilts freely
      if (c.kind == 1) {                                                        // turns about edge
        const int axis = c.wall == 0 ? 2 : (c.wall == 1 ? 0 : 1);
        const Eigen::Vector3d edge_dir = Eigen::Vector3d::Unit((axis + 1) % 3);
        n = Eigen::AngleAxisd(freedom * (u(rng) + 1) / 2, edge_dir) * n;
      }
      for (const auto& p : touching_points(c)) {
        ContactPoint cp;
        cp.point = p;
        cp.normal = n.normalized();
        cp.principal = static_cast<int>(i);
        s.contacts.push_back(cp);
      }
    }
    cf.poses.push_back(s);
  }
  return cf;
}

std::vector<ContactFormation> corner_model(int poses, int max_cfs) {
  std::mt19937 rng(42);
  std::vector<std::vector<Principal>> sets;
  for (int w = 0; w < 3; ++w)
    for (int k = 0; k < 3; ++k) sets.push_back({{w, k}});
  for (int w1 = 0; w1 < 3; ++w1)
    for (int w2 = w1 + 1; w2 < 3; ++w2)
      for (int k1 = 0; k1 < 3; ++k1)
        for (int k2 = 0; k2 < 3; ++k2)
          if (k1 + k2 >= 2) sets.push_back({{w1, k1}, {w2, k2}});
  sets.push_back({{0, 2}, {1, 2}, {2, 2}});
  sets.push_back({{0, 2}, {1, 1}, {2, 1}});
  sets.push_back({{0, 2}, {1, 2}, {2, 1}});
  if (static_cast<int>(sets.size()) > max_cfs) sets.resize(static_cast<size_t>(max_cfs));
  std::vector<ContactFormation> cfs;
  for (const auto& s : sets) cfs.push_back(make_cf(s, poses, rng));
  auto subset = [](const std::vector<std::string>& a, const std::vector<std::string>& b) {
    return a.size() < b.size() && std::includes(b.begin(), b.end(), a.begin(), a.end());
  };
  for (size_t i = 0; i < cfs.size(); ++i)
    for (size_t j = 0; j < cfs.size(); ++j)
      if (i != j && (subset(cfs[i].contacts, cfs[j].contacts) ||
                     subset(cfs[j].contacts, cfs[i].contacts)))
        cfs[i].neighbours.push_back(static_cast<int>(j));
  return cfs;
}

double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

int arg_int(int argc, char** argv, const char* name, int fallback) {
  for (int i = 1; i + 1 < argc; ++i)
    if (std::strcmp(argv[i], name) == 0) return std::atoi(argv[i + 1]);
  return fallback;
}

}  // namespace

int main(int argc, char** argv) {
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  const int sides = arg_int(argc, argv, "--sides", 60);
  const int max_cfs = arg_int(argc, argv, "--cfs", 40);
  const bool exact = arg_int(argc, argv, "--exact", 0) != 0;  // exact facets take ~1 min
  Task task;
  task.dim = 3;
  task.friction = 0.3;
  task.cone_sides = sides;
  task.contact_uncertainty = Eigen::Vector3d(0.002, 0.002, 0.002);
  const std::vector<ContactFormation> cfs = corner_model(24, max_cfs);

  // Facet counts of one pose cone per contact kind, exact and circumscribed.
  std::printf("pose-cone facet counts (n_fc = %d, mu = %.2f):\n", sides, task.friction);
  std::printf("  %-34s %8s %8s %8s %8s %10s\n", "CF", "exact", "fs=8", "fs=6", "fs=4", "exact ms");
  const std::vector<std::vector<Principal>> typical = {
      {{0, 0}}, {{0, 1}}, {{0, 2}}, {{0, 2}, {1, 2}}, {{0, 2}, {1, 2}, {2, 2}}, {{0, 1}, {1, 0}}};
  std::mt19937 rng(1);
  for (const auto& t : typical) {
    const ContactFormation cf = make_cf(t, 1, rng);
    std::printf("  %-34s", cf.name.c_str());
    double exact_ms = 0;
    for (int fs : {0, 8, 6, 4}) {
      if (fs == 0 && !exact) {
        std::printf(" %8s", "-");
        continue;
      }
      WrenchSpaceParams p;
      p.facet_cone_sides = fs;
      const double t0 = now();
      const WrenchCone c = pose_wrench_cone(cf.poses[0].contacts, task, p);
      if (fs == 0) exact_ms = 1e3 * (now() - t0);
      std::printf(" %8d", static_cast<int>(c.facets.rows()));
    }
    std::printf(" %10.1f\n", exact_ms);
  }

  // Resulting cones: generator and facet counts, Omega ratios.
  double t0 = now();
  int max_gen = 0, max_fac = 0;
  double ratio_min = 1e9, ratio_max = 0;
  double slowest = 0;
  std::string slowest_name;
  for (const auto& cf : cfs) {
    const double tc = now();
    const ResultingCone rc = resulting_cone(cf, task);
    if (now() - tc > slowest) {
      slowest = now() - tc;
      slowest_name = cf.name;
    }
    max_gen = std::max(max_gen, static_cast<int>(rc.cone.generators.cols()));
    max_fac = std::max(max_fac, static_cast<int>(rc.cone.facets.rows()));
    ratio_min = std::min(ratio_min, rc.omega_ratio);
    ratio_max = std::max(ratio_max, rc.omega_ratio);
  }
  std::printf("resulting cones of %zu CFs: %.2f s, max %d generators, max %d facets, "
              "omega ratio %.3f..%.3f\n",
              cfs.size(), now() - t0, max_gen, max_fac, ratio_min, ratio_max);
  std::printf("  slowest %.2f s: %s\n", slowest, slowest_name.c_str());

  SimilarityParams params;
  params.hull_cone_sides = arg_int(argc, argv, "--hull-sides", params.hull_cone_sides);
  params.intersection_samples = arg_int(argc, argv, "--samples", params.intersection_samples);
  const int reps = arg_int(argc, argv, "--reps", 1);
  std::vector<double> times;
  SimilarityReport report;
  Similarity sim;
  for (int r = 0; r < reps; ++r) {
    t0 = now();
    sim = compute_similarity(cfs, task, params, &report);
    times.push_back(now() - t0);
  }
  std::sort(times.begin(), times.end());
  int max_pts = 0, max_hf = 0;
  for (size_t i = 0; i < cfs.size(); ++i) {
    max_pts = std::max(max_pts, report.hull_points[i]);
    max_hf = std::max(max_hf, report.hull_facets[i]);
  }
  std::printf("similarity: %zu CFs, %d neighbour pairs, hull_cone_sides %d, samples %d\n",
              cfs.size(), report.pairs, params.hull_cone_sides, params.intersection_samples);
  std::printf("  median %.2f s (of %d): gamma_f %.2f s, hulls %.2f s, pairs %.2f s\n",
              times[times.size() / 2], reps, report.seconds_force, report.seconds_hulls,
              report.seconds_pairs);
  std::printf("  hull points max %d, hull facets max %d, degenerate %d, fallback pairs %d\n",
              max_pts, max_hf, report.degenerate_hulls, report.fallback_pairs);
  double asym = 0;
  for (int i = 0; i < sim.gamma.rows(); ++i)
    for (int j = 0; j < sim.gamma.cols(); ++j)
      asym = std::max(asym, std::fabs(sim.gamma(i, j) - sim.gamma(j, i)));
  std::printf("  max |gamma(j,i) - gamma(i,j)| = %.3f\n", asym);
  return 0;
}
