#include <catch2/catch.hpp>

#include <cmath>
#include <set>

#include "common/errors.h"
#include "drivers/compensation/frames.h"
#include "estimator/simulate/simulate.h"
#include "estimator/simulate/truth_file.h"
#include "tests/support/sim_test_models.h"

using namespace cfid;
using cfid::simulate::SimParams;
namespace sim = cfid::simulate;

namespace {

Eigen::VectorXd model_wrench(const Wrench& w, int d) {
  if (d == 6) return w;
  return Eigen::Vector3d(w[0], w[1], w[5]);
}

Eigen::MatrixXd concat(const std::vector<const Eigen::MatrixXd*>& parts) {
  int cols = 0;
  for (auto* p : parts) cols += static_cast<int>(p->cols());
  Eigen::MatrixXd g(parts.front()->rows(), cols);
  int c = 0;
  for (auto* p : parts) g.middleCols(c, p->cols()) = *p, c += static_cast<int>(p->cols());
  return g;
}

// Label runs without "none", each with its first and last time.
std::vector<std::string> label_runs(const std::vector<LabelSample>& labels, bool with_none) {
  std::vector<std::string> runs;
  for (const auto& l : labels) {
    if (!with_none && l.cf == "none") continue;
    if (runs.empty() || runs.back() != l.cf) runs.push_back(l.cf);
  }
  return runs;
}

double force_of(const Wrench& w) { return w.head<3>().norm(); }

// Returns how many samples blend two CFs (a transition's ramp).
int check_in_cones(const model::Model& m, const sim::SimulatedDemo& demo) {
  const int d = m.wrench_dim();
  int checked = 0, blends = 0;
  for (size_t i = 0; i < demo.samples.size(); ++i) {
    const int cf = demo.cf_index[i];
    if (cf < 0) {
      REQUIRE(demo.clean[i].norm() == 0.0);
      continue;
    }
    const Eigen::VectorXd w = model_wrench(demo.clean[i], d);
    std::vector<const Eigen::MatrixXd*> parts;
    if (demo.cf_blend[i] < 0) {
      // Inside one CF: the current pose's cone, or the two poses it moves between.
      parts.push_back(&m.cfs[cf].poses[demo.pose_index[i]].cone.generators);
      if (demo.pose_blend[i] >= 0) parts.push_back(&m.cfs[cf].poses[demo.pose_blend[i]].cone.generators);
      ++checked;
    } else {
      for (int c : {cf, demo.cf_blend[i]})
        for (const auto& p : m.cfs[c].poses) parts.push_back(&p.cone.generators);
      ++blends;
    }
    const double dist = cfid::test::cone_distance(concat(parts), w);
    INFO("sample " << i << " cf " << cf << " |w| " << w.norm());
    REQUIRE(dist <= 1e-7 * (1 + w.norm()));
    // The checker itself can fail: the opposite wrench (A pulling on B) is in no contact cone.
    if (i % 97 == 0) REQUIRE(cfid::test::cone_distance(concat(parts), -w) > 0.1 * w.norm());
  }
  CHECK(checked > 1000);
  return blends;
}

}  // namespace

TEST_CASE("labels follow the sequence, with gaps at the start, the end and at 'none'") {
  const auto m = cfid::test::corner_model_2d();
  SimParams p;
  p.seed = 7;
  const std::vector<std::string> seq = {"B.v0/A.e0", "B.e0/A.e0", "B.e0/A.e0 + B.v1/A.e1",
                                        "none", "B.v2/A.e1"};
  const auto demo = sim::simulate(m, seq, p);
  REQUIRE(demo.samples.size() == demo.labels.size());
  CHECK(demo.labels.front().cf == "none");
  CHECK(demo.labels.back().cf == "none");
  const std::vector<std::string> expected = {"none", "B.v0/A.e0", "B.e0/A.e0",
                                             "B.e0/A.e0 + B.v1/A.e1", "none", "B.v2/A.e1", "none"};
  CHECK(label_runs(demo.labels, true) == expected);
  // Times are the sample clock at 1 kHz.
  for (size_t i = 1; i < demo.samples.size(); ++i)
    REQUIRE(demo.samples[i].t - demo.samples[i - 1].t == Approx(0.001).margin(1e-9));
  // Segments are the label runs; each CF is held at least the minimum dwell.
  REQUIRE(demo.segments.size() == 4);
  for (const auto& s : demo.segments) CHECK(s.t_end - s.t_start >= p.dwell_s.lo * 0.9);
  // Labelled in contact exactly when the noise-free force reaches the threshold.
  for (size_t i = 0; i < demo.samples.size(); ++i)
    REQUIRE((demo.labels[i].cf != "none") == (force_of(demo.clean[i]) >= m.task.force_threshold));
}

