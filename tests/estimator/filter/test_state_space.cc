// The filter's state space against independent expectations: the noise-aware likelihood with
// the Occam factor is a density (it integrates to about 1 over a sphere of wrenches, for narrow
// and wide cones alike), and graph moves land on the new CF's nearest pose (brute force over
// the poses; for the paper's example, the flush goal and the tilted two-vertex CF meet at the
// two-vertex CF's flattest pose), and so do jumps through "no contact".
#include <catch2/catch.hpp>

#include <cmath>
#include <string>
#include <vector>

#include "common/rng.h"
#include "estimator/filter/state_space.h"
#include "estimator/model/model_cache.h"
#include "tests/support/test_paths.h"

using namespace cfid::filter;
using cfid::Rng;

namespace {

cfid::model::Model rect_model() {
  return cfid::model::load_or_build_model(cfid::test::source_dir() + "/config/tasks/rect_corner_2d.yaml",
                             cfid::test::build_dir() + "/cache", nullptr);
}

int cf_index(const cfid::model::Model& m, const std::string& name) {
  for (int c = 0; c < m.n_cf(); ++c)
    if (m.cfs[c].name == name) return c;
  FAIL("no CF " << name);
  return -1;
}

}  // namespace

TEST_CASE("noise-aware likelihood with the Occam factor integrates to about 1") {
  const auto m = rect_model();
  FilterParams p;
  p.gate_width = 1e6;               // no friction gate: the density of the cone model alone
  p.outlier_probability = 1e-300;   // no outlier floor
  p.occam_samples = 20000;
  p.occam_weight = 1;               // the untempered density
  const StateSpace space(m, p);
  Rng rng(7);
  // Scaled wrench coordinates: v = (fx / sigma_f, fy / sigma_f, tz / sigma_t); the likelihood
  // is a density in v. Integrate over the sphere |v| = rho: rho^2 * 4 pi * E[p(rho u)].
  const double sf = p.sigma_force, st = p.sigma_torque;
  for (double rho : {60.0, 300.0}) {
    for (int c = 0; c < m.n_cf(); ++c) {
      const int s = space.first_state(c) + space.n_poses(c) / 2;
      const int n = 200000;
      double sum = 0;
      for (int k = 0; k < n; ++k) {
        double x[3], r2 = 0;
        for (double& xi : x) {
          const double u1 = 1 - rng.uniform(), u2 = rng.uniform();
          xi = std::sqrt(-2 * std::log(u1)) * std::cos(2 * M_PI * u2);
          r2 += xi * xi;
        }
        cfid::Wrench z = cfid::Wrench::Zero();
        const double r = std::sqrt(r2);
        z[0] = rho * x[0] / r * sf;
        z[1] = rho * x[1] / r * sf;
        z[5] = rho * x[2] / r * st;
        Measurement meas;
        space.prepare(z, meas);
        sum += std::exp(space.log_likelihood(s, meas));
      }
      const double integral = rho * rho * 4 * M_PI * sum / n;
      INFO(m.cfs[c].name << " pose " << space.pose_of(s) << " rho " << rho << ": " << integral);
      CHECK(integral > 0.8);
      CHECK(integral < 1.25);
    }
  }
}

