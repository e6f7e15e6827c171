// The guard API (plan/guard.h) against independent cases: a friction cone written down by
// hand, the exact distance by non-negative least squares on the cones' generators, the same
// plan's guards inline and from the model, bad input, and no allocation per check.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

#include "common/errors.h"
#include "common/rng.h"
#include "estimator/model/cone_facets.h"
#include "plan/guard.h"
#include "plan/plan_file.h"
#include "planner_export/make_plan.h"
#include "tests/support/alloc_interposer.h"
#include "tests/support/bundled_models.h"
#include "tests/support/small_models.h"

using namespace cfid::plan;
using cfid::decode::DecodedStep;

namespace {

// A point contact at B's origin pushed by a floor (normal +y), friction mu, in (fx, fy, tz):
// the forces with |fx| <= mu fy and no torque. By hand: the two facets are the planes
// fx = +-mu fy, outward normals (+-1, -mu, 0) / sqrt(1 + mu^2); the span is tz = 0, its
// complement (0, 0, 1).
constexpr double kMu = 0.5;
GuardCone floor_point_cone() {
  const double s = std::sqrt(1 + kMu * kMu);
  Eigen::MatrixXd f(2, 3), e(1, 3);
  f << 1 / s, -kMu / s, 0, -1 / s, -kMu / s, 0;
  e << 0, 0, 1;
  return GuardCone(f, e, 3, "floor");
}

}  // namespace

TEST_CASE("guard: a friction cone by hand, each side of each facet, margin sign and size") {
  const GuardCone g = floor_point_cone();
  CHECK(g.rank() == 2);
  const double s = std::sqrt(1 + kMu * kMu);
  // Straight down the axis, 2 N: 2 * mu / s from both facet planes.
  GuardCheck c = g.check(Eigen::Vector3d(0, 2, 0));
  CHECK(c.inside);
  CHECK(c.off_span == 0);
  CHECK(c.margin == Approx(2 * kMu / s));
  // Just inside and just outside the +x facet (fx = mu fy): 0.01 N either side, along the
  // facet's normal, so the margin is +-0.01 (the foot of the perpendicular lies on the facet).
  const Eigen::Vector3d on_plus(kMu * 2, 2, 0), n_plus(1 / s, -kMu / s, 0);
  c = g.check(Eigen::Vector3d(on_plus - 0.01 * n_plus));
  CHECK(c.inside);
  CHECK(c.worst_facet_index == 0);
  CHECK(c.margin == Approx(0.01));
  c = g.check(Eigen::Vector3d(on_plus + 0.01 * n_plus));
  CHECK_FALSE(c.inside);
  CHECK(c.worst_facet_index == 0);
  CHECK(c.margin == Approx(-0.01));
  // The same on the -x facet.
  const Eigen::Vector3d on_minus(-kMu * 2, 2, 0), n_minus(-1 / s, -kMu / s, 0);
  c = g.check(Eigen::Vector3d(on_minus - 0.01 * n_minus));
  CHECK(c.inside);
  CHECK(c.margin == Approx(0.01));
  c = g.check(Eigen::Vector3d(on_minus + 0.01 * n_minus));
  CHECK_FALSE(c.inside);
  CHECK(c.worst_facet_index == 1);
  CHECK(c.margin == Approx(-0.01));
  // Pulling instead of pushing (fy < 0): outside, by the distance to the apex (both facets
  // violated; the bound is the larger facet value, here kMu/s * 1 for (0, -1, 0)).
  c = g.check(Eigen::Vector3d(0, -1, 0));
  CHECK_FALSE(c.inside);
  CHECK(c.margin == Approx(-kMu / s));
  // Off the span (a torque a point contact at the origin cannot make): o = |tz|.
  c = g.check(Eigen::Vector3d(0, 2, 0.03));
  CHECK_FALSE(c.inside);
  CHECK(c.off_span == Approx(0.03));
  CHECK(c.margin == Approx(-0.03));
  // ... inside with a tolerance above it, and the margin is what is left of the tolerance.
  c = g.check(Eigen::Vector3d(0, 2, 0.03), 0.05);
  CHECK(c.inside);
  CHECK(c.margin == Approx(0.02));
  // Both parts: off the span and outside a facet, sqrt(o^2 + f^2).
  c = g.check(Eigen::Vector3d(on_plus + 0.04 * n_plus + Eigen::Vector3d(0, 0, 0.03)));
  CHECK(c.margin == Approx(-0.05));
  // The apex: inside, margin = the tolerance (continuous across the boundary).
  c = g.check(Eigen::Vector3d(0, 0, 0), 0.1);
  CHECK(c.inside);
  CHECK(c.margin == Approx(0.1));
}

