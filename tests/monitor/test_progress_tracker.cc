// cfid-monitor's step-advance and leave rules (monitor/progress_tracker.h) on demonstrations
// simulated from the hand-made 2D corner model (tests/support/small_models.h), whose truth is
// known: an execution of the plan's own CF sequence reaches every step in order and never
// leaves; one that turns into a CF that is neither the current nor the next step leaves at
// that step, leave_after_s after the turn. Then the message side (monitor/monitor.h): bytes
// that are not a message, NaN wrenches, beliefs of another model are counted, never thrown.
#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "common/errors.h"
#include "lcmtypes/wire_check.h"
#include "monitor/monitor.h"
#include "monitor/progress_tracker.h"
#include "planner_export/make_plan.h"
#include "tests/support/small_models.h"

using namespace cfid::monitor;
using cfid::decode::DecodedStep;

namespace {

// A plan through `cfs` (model CF indices), one second each.
cfid::plan::Plan plan_through(const cfid::model::Model& m, const std::vector<int>& cfs) {
  std::vector<DecodedStep> steps(cfs.size());
  for (size_t i = 0; i < cfs.size(); ++i) {
    steps[i].cf = cfs[i];
    steps[i].t_start = static_cast<double>(i);
    steps[i].t_end = i + 0.9;
  }
  return cfid::planner_export::make_plan(m, steps, "hand.csv", "viterbi");
}

struct Run {
  std::vector<int> reached;       // steps in the order they were reached
  std::vector<double> reached_t;
  int left_step = -2;             // -2: never left
  double left_t = -1;
};

// Feeds the demonstration; beliefs (when given, per sample: the true CF) before each wrench.
Run follow(ProgressTracker& tracker, const std::vector<cfid::WrenchSample>& demo, const std::vector<int>* beliefs) {
  Run r;
  for (size_t k = 0; k < demo.size(); ++k) {
    if (beliefs) tracker.on_belief(demo[k].t, (*beliefs)[k]);
    const Progress& p = tracker.on_wrench(demo[k].t, demo[k].w);
    if (p.advanced) {
      r.reached.push_back(p.step);
      r.reached_t.push_back(p.t);
    }
    if (p.left_now) {
      r.left_step = p.left_step;
      r.left_t = p.t;
    }
  }
  return r;
}

}  // namespace

TEST_CASE("monitor rules: the plan's own sequence reaches every step in order, never leaves") {
  const auto m = cfid::test::corner_model_2d();
  const auto plan = plan_through(m, {0, 1, 3});
  const cfid::plan::PlanGuards guards(plan, &m, TrackerParams{}.units);
  for (bool with_beliefs : {false, true}) {
    for (uint64_t seed : {1, 2, 3}) {
      INFO("beliefs " << with_beliefs << ", seed " << seed);
      std::vector<int> truth;
      const auto demo = cfid::test::simulate_demo(m, {-1, 0, 1, 3, -1}, 600, seed, &truth);
      ProgressTracker tracker(guards, TrackerParams{});
      const Run r = follow(tracker, demo, with_beliefs ? &truth : nullptr);
      CHECK(r.reached == std::vector<int>{0, 1, 2});
      CHECK(r.left_step == -2);
      // Each step is reached within its CF's span of the demonstration (0.6 s each, from 0.6 s).
      for (size_t i = 0; i < r.reached_t.size(); ++i) {
        CHECK(r.reached_t[i] >= 0.6 * (i + 1));
        CHECK(r.reached_t[i] <= 0.6 * (i + 1) + 0.3);
      }
      CHECK(tracker.progress().from_beliefs == with_beliefs);
    }
  }
}

TEST_CASE("monitor rules: a CF that is neither the current nor the next step leaves the plan") {
  const auto m = cfid::test::corner_model_2d();
  const auto plan = plan_through(m, {0, 1, 3});  // B.v0/A.e3 -> B.e3/A.e3 -> both edges
  const cfid::plan::PlanGuards guards(plan, &m, TrackerParams{}.units);
  for (bool with_beliefs : {false, true}) {
    INFO("beliefs " << with_beliefs);
    std::vector<int> truth;
    // After step 0 the execution goes to B.v1/A.e2 (a graph neighbour, not the plan's next).
    const auto demo = cfid::test::simulate_demo(m, {-1, 0, 2, -1}, 600, 5, &truth);
    TrackerParams params;
    params.leave_after_s = 0.2;
    ProgressTracker tracker(guards, params);
    const Run r = follow(tracker, demo, with_beliefs ? &truth : nullptr);
    CHECK(r.reached == std::vector<int>{0});
    CHECK(r.left_step == 0);
    // The turn is at 1.2 s; leaving is leave_after_s later (a few samples of onset noise).
    CHECK(r.left_t >= 1.2 + 0.2 - 1e-9);
    CHECK(r.left_t <= 1.2 + 0.2 + 0.05);
    CHECK(tracker.progress().state == ExecutionState::kLeft);
    CHECK(tracker.progress().step == 0);  // latched
  }
  // Beliefs of no contact in between reset the timer: 0.15 s of another CF, twice, with no
  // contact between, never leaves at leave_after_s 0.2.
  ProgressTracker tracker(guards, TrackerParams{});
  cfid::Wrench w = cfid::Wrench::Zero();
  double t = 0;
  auto hold = [&](int cf, double seconds) {
    for (int k = 0; k < static_cast<int>(seconds * 1000); ++k, t += 0.001) {
      tracker.on_belief(t, cf);
      tracker.on_wrench(t, w);
    }
  };
  hold(0, 0.2);
  CHECK(tracker.progress().step == 0);
  hold(2, 0.15);
  hold(-1, 0.1);
  hold(2, 0.15);
  CHECK(tracker.progress().state == ExecutionState::kInStep);
  CHECK(tracker.progress().off_plan_s > 0.1);
  hold(2, 0.2);
  CHECK(tracker.progress().state == ExecutionState::kLeft);
  CHECK(tracker.progress().left_step == 0);
  // Stale beliefs (older than belief_timeout_s) are not used: guards alone.
  ProgressTracker late(guards, TrackerParams{});
  late.on_belief(0, 0);
  late.on_wrench(1.0, w);
  CHECK_FALSE(late.progress().from_beliefs);
}

