// The motion witness (pose_witness.h) against the geometry it models: A's pose recovered from
// T_B = T_A P_s, scores that fall with the misfit as a Gaussian's do, one floor for every
// state, rotation-only scoring blind to position; and the exact filter unchanged, to the
// last bit, without motion or with the witness off.
#include <catch2/catch.hpp>

#include <cmath>

#include "common/errors.h"
#include "estimator/filter/exact_filter.h"
#include "estimator/filter/particle_filter.h"
#include "estimator/filter/pose_witness.h"
#include "estimator/offline/identify.h"
#include "estimator/simulate/motion.h"
#include "estimator/simulate/simulate.h"
#include "tests/support/bundled_models.h"

using namespace cfid;
using namespace cfid::filter;

namespace {

const model::Model& rect_model() { return test::bundled_model("rect_corner_2d.yaml"); }

// B's pose in a base frame where A stands at (0.3, -0.2, 0.1), turned by 0.7 rad about z.
MotionSample pose_in_base(const model::Pose& p, double extra_yaw = 0, double extra_x = 0) {
  const Eigen::Matrix3d ra = Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d a(0.3, -0.2, 0.1);
  MotionSample s;
  s.p = a + ra * Eigen::Vector3d(p[0], p[1], 0) + Eigen::Vector3d(extra_x, 0, 0);
  s.q = Eigen::Quaterniond(ra * Eigen::AngleAxisd(p[2] + extra_yaw, Eigen::Vector3d::UnitZ()));
  return s;
}

int some_state(const model::Model& m, int cf, int pose) {
  int s = 1;
  for (int c = 0; c < cf; ++c) s += static_cast<int>(m.cfs[c].poses.size());
  return s + pose;
}

}  // namespace

TEST_CASE("the witness anchors A's pose at T_B P_s^-1") {
  const model::Model& m = rect_model();
  FilterParams p;
  PoseWitness w(m, p);
  REQUIRE(w.enabled());
  const int cf = 0, pose = 5;
  const int s = some_state(m, cf, pose);
  PoseMeasurement z;
  w.prepare(pose_in_base(m.cfs[cf].poses[pose].pose), nullptr, z);
  AnchorBelief prior, post;
  CHECK(w.update(s, z, prior, post) == 0.0);  // nothing known: every state scores the same
  REQUIRE(post.known);
  CHECK(post.a[0] == Approx(0.3).margin(1e-12));
  CHECK(post.a[1] == Approx(-0.2).margin(1e-12));
  CHECK(post.a[2] == Approx(0.1).margin(1e-12));
  CHECK(std::atan2(post.r[3], post.r[0]) == Approx(0.7).margin(1e-12));
}

TEST_CASE("a measurement scores as a Gaussian in its misfit, down to one floor for all states") {
  const model::Model& m = rect_model();
  FilterParams p;
  p.motion_witness = MotionWitness::kRotation;
  PoseWitness w(m, p);
  const int cf = 0, pose = 5;
  const int s = some_state(m, cf, pose);
  const model::Pose& ps = m.cfs[cf].poses[pose].pose;
  PoseMeasurement z0, z;
  w.prepare(pose_in_base(ps), nullptr, z0);
  AnchorBelief prior, anchored;
  w.update(s, z0, prior, anchored);
  auto score = [&](int state, double yaw, double x) {
    w.prepare(pose_in_base(ps, yaw, x), &z0, z);
    AnchorBelief post;
    return w.update(state, z, anchored, post);
  };
  const double still = score(s, 0, 0);
  // Rotation only: a still B and one moved 1 cm score the same.
  CHECK(score(s, 0, 0.01) == Approx(still).margin(1e-9));
  // The yaw misfit's variance is the anchor's plus the measurement's: 2 sigma^2 (B did not
  // move, so no spread enters). A misfit of 1 sigma costs a quarter nat.
  const double sigma = p.motion_rotation_sigma;
  CHECK(still - score(s, sigma, 0) == Approx(0.25).epsilon(1e-3));
  CHECK(still - score(s, 2 * sigma, 0) == Approx(1.0).epsilon(1e-3));
  // Far off: the floor, the same for another state (a CF with another spacing of samples).
  const int other = some_state(m, 6, 0);
  AnchorBelief other_anchor;
  PoseMeasurement zo;
  w.prepare(pose_in_base(m.cfs[6].poses[0].pose), nullptr, zo);
  w.update(other, zo, prior, other_anchor);
  w.prepare(pose_in_base(m.cfs[6].poses[0].pose, 1.0, 0), &zo, z);
  AnchorBelief post;
  const double far_other = w.update(other, z, other_anchor, post);
  CHECK(score(s, 1.0, 0) == Approx(far_other).epsilon(1e-9));
  CHECK(far_other < still - 10);
}