TEST_CASE("guard: inside and distance agree with NNLS on the generators (2D corner model cones)") {
  const auto m = cfid::test::corner_model_2d();
  cfid::Rng rng(7);
  int inside = 0, outside = 0;
  for (const auto& cf : m.cfs) {
    const auto& cone = cf.resulting_cone;
    const GuardCone g(cone.facets, cone.complement, 3, cf.name);
    for (int k = 0; k < 400; ++k) {
      Eigen::VectorXd w(3);
      // Half of them near the cone: a generator combination plus a little noise.
      if (k % 2 == 0) {
        w = cone.generators * Eigen::VectorXd::NullaryExpr(cone.generators.cols(), [&] { return rng.uniform(); });
        w += 0.05 * Eigen::Vector3d(rng.normal(), rng.normal(), 0.1 * rng.normal());
      } else {
        w = Eigen::Vector3d(rng.normal(), rng.normal(), 0.05 * rng.normal());
      }
      const double exact = cfid::model::cone_distance(cone, w);
      const GuardCheck c = g.check(w);
      if (exact < 1e-9) {
        ++inside;
        CHECK(c.margin >= -1e-9);
      } else {
        ++outside;
        // Outside: -margin is a lower bound of the exact distance, and positive.
        CHECK(-c.margin <= exact + 1e-9);
        CHECK(c.margin < 0);
      }
    }
  }
  CHECK(inside > 50);
  CHECK(outside > 50);
}

TEST_CASE("guard: a plan's inline guards and the same plan's guards from the model agree") {
  const auto m = cfid::test::corner_model_2d();
  std::vector<DecodedStep> steps(3);
  for (int i = 0; i < 3; ++i) {
    steps[i].cf = std::vector<int>{0, 1, 3}[i];
    steps[i].t_start = i;
    steps[i].t_end = i + 0.9;
  }
  // Through the file: the inline numbers are rounded to 6 significant digits.
  const Plan with_guards = parse_plan(format_plan(cfid::planner_export::make_plan(m, steps, "d.csv", "viterbi")), "p");
  Plan without = with_guards;
  for (auto& s : without.steps) s.guard = Guard{};
  const PlanGuards from_plan(with_guards);
  const PlanGuards from_model(without, &m);
  const PlanGuards both(with_guards, &m);
  REQUIRE(from_plan.n_steps() == 3);
  CHECK(from_plan.dim() == 3);
  CHECK_FALSE(from_plan.step(1).from_model);
  CHECK(from_model.step(1).from_model);
  CHECK_FALSE(both.step(1).from_model);
  CHECK(both.step(2).cf_index == 3);
  cfid::Rng rng(3);
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 200; ++k) {
      cfid::Wrench w;
      w << rng.normal(), rng.normal(), 0, 0, 0, 0.03 * rng.normal();
      const GuardCheck a = from_plan.check(i, w), b = from_model.check(i, w);
      CHECK(a.margin == Approx(b.margin).margin(1e-5));
      if (std::abs(a.margin) > 1e-5) CHECK(a.inside == b.inside);
    }
  // facets_in_model: without the model the guard cannot be had, with it it is the model's.
  Plan referenced = with_guards;
  referenced.steps[0].guard.facets_in_model = true;
  CHECK_THROWS_WITH(PlanGuards(referenced), Catch::Contains("step 0") && Catch::Contains("model"));
  CHECK(PlanGuards(referenced, &m).step(0).from_model);
}

