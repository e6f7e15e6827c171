// Plan files: what is written reads back, unknown keys are ignored, bad files are refused with
// their place, and writes are atomic (no temporary left behind, old file intact on failure).
#include <catch2/catch.hpp>

#include <unistd.h>

#include <filesystem>

#include "common/atomic_file.h"
#include "common/errors.h"
#include "plan/plan_file.h"
#include "planner_export/make_plan.h"
#include "tests/support/small_models.h"

using namespace cfid::plan;
using cfid::decode::DecodedStep;
using cfid::planner_export::make_plan;
namespace fs = std::filesystem;

TEST_CASE("plan files round-trip, with guards from the model") {
  const auto m = cfid::test::corner_model_2d();
  std::vector<DecodedStep> steps(2);
  steps[0].cf = 0;
  steps[0].t_start = 0.812;
  steps[0].t_end = 2.31;
  steps[0].confidence = 0.93;
  steps[0].wrench_mean << 1, 2, 0, 0, 0, -0.05;
  steps[1].cf = 1;
  steps[1].t_start = 2.311;
  steps[1].t_end = 3.5;
  const Plan plan = make_plan(m, steps, "demo_03.csv", "viterbi");
  const fs::path dir = fs::temp_directory_path() / ("cfid-plan-test-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string path = (dir / "plan.yaml").string();
  write_plan(plan, path);
  const Plan back = read_plan(path);
  CHECK(back.task == m.task.name);
  CHECK(back.model_hash == m.hash);
  CHECK(back.method == "viterbi");
  REQUIRE(back.steps.size() == 2);
  CHECK(back.steps[0].cf == "B.v0/A.e3");
  CHECK(back.steps[0].contacts == std::vector<std::string>{"B.v0/A.e3"});
  CHECK(back.steps[0].t_start == Approx(0.812));
  CHECK(back.steps[0].wrench_mean[5] == Approx(-0.05));
  CHECK(back.steps[0].guard.cf_index == 0);
  CHECK(back.steps[0].guard.dim == 3);
  CHECK((back.steps[0].guard.facets - m.cfs[0].resulting_cone.facets).cwiseAbs().maxCoeff() < 1e-5);
  // Written atomically: nothing but the plan in the folder.
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir)) files += e.is_regular_file() ? 1 : 0;
  CHECK(files == 1);
  // A plan into a folder that does not exist fails with IoError and leaves nothing.
  CHECK_THROWS_AS(write_plan(plan, (dir / "missing" / "p.yaml").string()), cfid::IoError);
  fs::remove_all(dir);
}

TEST_CASE("plan reader: unknown keys ignored, errors with their place") {
  const std::string ok =
      "format: cfid-plan/1\ntask: t\nmodel: abc\nextra: 5\nsteps:\n"
      "  - cf: \"B.v0/A.e3\"\n    t_start: 0.1\n    t_end: 0.2\n    alternatives: [1, 2]\n";
  CHECK(parse_plan(ok, "p.yaml").steps.size() == 1);
  CHECK_THROWS_WITH(parse_plan("format: cfid-plan/2\nsteps: []\n", "p.yaml"),
                    Catch::Contains("p.yaml:1:9") && Catch::Contains("cfid-plan/1"));
  CHECK_THROWS_WITH(parse_plan("format: cfid-plan/1\nsteps:\n  - cf: x\n    t_start: soon\n    t_end: 1\n", "p.yaml"),
                    Catch::Contains("p.yaml:4") && Catch::Contains("t_start"));
  CHECK_THROWS_AS(parse_plan("format: cfid-plan/1\n", "p.yaml"), cfid::InputError);
  // A guard that is a scalar, not a mapping: InputError, not yaml-cpp's BadSubscript (found by
  // fuzz_plan).
  CHECK_THROWS_WITH(parse_plan("format: cfid-plan/1\nsteps:\n  - cf: x\n    t_start: 0.1\n"
                               "    t_end: 0.2\n    guard: 3\n", "p.yaml"),
                    Catch::Contains("p.yaml:6") && Catch::Contains("guard") &&
                        Catch::Contains("expected a mapping"));
}

TEST_CASE("plan: one step for a CF held on both sides of a gap, the gap in `gaps`") {
  // The spec: two consecutive steps never name the same CF. A CF held before and after a
  // stretch without contact (or without input) is one step that lists the stretch.
  const auto m = cfid::test::corner_model_2d();
  std::vector<DecodedStep> steps(3);
  steps[0].cf = 0, steps[0].t_start = 1.0, steps[0].t_end = 2.0, steps[0].samples = 1000;
  steps[0].confidence = 0.9, steps[0].wrench_mean[1] = 4;
  steps[1].cf = 0, steps[1].t_start = 2.5, steps[1].t_end = 3.0, steps[1].samples = 500;
  steps[1].confidence = 0.6, steps[1].wrench_mean[1] = 10;
  steps[2].cf = 1, steps[2].t_start = 3.001, steps[2].t_end = 4.0, steps[2].samples = 1000;
  const Plan plan = make_plan(m, steps, "demo.csv", "viterbi");
  REQUIRE(plan.steps.size() == 2);
  CHECK(plan.steps[0].t_start == 1.0);
  CHECK(plan.steps[0].t_end == 3.0);
  REQUIRE(plan.steps[0].gaps.size() == 1);
  CHECK(plan.steps[0].gaps[0].first == 2.0);
  CHECK(plan.steps[0].gaps[0].second == 2.5);
  CHECK(plan.steps[0].confidence == Approx((0.9 * 1000 + 0.6 * 500) / 1500));  // by samples
  CHECK(plan.steps[0].wrench_mean[1] == Approx((4.0 * 1000 + 10.0 * 500) / 1500));
  CHECK(plan.steps[1].gaps.empty());
  const Plan back = parse_plan(format_plan(plan), "p.yaml");
  REQUIRE(back.steps.size() == 2);
  REQUIRE(back.steps[0].gaps.size() == 1);
  CHECK(back.steps[0].gaps[0].first == Approx(2.0));
  CHECK(back.steps[0].gaps[0].second == Approx(2.5));
  CHECK_THROWS_AS(parse_plan("format: cfid-plan/1\nsteps:\n  - cf: a\n    t_start: 0\n    t_end: 1\n"
                             "    gaps: [[0.5]]\n", "bad.yaml"),
                  cfid::InputError);
}
