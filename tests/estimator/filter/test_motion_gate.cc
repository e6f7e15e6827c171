// The system model's motion gate and landing distance (filter_params.h), on the bundled
// rect_corner_2d model: the gate against the exact distance to the motion cone by
// non-negative least squares (a second method), its bounds, and the landing acceptance against
// the pose distance it is defined by.
#include <catch2/catch.hpp>

#include <cmath>

#include "estimator/filter/filter_params.h"
#include "estimator/model/model_cache.h"
#include "common/rng.h"
#include "estimator/filter/state_space.h"
#include "estimator/model/cone_facets.h"
#include "estimator/model/pose.h"
#include "estimator/model/motion_cone.h"
#include "tests/support/bundled_models.h"

using namespace cfid;
using namespace cfid::filter;

namespace {

const model::Model& rect_model() { return test::bundled_model("rect_corner_2d.yaml"); }

FilterParams gated_params() {
  FilterParams p;
  p.motion_gate = MotionGate::kOn;
  p.landing_distance = 0.002;
  return p;
}

// The exact distance of the scaled wrench m.v from the move's motion cone, by NNLS.
double nnls_distance(const model::Model& m, const StateSpace& space, int s, int target,
                     const Measurement& meas, const FilterParams& p) {
  const auto& from = m.cfs[space.cf_of(s)].poses[space.pose_of(s)];
  const auto& to = m.cfs[space.cf_of(target)].poses[space.pose_of(target)];
  const model::Displacement d = model::displacement_between(from.pose, to.pose, m.task.dim);
  Eigen::MatrixXd g = Eigen::MatrixXd::Zero(
      3, static_cast<Eigen::Index>(from.contacts.size()) *
             model::motion_edges(m.task, StateSpace::kMotionConeSides));
  const int count = model::motion_generators(from.contacts, m.task, d, StateSpace::kMotionThreshold,
                                             StateSpace::kMotionConeSides, g);
  Eigen::VectorXd v(3);
  for (int i = 0; i < 3; ++i) v[i] = meas.v[i];
  if (count == 0) return v.norm();
  const double sigma_t = sensor_torque_sigma(p);
  model::WrenchCone cone;
  cone.generators = g.leftCols(count);
  cone.generators.row(0) /= p.sigma_force;
  cone.generators.row(1) /= p.sigma_force;
  cone.generators.row(2) /= sigma_t;
  return model::cone_distance(cone, v);
}

}  // namespace

TEST_CASE("the motion gate: 1 inside the motion cone, the NNLS distance's bound outside") {
  const model::Model& m = rect_model();
  const FilterParams p = gated_params();
  const StateSpace space(m, p);
  REQUIRE(space.gated());
  Rng rng(3);
  int checked = 0, inside = 0;
  for (int s = 1; s < space.n_states(); s += 7) {
    int count = 0;
    const int* nb = space.pose_neighbours(s, count);
    for (int k = 0; k < count; ++k) {
      for (int trial = 0; trial < 4; ++trial) {
        // A wrench near the state's own cone: a random contact force mix of its pose.
        Wrench z = Wrench::Zero();
        const auto& cone = m.cfs[space.cf_of(s)].poses[space.pose_of(s)].cone;
        for (int j = 0; j < cone.generators.cols(); ++j) {
          const double a = 5 * rng.uniform();
          z[0] += a * cone.generators(0, j);
          z[1] += a * cone.generators(1, j);
          z[5] += a * cone.generators(2, j);
        }
        z[0] += 0.3 * (rng.uniform() - 0.5);
        z[5] += 0.01 * (rng.uniform() - 0.5);
        Measurement meas;
        space.prepare(z, meas);
        const double g = space.gate(s, k, meas);
        const double d = nnls_distance(m, space, s, nb[k], meas, p);
        const double g_exact = std::exp(-0.5 * d * d / meas.sigma2);
        INFO("state " << s << " move " << k << " d " << d);
        CHECK(g >= 0);
        CHECK(g <= 1);
        // The facet form's distance is a lower bound of the true one: the gate never closes
        // more than the exact distance says (up to the float facet tables' rounding).
        CHECK(g >= g_exact * (1 - 1e-3) - 1e-9);
        if (d < 1e-9) {
          CHECK(g == Approx(1.0));
          ++inside;
        }
        ++checked;
      }
    }
  }
  CHECK(checked > 100);
  CHECK(inside > 0);
}

TEST_CASE("the gate's floor, and an ungated space") {
  const model::Model& m = rect_model();
  FilterParams p = gated_params();
  p.motion_gate_floor = 0.25;
  const StateSpace gated(m, p);
  Measurement meas;
  Wrench z = Wrench::Zero();
  z[0] = 40;  // far from every motion cone of a floor contact
  gated.prepare(z, meas);
  for (int s = 1; s < gated.n_states(); s += 11) {
    int count = 0;
    gated.pose_neighbours(s, count);
    for (int k = 0; k < count; ++k) CHECK(gated.gate(s, k, meas) >= 0.25 - 1e-12);
  }
  p.motion_gate = MotionGate::kOff;
  const StateSpace plain(m, p);
  CHECK_FALSE(plain.gated());
  CHECK(plain.gate(1, 0, meas) == 1.0);
}

TEST_CASE("landing acceptance is the Gaussian of the landing's pose distance") {
  const model::Model& m = rect_model();
  const FilterParams p = gated_params();
  const StateSpace space(m, p);
  const double radius = model::body_radius(m.task);
  for (int s = 1; s < space.n_states(); s += 5) {
    CHECK(space.landing_accept(s, space.cf_of(s)) == Approx(1.0));
    for (int c = 0; c < space.n_cf(); ++c) {
      const int t = space.through_none_state(s, c);
      const double d = model::pose_distance(m.task, radius,
                                            m.cfs[space.cf_of(s)].poses[space.pose_of(s)].pose,
                                            m.cfs[c].poses[space.pose_of(t)].pose);
      CHECK(space.landing_accept(s, c) == Approx(std::exp(-0.5 * std::pow(d / 0.002, 2))).margin(1e-6));
    }
  }
  FilterParams off = p;
  off.landing_distance = 0;
  const StateSpace plain(m, off);
  CHECK(plain.landing_accept(1, 3) == 1.0);
}
