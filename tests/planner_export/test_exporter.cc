// The exporter's state machine and plan checks, on the bundled 2D model built from its task.
#include <catch2/catch.hpp>

#include <dirent.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <fstream>

#include "common/atomic_file.h"
#include "common/errors.h"
#include "estimator/model/model_builder.h"
#include "estimator/model/model_file.h"
#include "estimator/model/task.h"
#include "plan/check.h"
#include "plan/plan_file.h"
#include "planner_export/exporter.h"
#include "tests/support/test_paths.h"

using namespace cfid;

namespace {

const model::Model& rect_model() {
  static model::Model m = [] {
    model::Model built = model::build_model(
        model::load_task(test::source_dir() + "/config/tasks/rect_corner_2d.yaml"), {});
    model::encode_model_file(built);  // sets the content hash
    return built;
  }();
  return m;
}

std::string temp_dir() {
  char tmpl[] = "/tmp/cfid_exporter_test_XXXXXX";
  REQUIRE(mkdtemp(tmpl) != nullptr);
  return tmpl;
}

int count_files(const std::string& dir) {
  int n = 0;
  if (DIR* d = opendir(dir.c_str())) {
    while (dirent* e = readdir(d)) n += e->d_name[0] != '.';
    closedir(d);
  }
  return n;
}

cfid::cf_path_step_t step(int cf, double t0, double t1, bool final_step = true) {
  cfid::cf_path_step_t s{};
  s.cf = cf;
  s.t_start = t0;
  s.t_end = t1;
  s.confidence = 0.9;
  for (int k = 0; k < 6; ++k) s.wrench_mean[k] = k;
  s.is_final = final_step;
  return s;
}

cfid::cf_path_t path(const std::vector<cfid::cf_path_step_t>& steps, double t_now, double t_last_contact,
                     bool in_contact) {
  static int64_t utime = 1'700'000'000'000'000;  // every path newer than the last
  cfid::cf_path_t p{};
  p.utime = ++utime;
  p.model_hash = rect_model().hash;
  p.decoder = "fixed-lag";
  p.t_now = t_now;
  p.t_last_contact = t_last_contact;
  p.in_contact = in_contact;
  p.steps = steps;
  p.n_steps = static_cast<int>(steps.size());
  return p;
}

// A walk the graph allows: B.v0/A.e3 -> B.e3/A.e3 -> goal.
std::vector<cfid::cf_path_step_t> good_walk(double t0, bool final_steps = true) {
  const auto& m = rect_model();
  int a = m.find_cf("B.v0/A.e3"), b = m.find_cf("B.e3/A.e3"), g = m.find_cf("B.e0/A.e2 + B.e3/A.e3");
  REQUIRE(a >= 0);
  REQUIRE(b >= 0);
  REQUIRE(g >= 0);
  return {step(a, t0, t0 + 1, final_steps), step(b, t0 + 1.001, t0 + 2, final_steps),
          step(g, t0 + 2.001, t0 + 2.5, final_steps)};
}

}  // namespace

TEST_CASE("a plan is written once the demonstration has ended, and it checks") {
  const auto& m = rect_model();
  planner_export::ExporterParams params;
  params.out_dir = temp_dir();
  params.end_after_s = 0.5;
  planner_export::Exporter ex(m, params);
  // In contact, and briefly out of contact: nothing yet.
  CHECK_FALSE(ex.on_path(path(good_walk(1.0), 3.5, 3.5, true)));
  CHECK_FALSE(ex.on_path(path(good_walk(1.0), 3.7, 3.5, false)));
  CHECK(count_files(params.out_dir) == 0);
  auto written = ex.on_path(path(good_walk(1.0), 4.1, 3.5, false));
  REQUIRE(written);
  CHECK(count_files(params.out_dir) == 1);
  plan::Plan plan = plan::read_plan(*written);
  REQUIRE(plan.steps.size() == 3);
  CHECK(plan.steps[0].cf == "B.v0/A.e3");
  CHECK(plan.steps[2].cf == "B.e0/A.e2 + B.e3/A.e3");
  CHECK(plan.model_hash == m.hash);
  CHECK(plan.task == "rect_corner_2d");
  CHECK(plan::check_plan(plan, m).empty());
  // The same path again does not make a second plan.
  CHECK_FALSE(ex.on_path(path(good_walk(1.0), 4.5, 3.5, false)));
}

