// The sample rate as part of the model (common/sample_rate.h): the per-step constants turned
// into another rate's steps (analytic: the chance of staying over one reference step is the
// same), the evidence weight, the bit-identity at 1 kHz, and the block filter
// (block_filter.h) against the engine it wraps fed the block means by hand.
#include <catch2/catch.hpp>

#include <cmath>

#include "common/sample_rate.h"
#include "estimator/filter/block_filter.h"
#include "estimator/filter/exact_filter.h"
#include "estimator/filter/filter.h"
#include "estimator/simulate/simulate.h"
#include "tests/support/bundled_models.h"

using namespace cfid;
using namespace cfid::filter;

namespace {

const model::Model& rect_model() { return test::bundled_model("rect_corner_2d.yaml"); }

std::vector<WrenchSample> walk(const model::Model& m, uint64_t seed) {
  simulate::SimParams sp;
  sp.seed = seed;
  return simulate::simulate(m, simulate::random_walk(m, sp, seed), sp).samples;
}

}  // namespace

TEST_CASE("step_share is the reference step over the sample period, 1 near 1 kHz") {
  CHECK(step_share(1000) == 1.0);
  CHECK(step_share(1000.4) == 1.0);   // rounded timestamps
  CHECK(step_share(0) == 1.0);        // not known
  CHECK(step_share(-5) == 1.0);
  CHECK(step_share(4000) == Approx(0.25));
  CHECK(step_share(250) == Approx(4.0));
}

TEST_CASE("per-step constants at another rate keep their meaning per reference step") {
  FilterParams p;
  p.p_neighbour = 0.004;
  p.p_through_none = 0.001;
  p.p_relocate = 1e-4;
  p.p_stay = 1 - p.p_neighbour - p.p_through_none;
  p.pose_move = 0.003;
  p.motion_every = 20;
  SECTION("at 1 kHz nothing changes, to the bit") {
    p.sample_rate_hz = 1000;
    const FilterParams q = per_sample_constants(p);
    CHECK(q.p_neighbour == p.p_neighbour);
    CHECK(q.p_through_none == p.p_through_none);
    CHECK(q.p_stay == p.p_stay);
    CHECK(q.pose_move == p.pose_move);
    CHECK(q.motion_every == p.motion_every);
  }
  for (const double rate : {250.0, 4000.0, 7000.0}) {
    p.sample_rate_hz = rate;
    const FilterParams q = per_sample_constants(p);
    const double n = rate / 1000;  // samples per reference step
    // Not leaving over n samples is not leaving over one reference step.
    CHECK(std::pow(1 - q.p_neighbour, n) == Approx(1 - p.p_neighbour).epsilon(1e-12));
    CHECK(std::pow(1 - q.p_through_none, n) == Approx(1 - p.p_through_none).epsilon(1e-12));
    CHECK(std::pow(1 - q.pose_move, n) == Approx(1 - p.pose_move).epsilon(1e-12));
    CHECK(q.p_stay + q.p_neighbour + q.p_through_none == Approx(1.0).epsilon(1e-15));
    CHECK(q.p_relocate / q.p_through_none == Approx(p.p_relocate / p.p_through_none));
    CHECK(q.motion_every == std::lround(20 * n));
    CHECK_NOTHROW(validate(q));
  }
}

TEST_CASE("each sample's log-likelihood is weighed by its share of a reference step") {
  const model::Model& m = rect_model();
  FilterParams p;
  p.sample_rate_hz = 1000;
  const StateSpace at_1k(m, p);
  p.sample_rate_hz = 4000;
  const StateSpace at_4k(m, p);
  CHECK(at_1k.evidence_weight() == 1.0);
  CHECK(at_4k.evidence_weight() == Approx(0.25));
  const auto samples = walk(m, 3);
  int compared = 0;
  for (const auto& s : samples) {
    if (!at_1k.in_contact(s.w)) continue;
    Measurement a, b;
    at_1k.prepare(s.w, a);
    at_4k.prepare(s.w, b);
    for (int st = 1; st < at_1k.n_states(); st += 7) {
      const double la = at_1k.log_likelihood(st, a), lb = at_4k.log_likelihood(st, b);
      REQUIRE(lb == Approx(0.25 * la).epsilon(1e-12));
      ++compared;
    }
    if (compared > 2000) break;
  }
  CHECK(compared > 2000);
}

TEST_CASE("the block filter is its engine at the block rate fed the block means") {
  const model::Model& m = rect_model();
  FilterParams p;
  p.engine = Engine::kExact;
  p.sample_rate_hz = 1000;
  p.decimate = 4;
  const auto filter = make_filter(m, p);
  const auto* block = dynamic_cast<const BlockFilter*>(filter.get());
  REQUIRE(block != nullptr);
  CHECK(block->block() == 4);
  // By hand: an exact engine at 250 Hz, stepped on every 4th in-contact sample with the mean
  // of the four, and on every sample out of contact.
  FilterParams q = p;
  q.sample_rate_hz = 250;
  q.decimate = 1;
  ExactFilter engine(m, q, q.exact_prune);
  const auto samples = walk(m, 5);
  Wrench sum = Wrench::Zero();
  int count = 0, blocks = 0;
  double worst = 0;
  for (const auto& s : samples) {
    const StepStatus st = filter->step(s.w);
    if (!engine.states().in_contact(s.w)) {
      count = 0;
      sum.setZero();
      engine.step(s.w);
      CHECK_FALSE(st.in_contact);
    } else {
      CHECK(st.in_contact);
      sum += s.w;
      if (++count == 4) {
        const Wrench mean = sum / 4;
        if (engine.states().in_contact(mean)) engine.step(mean);
        count = 0;
        sum.setZero();
        ++blocks;
      }
    }
    worst = std::max(worst, (filter->cf_belief() - engine.cf_belief()).cwiseAbs().sum());
  }
  CHECK(blocks > 500);
  CHECK(worst == 0.0);
  CHECK(filter->counters().steps == samples.size());
  // auto: 1 in 2D; in 3D with the exact engine the shipped block.
  p.decimate = 0;
  CHECK(resolve_decimate(p, 2) == 1);
  CHECK(resolve_decimate(p, 3) == FilterParams::kExactBlock3d);
  p.engine = Engine::kParticle;
  CHECK(resolve_decimate(p, 3) == 1);
  CHECK(dynamic_cast<ExactFilter*>(make_filter(m, [] {
                                      FilterParams e;
                                      e.engine = Engine::kExact;
                                      return e;
                                    }()).get()) != nullptr);
}
