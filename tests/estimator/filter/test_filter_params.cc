// FilterParams from YAML: defaults, every key, and errors that name the file, line and key.
#include <catch2/catch.hpp>

#include <fstream>
#include <string>

#include "common/errors.h"
#include "common/yaml_params.h"
#include "estimator/filter/filter_params.h"
#include "estimator/filter/filter_params_yaml.h"
#include "tests/support/test_paths.h"

using namespace cfid::filter;

namespace {
FilterParams parse(const std::string& text) {
  return parse_filter_params(cfid::yaml::load_string(text, "est.yaml"), "est.yaml");
}
std::string error_of(const std::string& text) {
  try {
    parse(text);
  } catch (const cfid::InputError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST_CASE("filter params: keys are read") {
  const FilterParams p = parse(
      "filter:\n  particles: 2000\n  seed: 18446744073709551615\n  p_stay: 0.9\n"
      "  p_neighbour: 0.09\n  p_through_none: 0.01\n  measurement: paper\n"
      "  resampling: stratified\n  memory_budget: 2MiB\n  use_resulting_cone: true\n");
  CHECK(p.particles == 2000);
  CHECK(p.seed == 18446744073709551615ull);
  CHECK(p.measurement == MeasurementModel::kPaper);
  CHECK(p.resampling == Resampling::kStratified);
  CHECK(p.memory_budget == 2u * 1024 * 1024);
  CHECK(p.use_resulting_cone);
  const FilterParams q = parse(
      "filter:\n  p_relocate: 0.0001\n  through_none_pose: uniform\n  neighbour_pose: uniform\n");
  CHECK(q.p_relocate == 0.0001);
  CHECK(parse("filter:\n  onset_multi_contact: 0.25\n").onset_multi_contact == 0.25);
  CHECK(q.through_none_pose == NeighbourPose::kUniform);
  CHECK(q.neighbour_pose == NeighbourPose::kUniform);
  CHECK(FilterParams().through_none_pose == NeighbourPose::kNearest);
  const FilterParams g =
      parse("filter:\n  grip_sigma_position: 0.003\n  grip_sigma_rotation: 0.02\n"
            "  grip_force: 6\n");
  CHECK(g.grip_sigma_position == 0.003);
  CHECK(g.grip_sigma_rotation == 0.02);
  CHECK(g.grip_force == 6);
  CHECK(FilterParams().grip_sigma_position == 0);  // the grip is known unless told
}

TEST_CASE("filter params: errors name file, line and key") {
  CHECK_THAT(error_of("filter:\n  particles: 10\n  partcles: 5\n"),
             Catch::Contains("est.yaml:3:3") && Catch::Contains("partcles"));
  CHECK_THAT(error_of("filter:\n  measurement: exact\n"),
             Catch::Contains("est.yaml:2:16") && Catch::Contains("noise_aware"));
  CHECK_THAT(error_of("filter:\n  memory_budget: lots\n"), Catch::Contains("filter.memory_budget"));
  CHECK_THAT(error_of("filter:\n  seed: -3\n"), Catch::Contains("filter.seed"));
  // A key given twice is refused (yaml-cpp would quietly use one of the two).
  CHECK_THAT(error_of("filter:\n  particles: 10\n  particles: 20\n"),
             Catch::Contains("est.yaml:3:3") && Catch::Contains("given twice") &&
                 Catch::Contains("first at line 2"));
  // A list or a mapping as a key is an InputError, not yaml-cpp's BadConversion (found by
  // fuzz_task and fuzz_params: every params file and task goes through check_keys).
  CHECK_THAT(error_of("filter:\n  [1, 2]: 3\n"),
             Catch::Contains("est.yaml:2:3") && Catch::Contains("plain name"));
  CHECK_THAT(error_of("filter:\n  {a: 1}: 2\n"), Catch::Contains("plain name"));
}

TEST_CASE("filter params: validated as a whole, every problem listed") {
  const std::string e = error_of("filter:\n  particles: 0\n  p_stay: 0.5\n  sigma_force: -1\n");
  CHECK_THAT(e, Catch::Contains("filter.particles") && Catch::Contains("must sum to 1") &&
                    Catch::Contains("filter.sigma_force"));
  FilterParams p;
  p.resample_threshold = 1.5;
  CHECK_THROWS_AS(validate(p), cfid::InputError);
  // The onset weight is a probability ratio: 0 would make some CFs unreachable from free space.
  CHECK_THAT(error_of("filter:\n  onset_multi_contact: 0\n"),
             Catch::Contains("filter.onset_multi_contact"));
  CHECK_THAT(error_of("filter:\n  onset_multi_contact: 1.5\n"),
             Catch::Contains("filter.onset_multi_contact"));
  // p_relocate is a part of p_through_none.
  CHECK_THAT(error_of("filter:\n  p_through_none: 0.001\n  p_stay: 0.995\n  p_relocate: 0.01\n"),
             Catch::Contains("filter.p_relocate") && Catch::Contains("p_through_none"));
  CHECK_THAT(error_of("filter:\n  grip_sigma_position: 0.5\n  grip_sigma_rotation: -0.1\n"
                      "  grip_force: 0\n"),
             Catch::Contains("filter.grip_sigma_position") &&
                 Catch::Contains("filter.grip_sigma_rotation") && Catch::Contains("filter.grip_force"));
  CHECK_THAT(error_of("filter:\n  through_none_pose: far\n"),
             Catch::Contains("est.yaml:2:22") && Catch::Contains("nearest, uniform"));
}

TEST_CASE("the shipped config/estimator.yaml loads") {
  const FilterParams p = load_filter_params(cfid::test::source_dir() + "/config/estimator.yaml");
  CHECK(p.particles >= 1);
}
