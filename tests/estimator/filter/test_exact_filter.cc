// The exact filter's sparse bookkeeping (it works on the states that hold mass) against a
// dense Bayes filter written out here over every state with the same StateSpace kernel, on
// the bundled rect_corner_2d model with the motion gate and landing distance; pruning; and the
// engines behind make_filter.
#include <catch2/catch.hpp>

#include <cmath>

#include "common/errors.h"
#include "estimator/filter/exact_filter.h"
#include "estimator/filter/filter.h"
#include "estimator/model/model_cache.h"
#include "estimator/filter/particle_filter.h"
#include "estimator/simulate/simulate.h"
#include "tests/support/bundled_models.h"

using namespace cfid;
using namespace cfid::filter;

namespace {

const model::Model& rect_model() { return test::bundled_model("rect_corner_2d.yaml"); }

FilterParams gated_params() {
  FilterParams p;
  p.engine = Engine::kExact;
  p.motion_gate = MotionGate::kOn;
  p.landing_distance = 0.002;
  p.p_relocate = 1e-6;
  p.occam_extent_weight = 0.015;
  return p;
}

// The dense filter: every state every step, moves taken with the gate and landing acceptance.
class DenseFilter {
 public:
  DenseFilter(const model::Model& m, const FilterParams& p) : space_(m, p), p_(p) {
    belief_ = Eigen::VectorXd::Zero(space_.n_states());
    belief_[0] = 1;
  }
  const Eigen::VectorXd& step(const Wrench& z) {
    if (!space_.in_contact(z)) {
      belief_.setZero();
      belief_[0] = 1;
      have_last_ = false;
      return belief_;
    }
    Measurement m;
    space_.prepare(z, m);
    const int n = space_.n_states(), n_cf = space_.n_cf();
    Eigen::VectorXd pred = Eigen::VectorXd::Zero(n);
    for (int s = 1; s < n; ++s) {
      const double w = belief_[s];
      if (w == 0) continue;
      int count = 0;
      const int* nb = space_.pose_neighbours(s, count);
      double stay = w * p_.p_stay * (count > 0 ? 1 - p_.pose_move : 1);
      for (int k = 0; k < count; ++k) {
        const double move = w * p_.p_stay * p_.pose_move / count;
        const double g = have_last_ ? space_.gate(s, k, last_) : 1.0;
        pred[nb[k]] += move * g;
        stay += move * (1 - g);
      }
      int cf_count = 0;
      const int* cf_nb = space_.cf_neighbours(space_.cf_of(s), cf_count);
      for (int k = 0; k < cf_count; ++k) {
        const double move = w * p_.p_neighbour / cf_count;
        const double a = space_.landing_accept(s, cf_nb[k]) *
                         (have_last_ ? space_.gate(s, count + k, last_) : 1.0);
        pred[space_.entry_state(s, k)] += move * a;
        stay += move * (1 - a);
      }
      for (int c = 0; c < n_cf; ++c) {
        const double move = w * (p_.p_through_none - p_.p_relocate) / n_cf;
        const double a = space_.landing_accept(s, c);
        pred[space_.through_none_state(s, c)] += move * a;
        stay += move * (1 - a);
      }
      pred[s] += stay;
      // p_relocate: a uniform CF, then a uniform pose.
      for (int c = 0; c < n_cf; ++c)
        for (int k = 0; k < space_.n_poses(c); ++k)
          pred[space_.state_of(c, k)] += w * p_.p_relocate / n_cf / space_.n_poses(c);
    }
    for (int c = 0; c < n_cf; ++c)
      for (int k = 0; k < space_.n_poses(c); ++k)
        pred[space_.state_of(c, k)] += belief_[0] * space_.onset_probability(c) / space_.n_poses(c);
    belief_.setZero();
    double best = -INFINITY;
    for (int s = 1; s < n; ++s)
      if (pred[s] > 0) best = std::max(best, space_.log_likelihood(s, m) + std::log(pred[s]));
    for (int s = 1; s < n; ++s)
      if (pred[s] > 0) belief_[s] = std::exp(space_.log_likelihood(s, m) + std::log(pred[s]) - best);
    belief_ /= belief_.sum();
    last_ = m;
    have_last_ = true;
    return belief_;
  }
  Eigen::VectorXd cf_belief() const {
    Eigen::VectorXd b = Eigen::VectorXd::Zero(space_.n_cf());
    for (int s = 1; s < space_.n_states(); ++s) b[space_.cf_of(s)] += belief_[s];
    return b;
  }