TEST_CASE("graph moves land on the new CF's nearest pose") {
  const auto m = rect_model();
  FilterParams p;
  const StateSpace space(m, p);
  const double radius = cfid::model::body_radius(m.task);
  for (int s = 1; s < space.n_states(); ++s) {
    const int c = space.cf_of(s);
    int count = 0;
    const int* nb = space.cf_neighbours(c, count);
    for (int k = 0; k < count; ++k) {
      const int e = space.entry_state(s, k);
      REQUIRE(space.cf_of(e) == nb[k]);
      const auto& from = m.cfs[c].poses[space.pose_of(s)].pose;
      const double d = cfid::model::pose_distance(m.task, radius, from,
                                                  m.cfs[nb[k]].poses[space.pose_of(e)].pose);
      for (int q = 0; q < space.n_poses(nb[k]); ++q)
        CHECK(d <= cfid::model::pose_distance(m.task, radius, from, m.cfs[nb[k]].poses[q].pose) + 1e-12);
    }
  }
  // The flush goal (B's bottom edge on the floor, its left edge on the wall, theta = 0) into
  // the two-vertex CF (v0 on the wall, v1 on the floor, B tilted): the flattest tilt.
  const int goal = cf_index(m, "B.e0/A.e2 + B.e3/A.e3");
  const int two = cf_index(m, "B.v0/A.e3 + B.v1/A.e2");
  int count = 0;
  const int* nb = space.cf_neighbours(goal, count);
  int k = 0;
  while (k < count && nb[k] != two) ++k;
  REQUIRE(k < count);
  const int e = space.entry_state(space.first_state(goal), k);
  double flattest = 10;
  for (const auto& pose : m.cfs[two].poses) flattest = std::min(flattest, std::abs(pose.pose[2]));
  CHECK(std::abs(m.cfs[two].poses[space.pose_of(e)].pose[2]) == Approx(flattest).margin(0.03));

  p.neighbour_pose = NeighbourPose::kUniform;
  const StateSpace uniform(m, p);
  CHECK(uniform.entry_state(1, 0) == -1);
}

TEST_CASE("jumps through no contact land on each CF's nearest pose") {
  const auto m = rect_model();
  FilterParams p;
  const StateSpace space(m, p);
  const double radius = cfid::model::body_radius(m.task);
  for (int s = 1; s < space.n_states(); ++s) {
    const auto& from = m.cfs[space.cf_of(s)].poses[space.pose_of(s)].pose;
    for (int c = 0; c < m.n_cf(); ++c) {
      const int j = space.through_none_state(s, c);
      REQUIRE(space.cf_of(j) == c);
      const double d =
          cfid::model::pose_distance(m.task, radius, from, m.cfs[c].poses[space.pose_of(j)].pose);
      for (int q = 0; q < space.n_poses(c); ++q)
        CHECK(d <= cfid::model::pose_distance(m.task, radius, from, m.cfs[c].poses[q].pose) + 1e-12);
    }
    // Into its own CF: it stays where it is.
    CHECK(space.through_none_state(s, space.cf_of(s)) == s);
  }
  // Graph moves and jumps agree where both go.
  for (int s = 1; s < space.n_states(); ++s) {
    int count = 0;
    const int* nb = space.cf_neighbours(space.cf_of(s), count);
    for (int k = 0; k < count; ++k) CHECK(space.entry_state(s, k) == space.through_none_state(s, nb[k]));
  }
  p.through_none_pose = NeighbourPose::kUniform;
  const StateSpace uniform(m, p);
  CHECK(uniform.through_none_state(1, 0) == -1);
  CHECK(uniform.entry_state(1, 0) == space.entry_state(1, 0));  // graph moves unchanged
}

TEST_CASE("contact onset: one contact first") {
  const auto m = rect_model();
  FilterParams p;
  p.onset_multi_contact = 0.01;
  const StateSpace space(m, p);
  // The weights by counting principal contacts in the CFs' names, not the model's lists.
  std::vector<double> expected(m.n_cf());
  double total = 0;
  for (int c = 0; c < m.n_cf(); ++c) {
    int k = 1;
    for (size_t at = m.cfs[c].name.find(" + "); at != std::string::npos;
         at = m.cfs[c].name.find(" + ", at + 1))
      ++k;
    expected[c] = std::pow(0.01, k - 1);
    total += expected[c];
  }
  double sum = 0;
  for (int c = 0; c < m.n_cf(); ++c) {
    INFO(m.cfs[c].name);
    CHECK(space.onset_probability(c) == Approx(expected[c] / total).epsilon(1e-12));
    sum += space.onset_probability(c);
  }
  CHECK(sum == Approx(1.0).epsilon(1e-12));
  // 1: every CF the same.
  p.onset_multi_contact = 1;
  const StateSpace uniform(m, p);
  for (int c = 0; c < m.n_cf(); ++c) CHECK(uniform.onset_probability(c) == Approx(1.0 / m.n_cf()));
}

