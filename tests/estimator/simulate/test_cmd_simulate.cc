// `cfid simulate` as a user runs it: files written, refusals with exit 2 naming the step.
#include <catch2/catch.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "common/atomic_file.h"
#include "common/demo_csv.h"
#include "estimator/model/model_file.h"
#include "tests/support/sim_test_models.h"
#include "tests/support/test_paths.h"

using namespace cfid;

namespace {

struct Run {
  int code = -1;
  std::string out, err;
};

std::string temp_dir() {
  char tmpl[] = "/tmp/cfid_sim_XXXXXX";
  REQUIRE(mkdtemp(tmpl) != nullptr);
  return tmpl;
}

// Runs `cfid simulate ARGS` (each argument single-quoted), capturing stdout and stderr.
Run cfid_simulate(const std::string& dir, const std::vector<std::string>& args) {
  std::string cmd = "'" + test::bin_dir() + "/cfid' simulate";
  for (const auto& a : args) cmd += " '" + a + "'";
  cmd += " >'" + dir + "/stdout' 2>'" + dir + "/stderr'";
  Run r;
  const int status = std::system(cmd.c_str());
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = read_file(dir + "/stdout");
  r.err = read_file(dir + "/stderr");
  return r;
}

bool exists(const std::string& path) { return access(path.c_str(), F_OK) == 0; }

std::string model_file(const std::string& dir) {
  auto m = test::corner_model_2d();
  const std::string path = dir + "/corner.cfm";
  model::save_model(m, path);
  return path;
}

}  // namespace

TEST_CASE("cfid simulate writes the demonstration, its labels and truth.json") {
  const std::string dir = temp_dir();
  const std::string model = model_file(dir);
  const Run r = cfid_simulate(dir, {"--model", model, "--sequence", "B.v0/A.e0;B.e0/A.e0;none;B.v2/A.e1",
                                    "--out", dir + "/demo.csv", "--labels", dir + "/truth.csv",
                                    "--seed", "3"});
  INFO(r.err);
  REQUIRE(r.code == 0);
  const auto samples = read_demo_csv(dir + "/demo.csv");  // the spec's reader accepts it
  const auto labels = read_labels_csv(dir + "/truth.csv");
  REQUIRE(samples.size() == labels.size());
  REQUIRE(samples.size() > 2000);
  for (size_t i = 0; i < samples.size(); ++i) REQUIRE(samples[i].t == Approx(labels[i].t));
  std::vector<std::string> runs;
  for (const auto& l : labels)
    if (runs.empty() || runs.back() != l.cf) runs.push_back(l.cf);
  CHECK(runs == std::vector<std::string>{"none", "B.v0/A.e0", "B.e0/A.e0", "none", "B.v2/A.e1", "none"});
  const std::string json = read_file(dir + "/demo.truth.json");
  CHECK(json.find("\"B.v2/A.e1\"") != std::string::npos);
  CHECK(json.find("cfid-truth/1") != std::string::npos);

  // Same seed, same file; another seed, another file.
  const Run again = cfid_simulate(dir, {"--model", model, "--sequence", "B.v0/A.e0;B.e0/A.e0;none;B.v2/A.e1",
                                        "--out", dir + "/again.csv", "--seed", "3"});
  REQUIRE(again.code == 0);
  CHECK(read_file(dir + "/again.csv") == read_file(dir + "/demo.csv"));
  CHECK(exists(dir + "/again.labels.csv"));
  CHECK(exists(dir + "/again.truth.json"));
}

TEST_CASE("cfid simulate refuses a step that is not a graph transition, writing nothing") {
  const std::string dir = temp_dir();
  const std::string model = model_file(dir);
  const Run r = cfid_simulate(dir, {"--model", model, "--sequence", "B.v0/A.e0;B.e0/A.e0 + B.v1/A.e1",
                                    "--out", dir + "/bad.csv"});
  CHECK(r.code == 2);
  CHECK(r.err.find("step 2 (B.v0/A.e0 -> B.e0/A.e0 + B.v1/A.e1): not a graph transition") !=
        std::string::npos);
  CHECK_FALSE(exists(dir + "/bad.csv"));
  CHECK_FALSE(exists(dir + "/bad.labels.csv"));

  const Run unknown = cfid_simulate(dir, {"--model", model, "--sequence", "B.v7/A.e0", "--out", dir + "/bad.csv"});
  CHECK(unknown.code == 2);
  CHECK(unknown.err.find("unknown CF 'B.v7/A.e0'") != std::string::npos);

  const Run no_model = cfid_simulate(dir, {"--model", dir + "/missing.cfm", "--sequence", "B.v0/A.e0",
                                           "--out", dir + "/bad.csv"});
  CHECK(no_model.code == 2);
  CHECK(no_model.err.find("missing.cfm") != std::string::npos);

  const Run both = cfid_simulate(dir, {"--model", model, "--sequence", "B.v0/A.e0", "--random", "2",
                                       "--out", dir + "/bad.csv"});
  CHECK(both.code == 2);
  CHECK_FALSE(exists(dir + "/bad.csv"));
}

TEST_CASE("cfid simulate --random N writes N indexed walks through the graph") {
  const std::string dir = temp_dir();
  const std::string model = model_file(dir);
  const Run r = cfid_simulate(dir, {"--model", model, "--random", "3", "--out", dir + "/walk.csv", "--seed", "10"});
  INFO(r.err);
  REQUIRE(r.code == 0);
  const auto m = test::corner_model_2d();
  for (const char* idx : {"000", "001", "002"}) {
    const std::string base = dir + "/walk_" + idx;
    REQUIRE(exists(base + ".csv"));
    REQUIRE(exists(base + ".truth.json"));
    const auto labels = read_labels_csv(base + ".labels.csv");
    // Consecutive CFs in contact (no gap between them) are graph neighbours.
    std::string prev = "none";
    for (const auto& l : labels) {
      if (l.cf != prev && prev != "none" && l.cf != "none") {
        INFO(prev << " -> " << l.cf);
        CHECK(m.are_neighbours(m.find_cf(prev), m.find_cf(l.cf)));
      }
      prev = l.cf;
    }
  }
  CHECK_FALSE(exists(dir + "/walk_003.csv"));
}