 private:
  StateSpace space_;
  FilterParams p_;
  Eigen::VectorXd belief_;
  Measurement last_;
  bool have_last_ = false;
};

std::vector<WrenchSample> walk(const model::Model& m, uint64_t seed) {
  simulate::SimParams sp;
  sp.seed = seed;
  const auto demo = simulate::simulate(m, simulate::random_walk(m, sp, seed), sp);
  return demo.samples;
}

}  // namespace

TEST_CASE("the exact filter (sparse, prune 0) is the dense Bayes filter") {
  const model::Model& m = rect_model();
  const FilterParams p = gated_params();
  ExactFilter sparse(m, p, 0.0);
  DenseFilter dense(m, p);
  const auto samples = walk(m, 11);
  REQUIRE(samples.size() > 1000);
  double worst = 0;
  for (const auto& s : samples) {
    const StepStatus st = sparse.step(s.w);
    const Eigen::VectorXd& full = dense.step(s.w);
    worst = std::max(worst, (sparse.state_belief() - full).cwiseAbs().sum());
    if (st.in_contact) worst = std::max(worst, (sparse.cf_belief() - dense.cf_belief()).cwiseAbs().sum());
  }
  std::printf("largest L1 difference over %zu samples: %.3g\n", samples.size(), worst);
  CHECK(worst < 1e-9);
}

TEST_CASE("pruning keeps the posterior normalised and close to the unpruned one") {
  const model::Model& m = rect_model();
  FilterParams p = gated_params();
  p.p_relocate = 0;  // else every state keeps a share of the relocation
  ExactFilter exact(m, p, 0.0), pruned(m, p, 1e-30);
  const auto samples = walk(m, 12);
  double worst = 0;
  uint64_t work_exact = 0, work_pruned = 0;
  for (const auto& s : samples) {
    exact.step(s.w);
    const StepStatus st = pruned.step(s.w);
    if (!st.in_contact) continue;
    CHECK(pruned.cf_belief().sum() == Approx(1.0).margin(1e-12));
    worst = std::max(worst, 0.5 * (exact.cf_belief() - pruned.cf_belief()).cwiseAbs().sum());
  }
  work_exact = exact.counters().states_evaluated;
  work_pruned = pruned.counters().states_evaluated;
  std::printf("largest TV %.3g; likelihood evaluations %llu unpruned, %llu pruned\n", worst,
              static_cast<unsigned long long>(work_exact),
              static_cast<unsigned long long>(work_pruned));
  CHECK(worst < 1e-6);
  CHECK(work_pruned < work_exact);
}

TEST_CASE("make_filter builds the engine the params name, within the memory budget") {
  const model::Model& m = rect_model();
  FilterParams p = gated_params();
  auto exact = make_filter(m, p);
  CHECK(dynamic_cast<ExactFilter*>(exact.get()) != nullptr);
  CHECK(exact->particles() == 0);
  CHECK(exact->memory().total == required_bytes(m, p));
  p.engine = Engine::kParticle;
  p.particles = 500;
  auto particle = make_filter(m, p);
  CHECK(dynamic_cast<ParticleFilter*>(particle.get()) != nullptr);
  CHECK(particle->particles() == 500);
  // auto: exact, for both dims (in 3D in blocks: test_sample_rate.cc).
  p.engine = Engine::kAuto;
  auto automatic = make_filter(m, p);
  CHECK(dynamic_cast<ExactFilter*>(automatic.get()) != nullptr);
  CHECK(required_bytes(m, p) == exact->memory().total);
  CHECK(resolve_engine(Engine::kAuto, 2) == Engine::kExact);
  CHECK(resolve_engine(Engine::kAuto, 3) == Engine::kExact);
  CHECK(resolve_engine(Engine::kParticle, 2) == Engine::kParticle);
  CHECK(resolve_engine(Engine::kExact, 3) == Engine::kExact);
  p.engine = Engine::kExact;
  p.memory_budget = 1024;
  CHECK_THROWS_AS(make_filter(m, p), BudgetError);
}