TEST_CASE("guard: inline and model guards agree on the bundled 2D model (qhull's facets)") {
  const auto& m = cfid::test::bundled_model("rect_corner_2d.yaml");
  std::vector<DecodedStep> steps(static_cast<size_t>(m.n_cf()));
  for (int i = 0; i < m.n_cf(); ++i) {
    steps[i].cf = i;  // every CF once: the plan need not be a path for its guards
    steps[i].t_start = i;
    steps[i].t_end = i + 0.9;
  }
  const Plan with_guards = parse_plan(format_plan(cfid::planner_export::make_plan(m, steps, "d.csv", "viterbi")), "p");
  Plan without = with_guards;
  for (auto& s : without.steps) s.guard = Guard{};
  const GuardUnits sigma{0.05, 0.002};
  const PlanGuards from_plan(with_guards, nullptr, sigma), from_model(without, &m, sigma);
  cfid::Rng rng(11);
  int inside = 0;
  for (int i = 0; i < m.n_cf(); ++i) {
    const auto& cone = m.cfs[i].resulting_cone;
    CHECK(from_plan.step(i).cone.rank() == from_model.step(i).cone.rank());
    for (int k = 0; k < 100; ++k) {
      // Around the cone: a combination of its generators (10 N) plus noise of a few sigmas.
      Eigen::VectorXd a = Eigen::VectorXd::NullaryExpr(cone.generators.cols(), [&] { return rng.uniform(); });
      Eigen::VectorXd g = cone.generators * a;
      g *= 10 / std::max(1e-9, g.head<2>().norm());
      cfid::Wrench w;
      w << g[0] + 0.1 * rng.normal(), g[1] + 0.1 * rng.normal(), 0, 0, 0, g[2] + 0.004 * rng.normal();
      const GuardCheck a1 = from_plan.check(i, w, 3), b1 = from_model.check(i, w, 3);
      // The file's 6 digits: relative 1e-5 of the wrench (200 sigmas) is 2e-3 sigma.
      CHECK(a1.margin == Approx(b1.margin).margin(0.01));
      inside += b1.inside;
    }
  }
  CHECK(inside > 100);
}

