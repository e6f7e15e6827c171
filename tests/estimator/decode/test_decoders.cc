// Sequence decoders on belief traces with known answers, properties every decoder must keep
// (valid transitions, no repeated CF, no short steps), fixed-lag = Viterbi when the lag covers
// the whole trace, and the whole chain filter -> decoder on a hand-written model.
#include <catch2/catch.hpp>

#include <cmath>

#include "common/rng.h"
#include "estimator/decode/decoder.h"
#include "estimator/decode/fixed_lag.h"
#include "estimator/decode/metrics.h"
#include "estimator/filter/particle_filter.h"
#include "estimator/offline/identify.h"
#include "tests/support/small_models.h"

using namespace cfid::decode;
using cfid::test::corner_model_2d;

namespace {

// Beliefs that put `p` on cf (the rest spread evenly), one segment after another; cf -1 is no
// contact.
BeliefTrace trace_of(int n_cf, const std::vector<std::pair<int, int>>& segments, double p = 0.9) {
  BeliefTrace tr;
  tr.n_cf = n_cf;
  double t = 0;
  for (const auto& seg : segments) {
    for (int k = 0; k < seg.second; ++k) {
      Eigen::VectorXd b = Eigen::VectorXd::Constant(n_cf, seg.first < 0 ? 0.0 : (1 - p) / (n_cf - 1));
      if (seg.first >= 0) b[seg.first] = p;
      cfid::Wrench z = cfid::Wrench::Zero();
      z[1] = seg.first < 0 ? 0 : 5;
      tr.push(t, b, seg.first < 0 ? 1.0 : 0.0, seg.first >= 0, z);
      t += 0.001;
    }
  }
  return tr;
}

std::vector<int> cfs_of(const std::vector<DecodedStep>& steps) {
  std::vector<int> out;
  for (const auto& s : steps) out.push_back(s.cf);
  return out;
}

void check_properties(const std::vector<DecodedStep>& steps, const cfid::model::Model& m,
                      const DecoderParams& p) {
  for (size_t i = 0; i < steps.size(); ++i) {
    CHECK(steps[i].cf >= 0);
    CHECK(steps[i].t_end >= steps[i].t_start);
    CHECK(steps[i].confidence >= 0);
    CHECK(steps[i].confidence <= 1 + 1e-9);
    // The trellis decoders never make short steps; the paper decoder keeps a short step only
    // when dropping it would leave an invalid transition.
    if (p.method != Method::kPaper) CHECK(steps[i].t_end - steps[i].t_start + 0.001 >= p.min_step_s - 1e-9);
    if (i > 0) {
      CHECK(steps[i].t_start > steps[i - 1].t_end);
      CHECK(valid_transition(m, steps[i - 1], steps[i], 0.001));
      const bool gap = steps[i].t_start - steps[i - 1].t_end > 0.0015;
      CHECK((gap || steps[i].cf != steps[i - 1].cf));
    }
  }
}

const Method kAll[] = {Method::kPaper, Method::kViterbi, Method::kFixedLag};

}  // namespace

TEST_CASE("decoders: a clean two-step trace gives its two steps and the boundary") {
  const auto m = corner_model_2d();
  const BeliefTrace tr = trace_of(m.n_cf(), {{-1, 100}, {0, 500}, {1, 400}, {-1, 100}});
  for (Method method : kAll) {
    DecoderParams p;
    p.method = method;
    const auto steps = decode(tr, m, p);
    INFO(to_string(method));
    REQUIRE(cfs_of(steps) == std::vector<int>{0, 1});
    CHECK(steps[0].t_start == Approx(0.100));
    CHECK(steps[0].t_end == Approx(0.599));
    CHECK(steps[1].t_start == Approx(0.600));
    CHECK(steps[0].confidence == Approx(0.9));
    CHECK(steps[0].wrench_mean[1] == Approx(5));
  }
}

TEST_CASE("decoders: a blip shorter than min_step_s disappears") {
  const auto m = corner_model_2d();
  const BeliefTrace tr = trace_of(m.n_cf(), {{0, 400}, {1, 10}, {0, 400}});
  for (Method method : kAll) {
    DecoderParams p;
    p.method = method;
    INFO(to_string(method));
    CHECK(cfs_of(decode(tr, m, p)) == std::vector<int>{0});
  }
}

TEST_CASE("decoders: a jump between non-neighbours becomes a valid path") {
  const auto m = corner_model_2d();  // 0 and 3 are not neighbours
  REQUIRE_FALSE(m.are_neighbours(0, 3));
  const BeliefTrace tr = trace_of(m.n_cf(), {{0, 400}, {3, 400}});
  for (Method method : kAll) {
    DecoderParams p;
    p.method = method;
    const auto steps = decode(tr, m, p);
    INFO(to_string(method));
    check_properties(steps, m, p);
  }
}

