// The particle filter against the exact discrete Bayes filter on a hand-written model, and
// its step semantics (no contact, invalid input, restarts, budget, determinism).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "common/errors.h"
#include "estimator/filter/exact_filter.h"
#include "estimator/filter/particle_filter.h"
#include "estimator/model/model_cache.h"
#include "tests/support/small_models.h"
#include "tests/support/test_paths.h"

using namespace cfid::filter;
using cfid::test::corner_model_2d;
using cfid::test::simulate_demo;

namespace {

struct Comparison {
  double mean_tv = 0;
  double max_tv = 0;
  int steps = 0;
  double exact_accuracy = 0;  // arg-max of the exact filter against the truth
};

Comparison compare(const cfid::model::Model& m, FilterParams p,
                   const std::vector<cfid::WrenchSample>& demo, const std::vector<int>& truth) {
  ParticleFilter pf(m, p);
  ExactFilter ex(m, p);
  Comparison c;
  int right = 0;
  for (size_t k = 0; k < demo.size(); ++k) {
    const StepStatus sp = pf.step(demo[k].w);
    const StepStatus se = ex.step(demo[k].w);
    REQUIRE(sp.in_contact == se.in_contact);
    if (!se.in_contact) continue;
    const double tv = 0.5 * ((pf.cf_belief() - ex.cf_belief()).cwiseAbs().sum() +
                             std::abs(pf.p_none() - ex.p_none()));
    c.mean_tv += tv;
    c.max_tv = std::max(c.max_tv, tv);
    ++c.steps;
    right += se.most_likely == truth[k] ? 1 : 0;
  }
  c.mean_tv /= std::max(1, c.steps);
  c.exact_accuracy = static_cast<double>(right) / std::max(1, c.steps);
  std::printf("mean TV %.4f, max TV %.4f, exact filter frame accuracy %.3f over %d steps\n",
              c.mean_tv, c.max_tv, c.exact_accuracy, c.steps);
  return c;
}

}  // namespace

TEST_CASE("particle filter CF marginal within 0.02 TV of the exact filter (20k particles)") {
  const auto m = corner_model_2d();
  std::vector<int> truth;
  const auto demo = simulate_demo(m, {-1, 0, 1, 3, -1, 2, 3, -1}, 600, 7, &truth);
  FilterParams p;
  p.particles = 20000;
  SECTION("noise_aware, systematic") {
    const Comparison c = compare(m, p, demo, truth);
    INFO("mean TV " << c.mean_tv << " max " << c.max_tv << " exact accuracy " << c.exact_accuracy);
    CHECK(c.mean_tv < 0.02);
    CHECK(c.exact_accuracy > 0.7);  // the models themselves identify this demonstration
  }
  SECTION("noise_aware, stratified, resulting cones") {
    p.resampling = Resampling::kStratified;
    p.use_resulting_cone = true;
    const Comparison c = compare(m, p, demo, truth);
    INFO("mean TV " << c.mean_tv << " max " << c.max_tv);
    CHECK(c.mean_tv < 0.02);
  }
  SECTION("paper measurement model (hard zero, restarts)") {
    p.measurement = MeasurementModel::kPaper;
    const Comparison c = compare(m, p, demo, truth);
    INFO("mean TV " << c.mean_tv << " max " << c.max_tv);
    CHECK(c.mean_tv < 0.02);
  }
}