TEST_CASE("guard: bad input gives clear errors") {
  const auto m = cfid::test::corner_model_2d();
  const GuardCone g = floor_point_cone();
  CHECK_THROWS_WITH(g.check(Eigen::VectorXd::Zero(6)), Catch::Contains("6 components") && Catch::Contains("dim is 3"));
  CHECK_THROWS_WITH(g.check(Eigen::Vector3d(std::nan(""), 1, 0)), Catch::Contains("component 0 is NaN"));
  CHECK_THROWS_WITH(g.check(Eigen::Vector3d(0, 1, 0), -1), Catch::Contains("tolerance"));
  CHECK_THROWS_AS(GuardCone().check(Eigen::VectorXd::Zero(0)), cfid::InputError);
  CHECK_THROWS_WITH(GuardCone(Eigen::MatrixXd::Zero(1, 3), Eigen::MatrixXd(0, 3), 3, "here"),
                    Catch::Contains("here") && Catch::Contains("zero"));
  CHECK_THROWS_WITH(GuardCone(Eigen::MatrixXd::Ones(1, 6), Eigen::MatrixXd(0, 3), 3, "here"),
                    Catch::Contains("6 columns"));
  CHECK_THROWS_WITH(GuardCone(Eigen::MatrixXd::Ones(1, 3), Eigen::MatrixXd(0, 3), 4, "here"),
                    Catch::Contains("must be 3 or 6"));
  Eigen::MatrixXd nan_facet = Eigen::MatrixXd::Ones(1, 3);
  nan_facet(0, 1) = std::numeric_limits<double>::infinity();
  CHECK_THROWS_WITH(GuardCone(nan_facet, Eigen::MatrixXd(0, 3), 3, "here"), Catch::Contains("NaN or infinite"));

  std::vector<DecodedStep> steps(1);
  steps[0].cf = 0;
  steps[0].t_end = 1;
  const Plan plan = cfid::planner_export::make_plan(m, steps, "d.csv", "viterbi");
  const PlanGuards guards(plan, &m);
  CHECK_THROWS_WITH(guards.step(1), Catch::Contains("step 1 out of range"));
  cfid::Wrench nan_wrench = cfid::Wrench::Zero();
  nan_wrench[5] = std::nan("");
  CHECK_THROWS_WITH(guards.check(0, nan_wrench), Catch::Contains("NaN"));
  // A plan for another model, a CF the model does not know, a guard of the wrong CF or dim.
  Plan other = plan;
  other.model_hash = "0123";
  CHECK_THROWS_WITH(PlanGuards(other, &m), Catch::Contains("plan is for model 0123"));
  Plan unknown = plan;
  unknown.steps[0].cf = "B.v9/A.e9";
  CHECK_THROWS_WITH(PlanGuards(unknown, &m), Catch::Contains("step 0 (B.v9/A.e9): no CF of that name"));
  Plan wrong_cf = plan;
  wrong_cf.steps[0].guard.cf_index = 2;
  CHECK_THROWS_WITH(PlanGuards(wrong_cf, &m), Catch::Contains("cf_index 2 is not the step's CF"));
  Plan wrong_dim = plan;
  wrong_dim.steps[0].guard.dim = 6;
  CHECK_THROWS_WITH(PlanGuards(wrong_dim, &m), Catch::Contains("dim 6"));
}

TEST_CASE("guard: a check does not allocate") {
  const auto m = cfid::test::corner_model_2d();
  std::vector<DecodedStep> steps(2);
  steps[0].cf = 0;
  steps[0].t_end = 1;
  steps[1].cf = 1;
  steps[1].t_start = 1.1;
  steps[1].t_end = 2;
  const PlanGuards guards(cfid::planner_export::make_plan(m, steps, "d.csv", "viterbi"), &m);
  cfid::Wrench w;
  w << 0.1, 2, 0, 0, 0, 0.01;
  double sum = 0;
  g_allocations = 0;
  g_counting = true;
  for (int k = 0; k < 1000; ++k) sum += guards.check(k % 2, w, 0.01).margin;
  g_counting = false;
  CHECK(g_allocations == 0);
  CHECK(std::isfinite(sum));
}

TEST_CASE("guard: units measure forces and torques apart") {
  // The floor cone in units of 0.5 N and 0.01 N m: force distances double, torque ones are
  // multiplied by 100 (the cone's facets involve forces only, its complement torque only).
  const double s = std::sqrt(1 + kMu * kMu);
  Eigen::MatrixXd f(2, 3), e(1, 3);
  f << 1 / s, -kMu / s, 0, -1 / s, -kMu / s, 0;
  e << 0, 0, 1;
  const GuardCone g(f, e, 3, "floor", GuardUnits{0.5, 0.01});
  GuardCheck c = g.check(Eigen::Vector3d(0, 2, 0.03));
  CHECK(c.off_span == Approx(3));
  CHECK(c.margin == Approx(-3));
  const Eigen::Vector3d on_plus(kMu * 2, 2, 0), n_plus(1 / s, -kMu / s, 0);
  c = g.check(Eigen::Vector3d(on_plus + 0.01 * n_plus));
  CHECK(c.margin == Approx(-0.02));
  c = g.check(Eigen::Vector3d(0, 2, 0), 1);
  CHECK(c.margin == Approx(1 + 2 * 2 * kMu / s));
  CHECK_THROWS_WITH(GuardCone(f, e, 3, "floor", GuardUnits{0, 1}), Catch::Contains("floor: guard units"));
}