TEST_CASE("viterbi: the goal-end prior decides an undecided end, and only by its price") {
  // CF a for 1 s, then 0.3 s where the belief is 0.6 on x and 0.35 on the goal g (both
  // neighbours of a), then no contact. Ending in g instead of x costs
  // 300 log(0.6 / 0.35) = 162 nats of emission: a goal-end penalty above that ends the plan
  // in g, one below it leaves x.
  auto m = corner_model_2d();
  int a = -1, x = -1, g = -1;
  for (int i = 0; i < m.n_cf() && g < 0; ++i)
    for (int j = 0; j < m.n_cf() && g < 0; ++j)
      for (int k = j + 1; k < m.n_cf() && g < 0; ++k)
        if (i != j && i != k && m.are_neighbours(i, j) && m.are_neighbours(i, k)) a = i, x = j, g = k;
  REQUIRE(g >= 0);
  m.task.goal = m.cfs[g].name;
  BeliefTrace tr;
  tr.n_cf = m.n_cf();
  cfid::Wrench z = cfid::Wrench::Zero();
  z[1] = 5;
  for (int t = 0; t < 1400; ++t) {
    Eigen::VectorXd b = Eigen::VectorXd::Constant(m.n_cf(), 0.0);
    const bool contact = t < 1300;
    if (t < 1000) {
      b.setConstant(0.1 / (m.n_cf() - 1));
      b[a] = 0.9;
    } else if (contact) {
      b.setConstant(0.05 / (m.n_cf() - 2));
      b[x] = 0.6;
      b[g] = 0.35;
    }
    tr.push(t * 0.001, b, contact ? 0.0 : 1.0, contact, contact ? z : cfid::Wrench::Zero());
  }
  const double price = 300 * std::log(0.6 / 0.35);
  DecoderParams p;
  p.method = Method::kViterbi;
  p.transition_penalty = 300;  // well below the 0.3 s's lead of x over a
  CHECK(cfs_of(decode(tr, m, p)) == std::vector<int>{a, x});
  p.goal_end_penalty = 0.8 * price;
  CHECK(cfs_of(decode(tr, m, p)) == std::vector<int>{a, x});
  p.goal_end_penalty = 1.2 * price;
  CHECK(cfs_of(decode(tr, m, p)) == std::vector<int>{a, g});
  // Without a goal in the task the prior has nothing to favour.
  m.task.goal.clear();
  CHECK(cfs_of(decode(tr, m, p)) == std::vector<int>{a, x});
}

TEST_CASE("decoders keep their properties on random traces; fixed-lag with a long lag = Viterbi") {
  const auto m = corner_model_2d();
  cfid::Rng rng(5);
  for (int trial = 0; trial < 20; ++trial) {
    BeliefTrace tr;
    tr.n_cf = m.n_cf();
    Eigen::VectorXd b = Eigen::VectorXd::Constant(m.n_cf(), 0.25);
    bool contact = true;
    for (int k = 0; k < 3000; ++k) {
      if (rng.uniform() < 0.01) contact = !contact || rng.uniform() < 0.5;
      for (int c = 0; c < m.n_cf(); ++c) b[c] = std::max(1e-6, b[c] + 0.1 * (rng.uniform() - 0.5));
      b /= b.sum();
      tr.push(0.001 * k, contact ? b : Eigen::VectorXd::Zero(m.n_cf()), contact ? 0 : 1, contact,
              cfid::Wrench::Zero());
    }
    for (Method method : kAll) {
      DecoderParams p;
      p.method = method;
      INFO(to_string(method) << " trial " << trial);
      check_properties(decode(tr, m, p), m, p);
    }
    DecoderParams p;
    p.lag_s = 4.0;  // longer than the trace: every decision sees the whole trace
    const auto v = decode_viterbi(tr, m, p);
    const auto f = decode_fixed_lag(tr, m, p);
    REQUIRE(v.size() == f.size());
    for (size_t i = 0; i < v.size(); ++i) {
      CHECK(v[i].cf == f[i].cf);
      CHECK(v[i].t_start == Approx(f[i].t_start));
      CHECK(v[i].t_end == Approx(f[i].t_end));
    }
  }
}