TEST_CASE("the exact filter's prediction conserves probability and follows the graph") {
  const auto m = corner_model_2d();
  FilterParams p;
  p.p_stay = 0.5;
  p.p_neighbour = 0.5;
  p.p_through_none = 0;
  p.p_relocate = 0;
  p.outlier_probability = 0.5;  // a nearly flat likelihood: the prediction dominates
  p.sigma_force = 1e6;
  p.sigma_torque = 1e6;
  p.gate_width = 1e6;
  p.occam = false;  // no per-cone normalisation: the likelihood is flat
  cfid::Wrench z = cfid::Wrench::Zero();
  z[1] = 5;
  SECTION("onset uniform over CFs (onset_multi_contact 1)") {
    p.onset_multi_contact = 1;
    ExactFilter ex(m, p);
    ex.step(z);
    for (int c = 0; c < m.n_cf(); ++c) CHECK(ex.cf_belief()[c] == Approx(0.25).margin(1e-6));
    CHECK(ex.state_belief().sum() == Approx(1.0));
  }
  SECTION("onset weighted by the CFs' principal contacts") {
    // The corner model: three single contacts and one of two, so the onset gives each single
    // contact 1 / (3 + w) and the double one w / (3 + w).
    p.onset_multi_contact = 0.01;
    ExactFilter ex(m, p);
    ex.step(z);
    const double w = p.onset_multi_contact;
    int doubles = 0;
    for (int c = 0; c < m.n_cf(); ++c) {
      const bool two = m.cfs[c].contacts.size() == 2;
      doubles += two;
      INFO(m.cfs[c].name);
      CHECK(ex.cf_belief()[c] == Approx((two ? w : 1.0) / (3 + w)).margin(1e-9));
    }
    CHECK(doubles == 1);
    CHECK(ex.state_belief().sum() == Approx(1.0));
  }
}

TEST_CASE("the particle filter samples the exact filter's transition kernel") {
  // A flat likelihood: neither filter's update changes anything, so after k steps the
  // particles' histogram over states is k draws of ParticleFilter's transition (predict/move) and the exact
  // belief is k applications of ExactFilter::predict. Every kind of move is exercised, on the
  // bundled rect_corner_2d model, whose nearest-pose landings make the result
  // non-uniform.
  const auto m = cfid::model::load_or_build_model(cfid::test::source_dir() + "/config/tasks/rect_corner_2d.yaml",
                                     cfid::test::build_dir() + "/cache", nullptr);
  FilterParams p;
  p.particles = 400000;
  p.memory_budget = size_t(1) << 30;
  p.p_stay = 0.3;
  p.p_neighbour = 0.3;
  p.p_through_none = 0.4;
  p.pose_move = 0.5;
  p.outlier_probability = 0.5;
  p.sigma_force = 1e6;
  p.sigma_torque = 1e6;
  p.gate_width = 1e6;
  p.occam = false;
  cfid::Wrench z = cfid::Wrench::Zero();
  z[1] = 5;
  double largest_bound = 0;
  for (double relocate : {0.0, 0.1}) {
    for (NeighbourPose landing : {NeighbourPose::kNearest, NeighbourPose::kUniform}) {
      // The onset prior is carried by weights (and so resampling), a uniform onset by neither.
      p.onset_multi_contact = relocate == 0 ? 1.0 : 0.01;
      p.p_relocate = relocate;
      p.through_none_pose = landing;
      p.neighbour_pose = landing;
      ParticleFilter pf(m, p);
      ExactFilter ex(m, p);
      for (int k = 0; k < 4; ++k) {
        pf.step(z);
        ex.step(z);
      }
      const int n = pf.states().n_states();
      Eigen::VectorXd hist = Eigen::VectorXd::Zero(n);
      const auto& ws = pf.workspace();
      for (int i = 0; i < p.particles; ++i) hist[ws.state[i]] += ws.w[i];
      const double tv = 0.5 * (hist - ex.state_belief()).cwiseAbs().sum();
      // Sampling noise alone: N_eff weighted draws from the exact belief q have
      // E[TV] = 1/2 sum_i E|hist_i - q_i| ~ 1/2 sum_i sqrt(2 q_i (1 - q_i) / (pi N_eff)).
      // Allow three times that (a TV over hundreds of states concentrates tightly on its mean).
      double sum_w2 = 0;
      for (int i = 0; i < p.particles; ++i) sum_w2 += ws.w[i] * ws.w[i];
      const double n_eff = 1.0 / sum_w2;
      double expected = 0;
      for (int s = 0; s < n; ++s) {
        const double q = ex.state_belief()[s];
        expected += 0.5 * std::sqrt(2 * q * (1 - q) / (M_PI * n_eff));
      }
      INFO("relocate " << relocate << ", nearest " << (landing == NeighbourPose::kNearest)
                       << ", onset_multi_contact " << p.onset_multi_contact << ", " << n
                       << " states, N_eff " << n_eff << ": state-level TV " << tv
                       << ", sampling noise alone " << expected);
      CHECK(tv < 3 * expected);
      largest_bound = std::max(largest_bound, 3 * expected);
      if (p.onset_multi_contact == 1.0) CHECK(pf.counters().resamples == 0);
    }
  }
  // The check has teeth: one step apart, the exact beliefs differ by far more than the noise.
  p.p_relocate = 0;
  p.through_none_pose = p.neighbour_pose = NeighbourPose::kNearest;
  ExactFilter a(m, p), b(m, p);
  for (int k = 0; k < 4; ++k) a.step(z);
  for (int k = 0; k < 5; ++k) b.step(z);
  CHECK(0.5 * (a.state_belief() - b.state_belief()).cwiseAbs().sum() > largest_bound);
}