TEST_CASE("every noise-free wrench lies in the wrench space it was drawn from (2D)") {
  const auto m = cfid::test::corner_model_2d();
  for (uint64_t seed : {1, 2, 3}) {
    SimParams p;
    p.seed = seed;
    const auto demo =
        sim::simulate(m, {"B.v0/A.e0", "B.e0/A.e0", "B.e0/A.e0 + B.v1/A.e1", "B.e0/A.e0"}, p);
    // Three transitions between CFs: their blends are checked too, so there must be some.
    CHECK(check_in_cones(m, demo) > 0);
    // dim 2: nothing in fz, tx, ty but noise and bias.
    for (const auto& w : demo.clean) REQUIRE((w[2] == 0 && w[3] == 0 && w[4] == 0));
  }
}

TEST_CASE("every noise-free wrench lies in the wrench space it was drawn from (3D)") {
  const auto m = cfid::test::box_model_3d();
  SimParams p;
  p.seed = 11;
  const auto demo = sim::simulate(m, {"B.v0/A.f0", "B.f0/A.f0", "B.v0/A.f0"}, p);
  CHECK(check_in_cones(m, demo) > 0);
}

TEST_CASE("multi-contact CFs load every principal contact") {
  // In CF 2 the wall contact is the only source of -x force; with friction 0.4 on the floor
  // the floor alone gives |fx| <= 0.4 fy, so a wrench beyond that needs the wall.
  const auto m = cfid::test::corner_model_2d(0.0);
  SimParams p;
  p.seed = 5;
  p.load_share_min = 0.3;
  const auto demo = sim::simulate(m, {"B.e0/A.e0 + B.v1/A.e1"}, p);
  int n = 0;
  for (size_t i = 0; i < demo.samples.size(); ++i) {
    if (demo.labels[i].cf == "none") continue;
    // Frictionless: fx only from the wall (-x), fy only from the floor (+y).
    REQUIRE(demo.clean[i][0] < 0);
    REQUIRE(demo.clean[i][1] > 0);
    // Each carries at least a share: neither force component vanishes relative to the other.
    REQUIRE(-demo.clean[i][0] / force_of(demo.clean[i]) > 0.25);
    REQUIRE(demo.clean[i][1] / force_of(demo.clean[i]) > 0.25);
    ++n;
  }
  CHECK(n > 500);
}

TEST_CASE("the force builds up and releases smoothly") {
  const auto m = cfid::test::corner_model_2d();
  SimParams p;
  p.seed = 3;
  const auto demo = sim::simulate(m, {"B.v0/A.e0", "B.e0/A.e0", "none", "B.e0/A.e0"}, p);
  const double dt = 1.0 / p.sample_rate_hz;
  // Bounded rate of change (no jumps): ramps, blends and the pose walk are all smooth.
  const double max_force = p.force.hi * 1.15;
  const double max_step = max_force * (1.5 / std::min({p.ramp_s, p.transition_s, p.pose_blend_s}) +
                                       2 * M_PI * 0.15 / 1.7) * 2.0 * dt;
  for (size_t i = 1; i < demo.clean.size(); ++i)
  {
    const Wrench step = demo.clean[i] - demo.clean[i - 1];
    REQUIRE(step.head<3>().norm() <= max_step);
  }
  // Every contact period starts from zero and rises monotonically over the first half ramp.
  int rises = 0;
  for (size_t i = 1; i < demo.clean.size(); ++i) {
    if (force_of(demo.clean[i - 1]) == 0 && force_of(demo.clean[i]) > 0) {
      ++rises;
      const size_t half = static_cast<size_t>(p.ramp_s / 2 / dt);
      for (size_t k = i + 1; k < i + half; ++k)
        REQUIRE(force_of(demo.clean[k]) > force_of(demo.clean[k - 1]));
      CHECK(force_of(demo.clean[i + static_cast<size_t>(p.ramp_s / dt) + 5]) >= p.force.lo * 0.8);
    }
  }
  CHECK(rises == 2);
  // In contact the magnitude stays within the configured range (with the slow modulation).
  for (size_t i = 0; i < demo.clean.size(); ++i) REQUIRE(force_of(demo.clean[i]) <= max_force + 1e-9);
}