TEST_CASE("paper decoder: an ambiguous cluster of a similar CF is resolved by similarity") {
  auto m = corner_model_2d();
  // Cluster 2 has CF1 barely ahead of CF0; CF1 is very similar to CF0, so it loses most of its
  // weight and the path stays in CF0 (fewest transitions).
  m.gamma(1, 0) = m.gamma(0, 1) = 0.9;
  BeliefTrace tr;
  tr.n_cf = m.n_cf();
  auto push = [&](int n, double p0, double p1) {
    for (int k = 0; k < n; ++k) {
      Eigen::VectorXd b(4);
      b << p0, p1, (1 - p0 - p1) / 2, (1 - p0 - p1) / 2;
      tr.push(0.001 * tr.size(), b, 0, true, cfid::Wrench::Zero());
    }
  };
  push(500, 0.8, 0.1);
  push(300, 0.44, 0.46);
  push(500, 0.8, 0.1);
  DecoderParams p;
  p.method = Method::kPaper;
  CHECK(cfs_of(decode_paper(tr, m, p)) == std::vector<int>{0});
  // Without similarity, a strong enough CF1 cluster is kept.
  m.gamma.setIdentity();
  tr = BeliefTrace();
  tr.n_cf = m.n_cf();
  push(500, 0.8, 0.1);
  push(300, 0.1, 0.8);
  CHECK(cfs_of(decode_paper(tr, m, p)) == std::vector<int>{0, 1});
}

TEST_CASE("filter + decoders identify a simulated demonstration of the hand model") {
  const auto m = corner_model_2d();
  std::vector<int> truth;
  const auto demo = cfid::test::simulate_demo(m, {-1, 0, 1, 3, -1}, 700, 21, &truth);
  cfid::filter::FilterParams fp;
  fp.particles = 3000;
  cfid::filter::ParticleFilter pf(m, fp);
  const BeliefTrace tr = cfid::offline::run_filter(pf, demo);
  for (Method method : kAll) {
    DecoderParams p;
    p.method = method;
    const auto steps = decode(tr, m, p);
    INFO(to_string(method));
    CHECK(cfs_of(steps) == std::vector<int>{0, 1, 3});
  }
}

TEST_CASE("fixed-lag online: steps become final within the lag, memory bounded") {
  const auto m = corner_model_2d();
  DecoderParams p;
  p.lag_s = 0.2;
  p.max_steps = 3;
  // Beliefs of 0.9 against 0.03 give 3.3 nats per sample: a change must pay for itself well
  // within the 200-sample lag for this test of when steps become final.
  p.transition_penalty = 8;
  FixedLagDecoder d(m, p);
  CHECK(d.lag_samples() == 200);
  const BeliefTrace tr = trace_of(m.n_cf(), {{0, 300}, {1, 300}, {3, 300}, {2, 300}, {0, 300}, {-1, 300}});
  Eigen::VectorXd b(m.n_cf());
  const size_t before = d.bytes();
  for (size_t k = 0; k < tr.size(); ++k) {
    for (int c = 0; c < m.n_cf(); ++c) b[c] = tr.belief(k)[c];
    d.push(tr.t[k], b, tr.p_none[k], tr.in_contact[k], tr.wrench[k]);
    // CF1 starts at t = 0.300 and CF0 ends at 0.299: final by 0.300 + lag.
    if (std::abs(tr.t[k] - 0.501) < 1e-9) {
      REQUIRE(d.steps().size() >= 2);
      CHECK(d.steps()[0].is_final);
      CHECK_FALSE(d.steps().back().is_final);
    }
  }
  d.finish();
  CHECK(d.bytes() == before);
  CHECK(d.steps().size() == 3);  // the oldest two were dropped
  CHECK(d.dropped_steps() == 2);
  CHECK(d.steps().back().cf == 0);
  for (const auto& s : d.steps()) CHECK(s.is_final);
  CHECK(FixedLagDecoder::bytes_for(m, p) >= d.bytes() / 2);
}

TEST_CASE("metrics: edit distance, frame accuracy and boundaries by hand") {
  CHECK(edit_distance({"a", "b", "c"}, {"a", "c"}) == 1);
  CHECK(edit_distance({}, {"a", "b"}) == 2);
  CHECK(edit_distance({"a", "b"}, {"b", "a"}) == 2);
  const auto m = corner_model_2d();
  std::vector<cfid::LabelSample> labels;
  for (int k = 0; k < 100; ++k) labels.push_back({0.01 * k, k < 10 ? "none" : (k < 60 ? m.cfs[0].name : m.cfs[1].name)});
  const Truth truth = truth_from_labels(labels);
  REQUIRE(truth.sequence == std::vector<std::string>{m.cfs[0].name, m.cfs[1].name});
  std::vector<DecodedStep> steps(2);
  steps[0].cf = 0;
  steps[0].t_start = 0.10;
  steps[0].t_end = 0.65;  // 5 samples of CF1 claimed as CF0
  steps[1].cf = 1;
  steps[1].t_start = 0.66;
  steps[1].t_end = 0.99;
  const Scores s = score_plan(steps, m, labels, truth);
  CHECK(s.frames == 90);
  CHECK(s.frame_accuracy == Approx(84.0 / 90));  // 0.60..0.65 wrong (6 samples)
  CHECK(s.exact_sequence);
  CHECK(s.edit_distance == 0);
  CHECK(s.boundary_error_s == Approx((0 + 0.06 + 0.05 + 0) / 4).margin(1e-9));
}
