// The model builder's similarity switch: auto computes the index in 2D and not in 3D; off
// leaves the gamma matrices empty and everything else as it was; the cache keeps models
// with and without the index apart.
#include <catch2/catch.hpp>

#include <filesystem>
#include <string>
#include <vector>

#include "estimator/model/model_builder.h"
#include "estimator/model/model_cache.h"
#include "estimator/model/task.h"
#include "tests/support/test_paths.h"

using namespace cfid::model;

TEST_CASE("similarity mode: auto is on in 2D and off in 3D; on and off as named") {
  CHECK(similarity_on(SimilarityMode::kAuto, 2));
  CHECK_FALSE(similarity_on(SimilarityMode::kAuto, 3));
  CHECK(similarity_on(SimilarityMode::kOn, 3));
  CHECK_FALSE(similarity_on(SimilarityMode::kOff, 2));
}

TEST_CASE("a model built without the similarity index differs from one with it only there") {
  const Task task = load_task(cfid::test::source_dir() + "/config/tasks/rect_corner_2d.yaml");
  BuildParams on, off;
  off.similarity = SimilarityMode::kOff;
  const Model a = build_model(task, on);
  const Model b = build_model(task, off);
  REQUIRE(a.gamma.rows() == a.n_cf());
  CHECK(b.gamma.size() == 0);
  CHECK(b.gamma_f.size() == 0);
  CHECK(b.gamma_iou.size() == 0);
  REQUIRE(a.n_cf() == b.n_cf());
  for (int c = 0; c < a.n_cf(); ++c) {
    INFO(a.cfs[c].name);
    CHECK(a.cfs[c].name == b.cfs[c].name);
    REQUIRE(a.cfs[c].poses.size() == b.cfs[c].poses.size());
    for (size_t p = 0; p < a.cfs[c].poses.size(); ++p) {
      CHECK(a.cfs[c].poses[p].pose == b.cfs[c].poses[p].pose);
      CHECK(a.cfs[c].poses[p].cone.facets == b.cfs[c].poses[p].cone.facets);
    }
    for (int d = 0; d < a.n_cf(); ++d) CHECK(a.are_neighbours(c, d) == b.are_neighbours(c, d));
  }
}

TEST_CASE("the model cache keeps models with and without the index apart") {
  const std::string dir = cfid::test::build_dir() + "/cache_similarity_test";
  std::filesystem::remove_all(dir);
  const std::string task = cfid::test::source_dir() + "/config/tasks/rect_corner_2d.yaml";
  std::vector<std::string> lines;
  auto progress = [&](const std::string& l) {
    if (l.rfind("model cache:", 0) == 0) lines.push_back(l);
  };
  const Model with = load_or_build_model(task, dir, progress, {}, SimilarityMode::kAuto);
  const Model without = load_or_build_model(task, dir, progress, {}, SimilarityMode::kOff);
  const Model with_again = load_or_build_model(task, dir, progress, {}, SimilarityMode::kOn);
  REQUIRE(lines.size() == 3);
  CHECK(lines[0].find("stored") != std::string::npos);
  CHECK(lines[1].find("stored") != std::string::npos);  // a second file, not the first one
  CHECK(lines[2].find("stored") == std::string::npos);  // auto = on in 2D: the first file
  CHECK(with.hash == with_again.hash);
  CHECK(without.gamma.size() == 0);
  std::filesystem::remove_all(dir);
}