TEST_CASE("waits for final steps unless the end is explicit; never overwrites") {
  const auto& m = rect_model();
  planner_export::ExporterParams params;
  params.out_dir = temp_dir();
  params.end_after_s = 0.5;
  planner_export::Exporter ex(m, params);
  CHECK_FALSE(ex.on_path(path(good_walk(1.0, false), 5.0, 3.5, false)));
  auto first = ex.flush();
  REQUIRE(first);
  // A second demonstration later on the same clock: a second file, the first intact.
  std::string before = read_file(*first);
  auto second_walk = good_walk(10.0);
  auto all = good_walk(1.0);
  all.insert(all.end(), second_walk.begin(), second_walk.end());
  auto second = ex.on_path(path(all, 14.0, 12.5, false));
  REQUIRE(second);
  CHECK(*second != *first);
  CHECK(read_file(*first) == before);
  CHECK(count_files(params.out_dir) == 2);
  CHECK(plan::read_plan(*second).steps.size() == 3);
  CHECK(plan::read_plan(*second).steps[0].t_start == Approx(10.0));
}

TEST_CASE("paths of another model and malformed paths are counted and skipped") {
  const auto& m = rect_model();
  planner_export::ExporterParams params;
  params.out_dir = temp_dir();
  planner_export::Exporter ex(m, params);
  auto foreign = path(good_walk(1.0), 9, 3, false);
  foreign.model_hash = std::string(64, 'a');
  CHECK_FALSE(ex.on_path(foreign));
  CHECK(ex.counters().foreign_model_paths == 1);
  auto bad = path({step(m.n_cf() + 3, 0, 1)}, 9, 3, false);
  CHECK_FALSE(ex.on_path(bad));
  auto backwards = path({step(0, 2, 3), step(1, 1, 1.5)}, 9, 3, false);
  CHECK_FALSE(ex.on_path(backwards));
  CHECK(ex.counters().malformed_paths == 2);
  CHECK_FALSE(ex.flush());
  CHECK(count_files(params.out_dir) == 0);
}

TEST_CASE("plan check finds unknown CFs, non-edges, repeats and time errors") {
  const auto& m = rect_model();
  plan::Plan plan;
  plan.task = m.task.name;
  plan.model_hash = m.hash;
  auto add = [&](const std::string& cf, double t0, double t1) {
    plan::Step s;
    s.cf = cf;
    s.t_start = t0;
    s.t_end = t1;
    plan.steps.push_back(s);
  };
  // B.v0/A.e2 and B.v0/A.e3 share no sub-contact: no edge, unless no contact lies between.
  REQUIRE_FALSE(m.are_neighbours(m.find_cf("B.v0/A.e2"), m.find_cf("B.v0/A.e3")));
  add("B.v0/A.e2", 0, 1);
  add("B.v0/A.e3", 1.0005, 2);
  CHECK(plan::check_plan(plan, m).size() == 1);
  plan.steps[1].t_start = 1.5;  // half a second of no contact between them
  CHECK(plan::check_plan(plan, m).empty());
  add("B.v0/A.e3", 2.0005, 3);
  add("B.nope/A.e9", 3, 4);
  add("B.e3/A.e3", 3.5, 3.2);
  auto problems = plan::check_plan(plan, m);
  CHECK(problems.size() >= 3);
  plan.model_hash = "0123";
  CHECK(plan::check_plan(plan, m).size() > problems.size());

  // Gaps must lie inside their step, in order.
  plan.model_hash = m.hash;
  plan.steps.resize(1);
  plan.steps[0].gaps = {{0.2, 0.4}, {0.5, 0.9}};
  CHECK(plan::check_plan(plan, m).empty());
  plan.steps[0].gaps = {{0.5, 0.9}, {0.2, 0.4}};
  CHECK(plan::check_plan(plan, m).size() == 1);
  plan.steps[0].gaps = {{0.8, 1.2}};
  CHECK(plan::check_plan(plan, m).size() == 1);
}