TEST_CASE("the pose witness sees position: a slide off the anchored pose costs") {
  const model::Model& m = rect_model();
  FilterParams p;
  p.motion_witness = MotionWitness::kPose;
  PoseWitness w(m, p);
  const int cf = 6, pose = 0;  // the goal: one pose, nothing to slide along
  const int s = some_state(m, cf, pose);
  const model::Pose& ps = m.cfs[cf].poses[pose].pose;
  PoseMeasurement z0, z;
  w.prepare(pose_in_base(ps), nullptr, z0);
  AnchorBelief prior, anchored, post;
  w.update(s, z0, prior, anchored);
  w.prepare(pose_in_base(ps), &z0, z);
  const double still = w.update(s, z, anchored, post);
  w.prepare(pose_in_base(ps, 0, 0.001), &z0, z);
  const double slid = w.update(s, z, anchored, post);
  // 1 mm at sigma 0.5 mm, variance 2 sigma^2 (moved share of a spread of 0): chi2 = 2.
  CHECK(still - slid == Approx(1.0).epsilon(0.01));
}

TEST_CASE("without motion, or with the witness off, the exact filter is unchanged to the bit") {
  const model::Model& m = rect_model();
  simulate::SimParams sp;
  sp.seed = 21;
  const auto demo = simulate::simulate(m, simulate::random_walk(m, sp, 21), sp);
  simulate::MotionParams mp;
  const auto motion = simulate::simulate_motion(m, demo, mp);
  FilterParams on;
  on.engine = Engine::kExact;
  FilterParams off = on;
  off.motion_witness = MotionWitness::kOff;
  ExactFilter a(m, on), b(m, off), c(m, off), d(m, on);
  const auto ta = offline::run_filter(a, demo.samples);
  const auto tb = offline::run_filter(b, demo.samples);
  const auto tc = offline::run_filter(c, demo.samples, &motion);
  const auto td = offline::run_filter(d, demo.samples, &motion);
  REQUIRE(ta.p.size() == tb.p.size());
  CHECK(ta.p == tb.p);
  CHECK(ta.p == tc.p);
  CHECK(ta.p_none == tc.p_none);
  // And the motion does reach the filter when the witness is on.
  CHECK(td.p != ta.p);
}

TEST_CASE("the particle engine takes the motion, and without it is unchanged to the bit") {
  const model::Model& m = rect_model();
  simulate::SimParams sp;
  sp.seed = 22;
  const auto demo = simulate::simulate(m, simulate::random_walk(m, sp, 22), sp);
  simulate::MotionParams mp;
  const auto motion = simulate::simulate_motion(m, demo, mp);
  FilterParams on;
  on.engine = Engine::kParticle;
  on.particles = 2000;
  FilterParams off = on;
  off.motion_witness = MotionWitness::kOff;
  ParticleFilter a(m, on), b(m, off), c(m, on);
  const auto ta = offline::run_filter(a, demo.samples);
  const auto tb = offline::run_filter(b, demo.samples);
  const auto tc = offline::run_filter(c, demo.samples, &motion);
  CHECK(ta.p == tb.p);
  CHECK(tc.p != ta.p);
  // With the motion the particles track the same belief as the exact engine with it, to
  // within the Monte Carlo error of 2000 particles (mean total variation over the samples).
  FilterParams exact = on;
  exact.engine = Engine::kExact;
  ExactFilter e(m, exact);
  const auto te = offline::run_filter(e, demo.samples, &motion);
  REQUIRE(te.p.size() == tc.p.size());
  double tv = 0;
  const size_t n = te.t.size();
  for (size_t k = 0; k < n; ++k) {
    double d = std::abs(te.p_none[k] - tc.p_none[k]);
    for (int c2 = 0; c2 < te.n_cf; ++c2) d += std::abs(te.belief(k)[c2] - tc.belief(k)[c2]);
    tv += 0.5 * d;
  }
  CHECK(tv / static_cast<double>(n) < 0.05);
}