TEST_CASE("grip uncertainty: analytic equivalents") {
  const auto m = rect_model();
  // Rotation: dtheta x f and dtheta x tau add grip_sigma_rotation^2 |z_s|^2 per axis, as the
  // relative error does: relative error 0.03 with a 0.04 rad grip is relative error 0.05.
  FilterParams rot, rel;
  rot.relative_error = 0.03;
  rot.grip_sigma_rotation = 0.04;
  rel.relative_error = 0.05;
  // Position: dp x f is torque noise of grip_sigma_position * grip_force at the typical force:
  // a 2 mm grip at 10 N is a sensor of torque noise hypot(0.002, 0.02) N m.
  FilterParams pos, wide;
  pos.grip_sigma_position = 0.002;
  pos.grip_force = 10;
  wide.sigma_torque = std::hypot(pos.sigma_torque, 0.02);
  FilterParams known = rot;  // the same relative error, the grip known
  known.grip_sigma_rotation = 0;
  const StateSpace s_rot(m, rot), s_rel(m, rel), s_pos(m, pos), s_wide(m, wide), s_known(m, known);
  Rng rng(3);
  int known_differs = 0;
  for (int k = 0; k < 300; ++k) {
    cfid::Wrench z = cfid::Wrench::Zero();
    z[0] = 30 * (rng.uniform() - 0.5);
    z[1] = 30 * (rng.uniform() - 0.5);
    z[5] = 0.6 * (rng.uniform() - 0.5);
    Measurement a, b, c, d, e;
    s_rot.prepare(z, a);
    s_rel.prepare(z, b);
    s_pos.prepare(z, c);
    s_wide.prepare(z, d);
    s_known.prepare(z, e);
    for (int s = 1; s < s_rot.n_states(); s += 7) {
      const double la = s_rot.log_likelihood(s, a);
      REQUIRE(la == Approx(s_rel.log_likelihood(s, b)).epsilon(1e-9).margin(1e-9));
      REQUIRE(s_pos.log_likelihood(s, c) == Approx(s_wide.log_likelihood(s, d)).epsilon(1e-12));
      known_differs += s_known.log_likelihood(s, e) != la;  // the grip's term is not a no-op
    }
  }
  CHECK(known_differs > 1000);
}

TEST_CASE("grip uncertainty keeps a grip-displaced wrench explained") {
  // A wrench of B.v0/A.e2 (one vertex on one edge: a cone of rank 2 in (fx, fy, tz)),
  // reported with the grip 2 cm off along x: its torque is off by 2 cm x fy, 50 torque sigmas
  // at 5 N. A model that knows the grip is uncertain to 2 cm loses little on it; one that
  // believes the grip loses much.
  const auto m = rect_model();
  const int c = cf_index(m, "B.v0/A.e2");
  FilterParams known, uncertain;
  uncertain.grip_sigma_position = 0.02;
  const StateSpace s_known(m, known), s_unc(m, uncertain);
  const int s = s_known.first_state(c) + s_known.n_poses(c) / 2;
  const auto& g = m.cfs[c].poses[s_known.pose_of(s)].cone.generators;  // 3 x k: fx, fy, tz
  Eigen::Vector3d w = g.rowwise().sum();
  w *= 5.0 / w.head<2>().norm();
  cfid::Wrench z = cfid::Wrench::Zero(), z_off;
  z[0] = w[0], z[1] = w[1], z[5] = w[2];
  // Grip 2 cm off along x: tau' = tau + p x f, p = (0.02, 0, 0).
  z_off = z;
  z_off[5] += 0.02 * z[1];
  Measurement a, b, a_off, b_off;
  s_known.prepare(z, a);
  s_known.prepare(z_off, a_off);
  s_unc.prepare(z, b);
  s_unc.prepare(z_off, b_off);
  const double loss_known = s_known.log_likelihood(s, a) - s_known.log_likelihood(s, a_off);
  const double loss_unc = s_unc.log_likelihood(s, b) - s_unc.log_likelihood(s, b_off);
  INFO("loss of the displaced wrench: grip known " << loss_known << " nats, uncertain " << loss_unc);
  CHECK(loss_known > 10);
  CHECK(loss_unc < 2);
}