TEST_CASE("write_new_file_atomically refuses to overwrite") {
  std::string dir = temp_dir();
  std::string p = dir + "/plan.yaml";
  write_new_file_atomically(p, "first\n");
  CHECK_THROWS_AS(write_new_file_atomically(p, "second\n"), IoError);
  CHECK(read_file(p) == "first\n");
  CHECK(count_files(dir) == 1);  // no temporary left behind
}

TEST_CASE("a killed exporter's temporaries are removed at start, live ones and plans kept") {
  const auto& m = rect_model();
  planner_export::ExporterParams p;
  p.out_dir = (std::filesystem::temp_directory_path() / ("cfid-orphans-" + std::to_string(::getpid()))).string();
  std::filesystem::create_directories(p.out_dir);
  // A PID that cannot exist (above the kernel's pid_max), our own (alive), and a plan.
  const std::string dead = p.out_dir + "/t_1.yaml.tmp.99999999";
  const std::string alive = p.out_dir + "/t_2.yaml.tmp." + std::to_string(::getpid());
  const std::string plan = p.out_dir + "/t_3.yaml";
  for (const auto& f : {dead, alive, plan}) std::ofstream(f) << "x";
  planner_export::Exporter e(m, p);
  CHECK(e.removed_temporaries() == std::vector<std::string>{dead});
  CHECK_FALSE(std::filesystem::exists(dead));
  CHECK(std::filesystem::exists(alive));
  CHECK(std::filesystem::exists(plan));
  std::filesystem::remove_all(p.out_dir);
}

namespace {

std::vector<uint8_t> encoded(const cfid::cf_path_t& p) {
  std::vector<uint8_t> b(static_cast<size_t>(p.getEncodedSize()));
  p.encode(b.data(), 0, static_cast<int>(b.size()));
  return b;
}

}  // namespace

TEST_CASE("malformed CF_PATH bytes are counted and skipped, and the pending plan is kept") {
  const auto& m = rect_model();
  planner_export::ExporterParams params;
  params.out_dir = temp_dir();
  params.end_after_s = 0.5;
  planner_export::Exporter ex(m, params);
  // A good path in contact: pending.
  const auto good = path(good_walk(1.0, false), 3.5, 3.5, true);
  std::vector<uint8_t> b = encoded(good);
  CHECK_FALSE(ex.on_path_message(b.data(), b.size(), good.utime, "CF_PATH"));
  // The same path with its model_hash length set to 0 (LCM's decoder throws on it), a
  // negative n_steps, a count of 2^31 - 1, and the message cut short.
  const size_t hash_len_at = 16;
  const size_t n_steps_at = b.size() - 4 - static_cast<size_t>(good.n_steps) * 77;
  for (auto [at, value] : {std::pair<size_t, uint32_t>{hash_len_at, 0}, {n_steps_at, 0xffffffffu},
                           {n_steps_at, 0x7fffffffu}}) {
    std::vector<uint8_t> bad = b;
    for (int i = 0; i < 4; ++i) bad[at + i] = static_cast<uint8_t>(value >> (24 - 8 * i));
    REQUIRE_NOTHROW(ex.on_path_message(bad.data(), bad.size(), good.utime, "CF_PATH"));
  }
  REQUIRE_NOTHROW(ex.on_path_message(b.data(), b.size() / 2, good.utime, "CF_PATH"));
  CHECK(ex.counters().malformed_messages == 4);
  CHECK(ex.counters().last_error.find("CF_PATH: cfid.cf_path_t: ") == 0);
  auto written = ex.flush();
  REQUIRE(written);
  CHECK(plan::check_plan(plan::read_plan(*written), m).empty());
}