TEST_CASE("noise and bias have the configured size") {
  const auto m = cfid::test::corner_model_2d();
  SimParams p;
  p.seed = 9;
  p.start_gap_s = {3.0, 3.0};
  const auto demo = sim::simulate(m, {"B.v0/A.e0"}, p);
  Wrench sum = Wrench::Zero(), sum2 = Wrench::Zero();
  int n = 0;
  for (size_t i = 0; i < demo.samples.size() && demo.samples[i].t < 2.9; ++i) {
    const Wrench e = demo.samples[i].w - demo.bias;
    sum += demo.samples[i].w;
    sum2 += e.cwiseProduct(e);
    ++n;
  }
  for (int j = 0; j < 3; ++j) {
    CHECK(std::abs(demo.bias[j]) <= p.force_bias_max);
    CHECK(std::abs(demo.bias[3 + j]) <= p.torque_bias_max);
    CHECK(std::sqrt(sum2[j] / n) == Approx(p.force_noise).epsilon(0.1));
    CHECK(std::sqrt(sum2[3 + j] / n) == Approx(p.torque_noise).epsilon(0.1));
    CHECK(sum[j] / n == Approx(demo.bias[j]).margin(4 * p.force_noise / std::sqrt(n)));
  }
  // Zero noise and bias: the samples are the clean wrenches.
  p.force_noise = p.torque_noise = p.force_bias_max = p.torque_bias_max = 0;
  const auto exact = sim::simulate(m, {"B.v0/A.e0"}, p);
  for (size_t i = 0; i < exact.samples.size(); ++i) REQUIRE(exact.samples[i].w == exact.clean[i]);
}

TEST_CASE("a grip error reports B's wrench in the assumed frame (the driver's wrench adjoint)") {
  const auto m = cfid::test::box_model_3d();
  SimParams p;
  p.seed = 5;
  p.force_noise = p.torque_noise = p.force_bias_max = p.torque_bias_max = 0;
  const std::vector<std::string> seq = {"B.v0/A.f0", "B.f0/A.f0"};
  const auto known = sim::simulate(m, seq, p);
  p.grip_offset = {0.004, -0.003, 0.006};
  p.grip_rpy = {0.02, -0.03, 0.05};
  const auto off = sim::simulate(m, seq, p);
  // The second method: the driver's frames (drivers/compensation/frames.h), with B's true
  // frame as the child of the assumed one.
  const auto assumed_T_true = drivers::RigidTransform::from_rpy(
      Eigen::Vector3d(0.004, -0.003, 0.006), Eigen::Vector3d(0.02, -0.03, 0.05));
  REQUIRE(off.samples.size() == known.samples.size());
  int moved = 0;
  for (size_t i = 0; i < known.samples.size(); ++i) {
    const Wrench expected = drivers::wrench_to_parent(assumed_T_true, known.clean[i]);
    REQUIRE((off.clean[i] - expected).norm() <= 1e-12 * (1 + expected.norm()));
    REQUIRE(off.samples[i].w == off.clean[i]);
    REQUIRE(off.labels[i].cf == known.labels[i].cf);  // the truth is B's, not the frame's
    moved += (off.clean[i] - known.clean[i]).norm() > 1e-3 ? 1 : 0;
  }
  CHECK(moved > 1000);
  // Out of range: refused, naming the key.
  p.grip_rpy = {0, 0, 4.0};
  CHECK_THROWS_WITH(sim::validate(p), Catch::Contains("grip_rpy[2]"));
}