TEST_CASE("no contact, invalid input and determinism") {
  const auto m = corner_model_2d();
  FilterParams p;
  p.particles = 500;
  ParticleFilter pf(m, p);
  cfid::Wrench z = cfid::Wrench::Zero();
  z[1] = 0.5;  // below the task's 1 N
  StepStatus s = pf.step(z);
  CHECK_FALSE(s.in_contact);
  CHECK(s.most_likely == -1);
  CHECK(pf.p_none() == Approx(1.0));
  z[1] = 5;
  z[5] = -0.04 * 5;  // v0 = (-0.04, -0.025) pushed straight up: tau = x fy
  s = pf.step(z);
  CHECK(s.in_contact);
  CHECK(pf.p_none() == 0.0);
  CHECK(pf.cf_belief().sum() == Approx(1.0));
  const Eigen::VectorXd before = pf.cf_belief();
  cfid::Wrench bad = z;
  bad[3] = std::numeric_limits<double>::quiet_NaN();
  s = pf.step(bad);
  CHECK(s.invalid_input);
  CHECK(pf.counters().invalid == 1);
  CHECK(pf.cf_belief() == before);

  // Same seed, same input: the same beliefs.
  ParticleFilter a(m, p), b(m, p);
  const auto demo = simulate_demo(m, {-1, 0, 1}, 300, 3);
  for (const auto& smp : demo) {
    a.step(smp.w);
    b.step(smp.w);
  }
  CHECK(a.cf_belief() == b.cf_belief());
  CHECK(a.counters().resamples > 0);
}

TEST_CASE("paper model: a wrench no state admits leaves the prediction, counted") {
  const auto m = corner_model_2d();
  FilterParams p;
  p.particles = 200;
  p.measurement = MeasurementModel::kPaper;
  ParticleFilter pf(m, p);
  ExactFilter ex(m, p);
  cfid::Wrench z = cfid::Wrench::Zero();
  z[1] = -5;  // pulling B off the floor: no friction cone contains it
  const StepStatus s = pf.step(z);
  CHECK(s.no_state_admits);
  CHECK(ex.step(z).no_state_admits);
  CHECK(pf.cf_belief().sum() == Approx(1.0));
  // The paper's likelihood inside a cone is exp(0) = 1 and exp(-d) off the plane.
  StateSpace space(m, p);
  Measurement meas;
  cfid::Wrench w = cfid::Wrench::Zero();
  const Eigen::VectorXd g = m.cfs[0].poses[0].cone.generators * Eigen::Vector2d(1.0, 2.0);
  w[0] = g[0];
  w[1] = g[1];
  w[5] = g[2];
  space.prepare(w, meas);
  // Inside the cone: distance 0, up to the float facet tables (about 1e-7 relative).
  CHECK(space.log_likelihood(space.state_of(0, 0), meas) == Approx(0).margin(1e-6));
  w[5] += 0.01;  // off the contact's plane tau = x fy - y fx
  space.prepare(w, meas);
  const double x = -0.04, y = -0.025;
  const double d = 0.01 / std::sqrt(1 + x * x + y * y);
  CHECK(space.log_likelihood(space.state_of(0, 0), meas) == Approx(-d).epsilon(1e-6));
}