TEST_CASE("CF_PATH values an executor cannot trust are refused; the decoder name is a known word") {
  const auto& m = rect_model();
  planner_export::ExporterParams params;
  params.out_dir = temp_dir();
  planner_export::Exporter ex(m, params);
  auto bad_confidence = path(good_walk(1.0), 9, 3, false);
  bad_confidence.steps[1].confidence = 1.5;
  auto nan_wrench = path(good_walk(1.0), 9, 3, false);
  nan_wrench.steps[0].wrench_mean[2] = std::nan("");
  auto huge_wrench = path(good_walk(1.0), 9, 3, false);
  huge_wrench.steps[0].wrench_mean[0] = 1e300;
  auto inf_time = path(good_walk(1.0), 9, 3, false);
  inf_time.steps[2].t_end = INFINITY;
  auto reversed = path(good_walk(1.0), 9, 3, false);
  reversed.steps[0].t_end = reversed.steps[0].t_start - 0.5;
  auto huge_time = path(good_walk(1e12), 1e12 + 9, 1e12 + 3, false);
  auto nan_now = path(good_walk(1.0), std::nan(""), 3, false);
  auto decoder = path(good_walk(1.0), 9, 3, false);
  decoder.decoder = "viterbi\n<script>";
  for (const auto* p : {&bad_confidence, &nan_wrench, &huge_wrench, &inf_time, &reversed, &huge_time,
                        &nan_now, &decoder})
    CHECK_FALSE(ex.on_path(*p));
  CHECK(ex.counters().malformed_paths == 8);
  CHECK_FALSE(ex.flush());
  CHECK(count_files(params.out_dir) == 0);
}

TEST_CASE("a CF_PATH whose utime does not increase, or lies far ahead, is counted and skipped") {
  const auto& m = rect_model();
  planner_export::ExporterParams params;
  params.out_dir = temp_dir();
  params.end_after_s = 0.5;
  planner_export::Exporter ex(m, params);
  auto first = path(good_walk(1.0, false), 3.5, 3.5, true);
  const int64_t now = first.utime;
  CHECK_FALSE(ex.on_path(first, now));
  // A replayed older path, one with the same utime, and one from far in the future (which
  // would otherwise shut out every real path after it).
  auto older = path(good_walk(1.0), 9, 3, false);
  older.utime = first.utime - 10;
  auto same = older;
  same.utime = first.utime;
  auto future = older;
  future.utime = INT64_MAX;
  for (const auto* p : {&older, &same, &future}) CHECK_FALSE(ex.on_path(*p, now));
  CHECK(ex.counters().out_of_order_messages == 3);
  // The next real path is taken and ends the demonstration.
  auto last = path(good_walk(1.0), 9, 3, false);
  auto written = ex.on_path(last, last.utime);
  REQUIRE(written);
}

TEST_CASE("plan file names cannot leave out_dir") {
  using planner_export::file_name_of_task;
  CHECK(file_name_of_task("rect_corner_2d") == "rect_corner_2d");
  CHECK(file_name_of_task("../x") == "_x");
  CHECK(file_name_of_task("../../etc/passwd") == "_.._etc_passwd");
  CHECK(file_name_of_task("a/b") == "a_b");
  CHECK(file_name_of_task(std::string("t\x01\n\x7f", 4)) == "t___");
  CHECK(file_name_of_task("") == "plan");
  CHECK(file_name_of_task("..") == "plan");
  CHECK(file_name_of_task(std::string(300, 'a')).size() == 64);
  // A model whose task is named to escape: the plan lands inside out_dir.
  model::Model evil = rect_model();
  evil.task.name = "../../escaped";
  planner_export::ExporterParams params;
  params.out_dir = temp_dir() + "/plans";
  planner_export::Exporter ex(evil, params);
  auto p = path(good_walk(1.0), 9, 3, false);
  p.model_hash = evil.hash;
  auto written = ex.on_path(p);
  REQUIRE(written);
  CHECK(std::filesystem::path(*written).parent_path() == params.out_dir);
  CHECK(count_files(params.out_dir) == 1);
}