TEST_CASE("deterministic per seed") {
  const auto m = cfid::test::corner_model_2d();
  SimParams p;
  p.seed = 42;
  const std::vector<std::string> seq = {"B.v0/A.e0", "B.e0/A.e0"};
  const auto a = sim::simulate(m, seq, p), b = sim::simulate(m, seq, p);
  REQUIRE(a.samples.size() == b.samples.size());
  for (size_t i = 0; i < a.samples.size(); ++i) REQUIRE(a.samples[i].w == b.samples[i].w);
  p.seed = 43;
  const auto c = sim::simulate(m, seq, p);
  bool differs = c.samples.size() != a.samples.size();
  for (size_t i = 0; !differs && i < a.samples.size(); ++i) differs = a.samples[i].w != c.samples[i].w;
  CHECK(differs);
}

TEST_CASE("sequences that are not graph transitions are refused, naming the step") {
  const auto m = cfid::test::corner_model_2d();
  SimParams p;
  auto refused = [&](const std::vector<std::string>& seq, const std::string& needle) {
    try {
      sim::simulate(m, seq, p);
    } catch (const InputError& e) {
      INFO(e.what());
      CHECK(std::string(e.what()).find(needle) != std::string::npos);
      return true;
    }
    return false;
  };
  CHECK(refused({"B.v0/A.e0", "B.e0/A.e0 + B.v1/A.e1"}, "step 2 (B.v0/A.e0 -> B.e0/A.e0 + B.v1/A.e1)"));
  CHECK(refused({"B.v0/A.e0", "B.e0/A.e0", "B.v2/A.e1"}, "step 3"));
  CHECK(refused({"B.v0/A.e0", "B.v9/A.e0"}, "unknown CF 'B.v9/A.e0'"));
  CHECK(refused({"B.v0/A.e0", "B.v0/A.e0"}, "repeats"));
  CHECK(refused({"none"}, "no contact formation"));
  // Through "none" anything goes.
  CHECK_NOTHROW(sim::simulate(m, {"B.v0/A.e0", "none", "B.v2/A.e1"}, p));
  CHECK_NOTHROW(sim::simulate(m, {"none", "B.v2/A.e1", "none"}, p));
  // Sequence text.
  CHECK(sim::parse_sequence(" B.v0/A.e0 ;B.e0/A.e0 + B.v1/A.e1 ") ==
        std::vector<std::string>{"B.v0/A.e0", "B.e0/A.e0 + B.v1/A.e1"});
  CHECK_THROWS_AS(sim::parse_sequence("B.v0/A.e0;;B.e0/A.e0"), InputError);
  CHECK_THROWS_AS(sim::parse_sequence("B.v0/A.e0;"), InputError);
  CHECK_THROWS_AS(sim::parse_sequence(""), InputError);
  // Bad params.
  SimParams bad;
  bad.force = {5, 2};
  CHECK_THROWS_AS(sim::simulate(m, {"B.v0/A.e0"}, bad), InputError);
  bad = SimParams();
  bad.force_noise = -1;
  CHECK_THROWS_AS(sim::simulate(m, {"B.v0/A.e0"}, bad), InputError);
}

TEST_CASE("random walks follow the graph") {
  const auto m = cfid::test::corner_model_2d();
  SimParams p;
  std::set<std::vector<std::string>> distinct;
  for (uint64_t seed = 0; seed < 40; ++seed) {
    const auto walk = sim::random_walk(m, p, seed);
    CHECK_NOTHROW(sim::check_sequence(m, walk));
    int n_cf = 0;
    for (const auto& s : walk) n_cf += s != "none";
    CHECK(n_cf >= p.walk_length.lo);
    CHECK(n_cf <= p.walk_length.hi);
    distinct.insert(walk);
    CHECK(sim::random_walk(m, p, seed) == walk);
  }
  CHECK(distinct.size() > 10);
}