TEST_CASE("memory: required_bytes is what the filter holds; over budget it refuses") {
  const auto m = corner_model_2d();
  FilterParams p;
  p.particles = 10000;
  const size_t need = required_bytes(m, p);
  {
    ParticleFilter pf(m, p);
    CHECK(pf.memory().total == need);
    CHECK(pf.workspace().bytes() + pf.states().bytes() + pf.motion_bytes() == need);
    CHECK(pf.motion_bytes() > 0);  // the shipped default scores the motion when it comes
    CHECK(need >= static_cast<size_t>(p.particles) * 16);  // 2 state buffers (int32), weights (double)
  }
  p.memory_budget = need - 100;
  try {
    ParticleFilter pf(m, p);
    FAIL("no BudgetError");
  } catch (const cfid::BudgetError& e) {
    CHECK_THAT(std::string(e.what()), Catch::Contains("over budget by 100 bytes"));
  }
}

TEST_CASE("a model that does not fit is refused with its place") {
  auto m = corner_model_2d();
  m.cfs[1].poses[0].neighbours.push_back(9);
  FilterParams p;
  CHECK_THROWS_WITH(ParticleFilter(m, p), Catch::Contains("CF 1 'B.e3/A.e3' pose 0"));
  m = corner_model_2d();
  m.cfs[2].poses[1].cone.generators.resize(6, 2);
  CHECK_THROWS_AS(ParticleFilter(m, p), cfid::InputError);
}

TEST_CASE("implausible wrenches are skipped and counted, never a restart over the whole model") {
  const auto m = corner_model_2d();
  FilterParams p;
  p.particles = 500;
  ParticleFilter pf(m, p);
  ExactFilter ef(m, p);
  for (Filter* f : {static_cast<Filter*>(&pf), static_cast<Filter*>(&ef)}) {
    cfid::Wrench z = cfid::Wrench::Zero();
    z[1] = 5;
    z[5] = -0.04 * 5;
    f->step(z);
    const Eigen::VectorXd before = f->cf_belief();
    const uint64_t evaluated = f->counters().states_evaluated;
    // |f| beyond 1e154 squares to infinity: before, every such sample restarted the filter
    // from the likelihood of every state.
    for (double big : {1e155, 1e300, -2e4}) {
      cfid::Wrench h = z;
      h[1] = big;
      const StepStatus s = f->step(h);
      CHECK(s.invalid_input);
      CHECK_FALSE(s.restarted);
    }
    cfid::Wrench t = z;
    t[5] = 5e3;  // N m beyond max_torque
    CHECK(f->step(t).invalid_input);
    CHECK(f->counters().implausible == 4);
    CHECK(f->counters().invalid == 4);
    CHECK(f->counters().restarts == 0);
    CHECK(f->counters().states_evaluated == evaluated);
    CHECK(f->cf_belief() == before);
  }
  // The bound is a key of filter: in the config.
  FilterParams low = p;
  low.max_force = 4;
  ParticleFilter pl(m, low);
  cfid::Wrench z = cfid::Wrench::Zero();
  z[1] = 5;
  CHECK(pl.step(z).invalid_input);
  CHECK(input_problem(z, low) == InputProblem::kImplausible);
  CHECK(input_problem(z, p) == InputProblem::kNone);
}