TEST_CASE("plan check refuses NaN, Inf, absurd magnitudes, confidences outside [0, 1], control bytes") {
  const auto& m = rect_model();
  planner_export::ExporterParams params;
  params.out_dir = temp_dir();
  planner_export::Exporter ex(m, params);
  auto written = ex.on_path(path(good_walk(1.0), 9, 3, false));
  REQUIRE(written);
  const plan::Plan good = plan::read_plan(*written);
  REQUIRE(plan::check_plan(good, m).empty());
  auto refused = [&](const std::function<void(plan::Plan&)>& change, const std::string& words) {
    plan::Plan p = good;
    change(p);
    INFO(words);
    // In memory, as an executor that builds plans itself checks them: the problem named.
    const auto problems = plan::check_plan(p, m);
    CHECK(std::count_if(problems.begin(), problems.end(),
                        [&](const std::string& s) { return s.find(words) != std::string::npos; }) >= 1);
    // Through the file, as an executor reads it: refused by the reader (NaN is written as
    // 'nan', which is no YAML number: "p.yaml:10:14: ... expected a number") or the check.
    bool file_refused = false;
    try {
      file_refused = !plan::check_plan(plan::parse_plan(plan::format_plan(p), "p.yaml"), m).empty();
    } catch (const InputError&) {
      file_refused = true;
    }
    CHECK(file_refused);
  };
  refused([](plan::Plan& p) { p.steps[0].t_start = std::nan(""); }, "NaN or infinite");
  refused([](plan::Plan& p) { p.steps[1].t_end = INFINITY; }, "NaN or infinite");
  refused([](plan::Plan& p) { p.steps[0].wrench_mean[3] = std::nan(""); }, "wrench_mean[3] is NaN");
  refused([](plan::Plan& p) { p.steps[0].wrench_mean[0] = 1e300; }, "wrench_mean[0]");
  refused([](plan::Plan& p) { p.steps[2].t_end = 1e15; }, "beyond");
  refused([](plan::Plan& p) { p.steps[1].confidence = 1.5; }, "outside [0, 1]");
  refused([](plan::Plan& p) { p.steps[1].confidence = -0.1; }, "outside [0, 1]");
  refused([](plan::Plan& p) { p.source = "demo\x07.csv"; }, "source: control byte 0x07");
  refused([](plan::Plan& p) { p.method = "fixed-lag\r\n"; }, "method: control byte 0x0d");
  refused([](plan::Plan& p) { p.steps[0].cf = p.steps[0].cf + "\x1b"; }, "cf: control byte 0x1b");
  // Guards against the model.
  refused([](plan::Plan& p) { p.steps[0].guard.cf_index = p.steps[1].guard.cf_index; }, "cf_index");
  refused([](plan::Plan& p) { p.steps[0].guard.dim = 6; }, "dim 6");
  refused([](plan::Plan& p) { p.steps[0].guard.facets(0, 0) += 0.5; }, "facets row 0 differs");
  // YAML's own spellings of NaN and infinity are numbers to the reader: the check refuses them.
  std::string text = plan::format_plan(good);
  const size_t at = text.find("confidence: ");
  REQUIRE(at != std::string::npos);
  for (const char* v : {".nan", ".inf", "-.inf"}) {
    std::string t = text;
    t.replace(at, t.find('\n', at) - at, std::string("confidence: ") + v);
    bool refused_it = false;
    try {
      refused_it = !plan::check_plan(plan::parse_plan(t, "p.yaml"), m).empty();
    } catch (const InputError&) {
      refused_it = true;
    }
    CHECK(refused_it);
  }
  refused([](plan::Plan& p) {
    p.steps[1].guard.facets.conservativeResize(p.steps[1].guard.facets.rows() - 1, Eigen::NoChange);
  }, "facets: ");
}