TEST_CASE("monitor rules: bad parameters and plans are refused by name") {
  const auto m = cfid::test::corner_model_2d();
  const auto plan = plan_through(m, {0, 1});
  const cfid::plan::PlanGuards guards(plan, &m, TrackerParams{}.units);
  TrackerParams p;
  p.leave_after_s = -1;
  CHECK_THROWS_WITH(ProgressTracker(guards, p), Catch::Contains("leave_after_s"));
  p = TrackerParams{};
  p.tolerance = std::nan("");
  CHECK_THROWS_WITH(ProgressTracker(guards, p), Catch::Contains("tolerance"));
  const cfid::plan::PlanGuards empty(plan_through(m, {}), &m, TrackerParams{}.units);
  CHECK_THROWS_WITH(ProgressTracker(empty, TrackerParams{}), Catch::Contains("no steps"));
  const cfid::plan::PlanGuards no_model(plan);
  CHECK_THROWS_WITH(ProgressTracker(no_model, TrackerParams{}), Catch::Contains("model"));
  ProgressTracker tracker(guards, TrackerParams{});
  cfid::Wrench w = cfid::Wrench::Zero();
  w[0] = std::nan("");
  CHECK_THROWS_AS(tracker.on_wrench(0, w), cfid::InputError);
}

TEST_CASE("monitor messages: what the bus carries is counted, never thrown") {
  const auto m = cfid::test::corner_model_2d();
  const auto plan = plan_through(m, {0, 1, 3});
  Monitor mon(plan, m, TrackerParams{}, true);
  cfid::cf_progress_t out;
  const int64_t now = 1'000'000'000'000;
  auto bytes = [](const auto& msg) {
    std::vector<uint8_t> b(static_cast<size_t>(msg.getEncodedSize()));
    msg.encode(b.data(), 0, static_cast<int>(b.size()));
    return b;
  };
  cfid::wrench_t w{};
  w.utime = now;
  w.force[1] = 5;
  auto good = bytes(w);
  CHECK(mon.on_wrench_message(good.data(), good.size(), now, out));
  CHECK(out.n_steps == 3);
  CHECK(out.model_hash == m.hash);
  CHECK(out.plan_source == "hand.csv");
  // Cut short, garbage, empty: undecodable.
  const uint8_t junk[] = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12};
  CHECK_FALSE(mon.on_wrench_message(good.data(), good.size() - 3, now, out));
  CHECK_FALSE(mon.on_wrench_message(junk, sizeof junk, now, out));
  CHECK_FALSE(mon.on_wrench_message(junk, 0, now, out));
  mon.on_belief_message(junk, sizeof junk, now);
  CHECK(mon.counters().undecodable == 4);
  // NaN, a utime before the previous one's, far ahead of its receipt: invalid.
  w.utime = now + 1000;
  w.torque[2] = std::nan("");
  auto nan = bytes(w);
  CHECK_FALSE(mon.on_wrench_message(nan.data(), nan.size(), now, out));
  w.torque[2] = 0;
  w.utime = now - 1000;
  auto back = bytes(w);
  CHECK_FALSE(mon.on_wrench_message(back.data(), back.size(), now, out));
  w.utime = now + 120'000'000;
  auto ahead = bytes(w);
  CHECK_FALSE(mon.on_wrench_message(ahead.data(), ahead.size(), now, out));
  // Implausible (beyond max_force), a second ahead: refused before it sets the time order, so
  // the next real wrench is taken.
  w.utime = now + 1'000'000;
  w.force[0] = 1e5;
  auto huge = bytes(w);
  CHECK_FALSE(mon.on_wrench_message(huge.data(), huge.size(), now, out));
  w.force[0] = 0;
  CHECK(mon.counters().invalid_wrenches == 4);
  // Flagged saturated: not checked.
  w.utime = now + 2000;
  w.status = cfid::wrench_t::SATURATED;
  auto sat = bytes(w);
  CHECK_FALSE(mon.on_wrench_message(sat.data(), sat.size(), now, out));
  CHECK(mon.counters().untrusted_wrenches == 1);
  // A belief of another model, one with a CF index out of range: foreign; the plan's: used.
  cfid::cf_belief_t b{};
  b.utime = now;
  b.model_hash = "another";
  b.most_likely = 0;
  auto foreign = bytes(b);
  mon.on_belief_message(foreign.data(), foreign.size(), now);
  b.model_hash = m.hash;
  b.most_likely = 99;
  auto range = bytes(b);
  mon.on_belief_message(range.data(), range.size(), now);
  CHECK(mon.counters().foreign_beliefs == 2);
  b.most_likely = 0;
  auto belief = bytes(b);
  mon.on_belief_message(belief.data(), belief.size(), now);
  CHECK(mon.counters().beliefs == 1);
  w.status = 0;
  w.utime = now + 3000;
  auto after = bytes(w);
  CHECK(mon.on_wrench_message(after.data(), after.size(), now, out));
  CHECK(out.from_beliefs);
  CHECK(out.observed == cfid::cf_progress_t::OBSERVED_NEXT);
  // The progress message passes the receivers' own wire check.
  auto encoded = bytes(out);
  CHECK(cfid::wire::check_wire<cfid::cf_progress_t>(encoded.data(), encoded.size()).empty());
}