TEST_CASE("truth.json lists the sequence and the segments") {
  const auto m = cfid::test::corner_model_2d();
  SimParams p;
  const auto demo = sim::simulate(m, {"B.v0/A.e0", "B.e0/A.e0", "none", "B.v2/A.e1"}, p);
  const std::string json = sim::format_truth_json(demo, m, "demo", "demo.csv", "demo.labels.csv");
  CHECK(json.find("\"sequence\": [\n  \"B.v0/A.e0\",\n  \"B.e0/A.e0\",\n  \"B.v2/A.e1\"\n ]") !=
        std::string::npos);
  CHECK(json.find("\"format\": \"cfid-truth/1\"") != std::string::npos);
  size_t count = 0;
  for (size_t pos = 0; (pos = json.find("\"t_start\"", pos)) != std::string::npos; ++pos) ++count;
  CHECK(count == 3);
}

#include "estimator/model/cone_facets.h"
#include "estimator/model/model_builder.h"
#include "estimator/model/task.h"
#include "tests/support/test_paths.h"

TEST_CASE("on the bundled rect_corner_2d model: walks follow the graph, wrenches lie in their cones") {
  const auto task = model::load_task(cfid::test::source_dir() + "/config/tasks/rect_corner_2d.yaml");
  const model::Model m = model::build_model(task, model::BuildParams());
  REQUIRE(m.n_cf() > 2);
  SimParams p;
  for (uint64_t seed = 1; seed <= 3; ++seed) {
    p.seed = seed;
    const auto walk = sim::random_walk(m, p, seed);
    const auto demo = sim::simulate(m, walk, p);
    int checked = 0;
    for (size_t i = 0; i < demo.samples.size(); i += 7) {
      const int cf = demo.cf_index[i];
      if (cf < 0 || demo.cf_blend[i] >= 0 || demo.pose_blend[i] >= 0) continue;
      const Eigen::VectorXd w = model_wrench(demo.clean[i], m.wrench_dim());
      // The model's own exact distance (NNLS on the pose cone's generators).
      REQUIRE(model::cone_distance(m.cfs[cf].poses[demo.pose_index[i]].cone, w) <= 1e-7 * (1 + w.norm()));
      ++checked;
    }
    CHECK(checked > 100);
  }
}

TEST_CASE("with approach_share, B walks to where the two CFs' poses meet before a change") {
  const auto m = cfid::test::corner_model_2d();
  // B.v0/A.e0 meets B.e0/A.e0 at its flat pose (theta = 0, pose 3: the other poses are as far
  // in x and tilted); B.e0/A.e0 meets B.e0/A.e0 + B.v1/A.e1 at its pose nearest the wall
  // (x = 0.13, pose 4).
  const std::vector<std::string> seq = {"B.v0/A.e0", "B.e0/A.e0", "B.e0/A.e0 + B.v1/A.e1"};
  const int meeting[2] = {3, 4};
  auto poses_before_changes = [&](const sim::SimulatedDemo& demo) {
    std::vector<int> out;  // the pose of the last sample before each blend
    for (size_t i = 1; i < demo.samples.size(); ++i)
      if (demo.cf_blend[i] >= 0 && demo.cf_blend[i - 1] < 0 && demo.cf_index[i - 1] >= 0)
        out.push_back(demo.pose_index[i - 1]);
    return out;
  };
  int elsewhere_without = 0;
  for (uint64_t seed : {1, 2, 3, 4, 5, 6}) {
    SimParams p;
    p.seed = seed;
    p.approach_share = 0.5;
    const auto with = poses_before_changes(sim::simulate(m, seq, p));
    REQUIRE(with.size() == 2);
    CHECK(with[0] == meeting[0]);
    CHECK(with[1] == meeting[1]);
    p.approach_share = 0;
    const auto without = poses_before_changes(sim::simulate(m, seq, p));
    REQUIRE(without.size() == 2);
    elsewhere_without += (without[0] != meeting[0]) + (without[1] != meeting[1]);
  }
  // Without the approach the random walk ends anywhere: the check above has teeth.
  CHECK(elsewhere_without >= 3);
}
