// The exporter loses nothing (issue 13): demonstrations end whatever the decoder's lag and
// the input's rate; re-published paths add nothing twice; write errors (disk full, read-only,
// permission, link(2) refused) keep the plan in memory and retry it; the state survives a
// restart; a restarted estimator gives an explicitly truncated plan; a demonstration longer
// than the path window is whole, and one whose steps never arrived says so.
//
// The write errors are real failures of the calls atomic_file.cc makes: this binary defines
// link, renameat2, open and write itself (an executable's definitions come before libc's), and
// they fail with the errno a test sets, for paths under the test's directory only.
#include <catch2/catch.hpp>

#include <dirent.h>
#include <dlfcn.h>
#include <fcntl.h>
#include <stdarg.h>
#include <stdio.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstring>
#include <string>
#include <thread>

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

namespace fault {
std::atomic<int> link_errno{0}, rename2_errno{0}, open_errno{0}, write_errno{0};
std::atomic<int> link_calls{0}, rename2_calls{0}, open_excl_calls{0};
std::string under;  // only paths starting with this fail
bool applies(const char* path) { return !under.empty() && std::strncmp(path, under.c_str(), under.size()) == 0; }
void clear() {
  link_errno = rename2_errno = open_errno = write_errno = 0;
  link_calls = rename2_calls = open_excl_calls = 0;
}
}  // namespace fault

extern "C" {
int link(const char* from, const char* to) noexcept {
  using Fn = int (*)(const char*, const char*);
  static Fn real = reinterpret_cast<Fn>(dlsym(RTLD_NEXT, "link"));
  if (fault::applies(to)) {
    ++fault::link_calls;
    if (int e = fault::link_errno.load()) {
      errno = e;
      return -1;
    }
  }
  return real(from, to);
}
int renameat2(int olddirfd, const char* from, int newdirfd, const char* to, unsigned int flags) noexcept {
  using Fn = int (*)(int, const char*, int, const char*, unsigned int);
  static Fn real = reinterpret_cast<Fn>(dlsym(RTLD_NEXT, "renameat2"));
  if (fault::applies(to)) {
    ++fault::rename2_calls;
    if (int e = fault::rename2_errno.load()) {
      errno = e;
      return -1;
    }
  }
  return real(olddirfd, from, newdirfd, to, flags);
}
int open(const char* path, int flags, ...) {
  using Fn = int (*)(const char*, int, ...);
  static Fn real = reinterpret_cast<Fn>(dlsym(RTLD_NEXT, "open"));
  mode_t mode = 0;
  if (flags & O_CREAT) {
    va_list ap;
    va_start(ap, flags);
    mode = static_cast<mode_t>(va_arg(ap, int));
    va_end(ap);
  }
  if (fault::applies(path) && (flags & O_CREAT)) {
    if (flags & O_EXCL) ++fault::open_excl_calls;
    if (int e = fault::open_errno.load()) {
      errno = e;
      return -1;
    }
  }
  return real(path, flags, mode);
}
ssize_t write(int fd, const void* buf, size_t n) {
  using Fn = ssize_t (*)(int, const void*, size_t);
  static Fn real = reinterpret_cast<Fn>(dlsym(RTLD_NEXT, "write"));
  if (fd > 2 && !fault::under.empty()) {
    if (int e = fault::write_errno.load()) {
      errno = e;
      return -1;
    }
  }
  return real(fd, buf, n);
}
}

namespace {

const model::Model& rect_model() {
  static model::Model m = [] {
    model::Model built = model::build_model(
        model::load_task(test::source_dir() + "/config/tasks/rect_corner_2d.yaml"), {});
    model::encode_model_file(built);
    return built;
  }();
  return m;
}

std::string temp_dir() {
  char tmpl[] = "/tmp/cfid_exporter_nothing_lost_XXXXXX";
  REQUIRE(mkdtemp(tmpl) != nullptr);
  return tmpl;
}

int count_plans(const std::string& dir) {
  int n = 0;
  if (DIR* d = opendir(dir.c_str())) {
    while (dirent* e = readdir(d)) {
      const std::string name = e->d_name;
      n += name[0] != '.' && name.size() > 5 && name.substr(name.size() - 5) == ".yaml";
    }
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

int64_t next_utime() {
  static int64_t utime = 1'700'000'000'000'000;
  return ++utime;
}

cfid::cf_path_t path(const std::vector<cfid::cf_path_step_t>& steps, double t_now, double t_last_contact,
                     bool in_contact, int64_t run_id = 7, int64_t first_step = 0) {
  cfid::cf_path_t p{};
  p.utime = next_utime();
  p.model_hash = rect_model().hash;
  p.decoder = "fixed-lag";
  p.t_now = t_now;
  p.t_last_contact = t_last_contact;
  p.in_contact = in_contact;
  p.run_id = run_id;
  p.first_step = first_step;
  p.steps = steps;
  p.n_steps = static_cast<int>(steps.size());
  return p;
}

// B.v0/A.e3 -> B.e3/A.e3 -> goal, from t0 to t0 + 2.5.
std::vector<cfid::cf_path_step_t> walk(double t0, bool final_steps = true) {
  const auto& m = rect_model();
  const int a = m.find_cf("B.v0/A.e3"), b = m.find_cf("B.e3/A.e3"), g = m.find_cf("B.e0/A.e2 + B.e3/A.e3");
  REQUIRE((a >= 0 && b >= 0 && g >= 0));
  return {step(a, t0, t0 + 1, final_steps), step(b, t0 + 1.001, t0 + 2, final_steps),
          step(g, t0 + 2.001, t0 + 2.5, final_steps)};
}

std::vector<cfid::cf_path_step_t> concat(std::vector<cfid::cf_path_step_t> a,
                                         const std::vector<cfid::cf_path_step_t>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

void check_plan_file(const std::string& file) {
  const plan::Plan p = plan::read_plan(file);
  const auto problems = plan::check_plan(p, rect_model());
  INFO(file << ": " << (problems.empty() ? "" : problems[0]));
  CHECK(problems.empty());
}

struct FaultScope {
  explicit FaultScope(const std::string& dir) { fault::under = dir; }
  ~FaultScope() {
    fault::clear();
    fault::under.clear();
  }
};

}  // namespace

TEST_CASE("a demonstration ends after end_after_s without contact, longer than the decoder's lag") {
  // end_after_s 2 with a decoder lag of 0.5 s: the steps are final long before the end, and
  // the re-published path (t_now advancing) ends it; today's exporter needed end_after <= lag.
  planner_export::ExporterParams params;
  params.out_dir = temp_dir();
  params.end_after_s = 2.0;
  planner_export::Exporter ex(rect_model(), params);
  const auto demo = walk(1.0);  // contact ends at 3.5
  for (double t_now = 3.6; t_now < 5.45; t_now += 0.5) CHECK_FALSE(ex.on_path(path(demo, t_now, 3.5, false)));
  auto written = ex.on_path(path(demo, 5.6, 3.5, false));
  REQUIRE(written);
  check_plan_file(*written);
  // The same path re-published again and again: nothing more.
  for (double t_now = 6.0; t_now < 9; t_now += 0.5) CHECK_FALSE(ex.on_path(path(demo, t_now, 3.5, false)));
  CHECK(ex.counters().plans_written == 1);
}

TEST_CASE("a demonstration ends when the input stopped after the contact, on the receipt clock") {
  // The sensor stopped 0.2 s after the contact ended: t_now stands still while the estimator
  // keeps re-publishing (and, after its decoder's lag, makes the steps final); end_after_s
  // of receipt time after the contact the plan is written.
  planner_export::ExporterParams params;
  params.out_dir = temp_dir();
  params.end_after_s = 1.0;
  planner_export::Exporter ex(rect_model(), params);
  const int64_t r0 = 1'700'000'100'000'000;
  CHECK_FALSE(ex.on_path(path(walk(1.0, false), 3.7, 3.5, false), r0));
  CHECK_FALSE(ex.on_path(path(walk(1.0, false), 3.7, 3.5, false), r0 + 500'000));
  // Ended, but not final yet: waited for.
  CHECK_FALSE(ex.on_path(path(walk(1.0, false), 3.7, 3.5, false), r0 + 1'000'000));
  CHECK(count_plans(params.out_dir) == 0);
  auto written = ex.on_path(path(walk(1.0, true), 3.7, 3.5, false), r0 + 1'500'000);
  REQUIRE(written);
  check_plan_file(*written);
  CHECK(plan::read_plan(*written).truncated.empty());
}

TEST_CASE("a slow sensor: steps not final are waited for, and the end comes on the demonstration clock") {
  planner_export::ExporterParams params;
  params.out_dir = temp_dir();
  params.end_after_s = 1.0;
  planner_export::Exporter ex(rect_model(), params);
  const int64_t r0 = 1'700'000'200'000'000;
  // 2 Hz input, re-published at 4 Hz: t_now stands still for 0.25 s between samples.
  CHECK_FALSE(ex.on_path(path(walk(1.0, false), 3.5, 3.5, false), r0));
  CHECK_FALSE(ex.on_path(path(walk(1.0, false), 3.5, 3.5, false), r0 + 250'000));
  CHECK_FALSE(ex.on_path(path(walk(1.0, false), 4.0, 3.5, false), r0 + 500'000));
  CHECK_FALSE(ex.on_path(path(walk(1.0, false), 4.0, 3.5, false), r0 + 750'000));
  // 0.5 s on the demonstration clock and 0.5 s since its last sample: ended, but the input
  // has not stopped for end_after_s and the steps are not final yet: waited for.
  CHECK_FALSE(ex.on_path(path(walk(1.0, false), 4.0, 3.5, false), r0 + 1'000'000));
  CHECK(count_plans(params.out_dir) == 0);
  auto written = ex.on_path(path(walk(1.0, true), 4.5, 3.5, false), r0 + 1'250'000);
  REQUIRE(written);
  check_plan_file(*written);
}

TEST_CASE("a lost final CF_PATH is recovered from the next re-published one") {
  planner_export::ExporterParams params;
  params.out_dir = temp_dir();
  params.end_after_s = 0.5;
  planner_export::Exporter ex(rect_model(), params);
  CHECK_FALSE(ex.on_path(path(walk(1.0, false), 3.5, 3.5, true)));
  // The message that made the steps final was lost; the refresh half a second later has them.
  auto written = ex.on_path(path(walk(1.0, true), 4.6, 3.5, false));
  REQUIRE(written);
  CHECK(plan::read_plan(*written).steps.size() == 3);
}

TEST_CASE("two demonstrations pending at once get a plan each") {
  planner_export::ExporterParams params;
  params.out_dir = temp_dir();
  params.end_after_s = 1.0;
  planner_export::Exporter ex(rect_model(), params);
  // The first ended (2.5 s without contact), but no message said so before the second began
  // (all lost): it is its own plan at once; the second is another at the flush.
  auto first = ex.on_path(path(concat(walk(1.0), walk(6.0, false)), 8.0, 8.0, true));
  REQUIRE(first);
  CHECK(ex.written().size() == 1);
  ex.flush();
  REQUIRE(ex.written().size() == 2);
  CHECK(plan::read_plan(ex.written()[0]).steps.back().t_end == Approx(3.5));
  CHECK(plan::read_plan(ex.written()[1]).steps.front().t_start == Approx(6.0));
  for (const auto& w : ex.written()) check_plan_file(w);
  // The second was ended by the flush before its steps were final: its plan says so.
  CHECK(plan::read_plan(ex.written()[0]).truncated.empty());
  CHECK(plan::read_plan(ex.written()[1]).truncated == "ended (command, shutdown, end of the log) before its steps were final");
}

TEST_CASE("a demonstration longer than the path window is whole; steps that never arrived are named") {
  const auto& m = rect_model();
  const int a = m.find_cf("B.v0/A.e3"), b = m.find_cf("B.e3/A.e3");
  constexpr int kSteps = 3000, kWindow = 1024;
  std::vector<cfid::cf_path_step_t> all;
  for (int i = 0; i < kSteps; ++i) all.push_back(step(i % 2 ? b : a, 1.0 + 0.01 * i, 1.0 + 0.01 * i + 0.009));
  const double t_end = all.back().t_end;
  auto window = [&](int upto) {  // what the estimator publishes once `upto` steps exist
    const int first = std::max(0, upto - kWindow);
    return std::make_pair(std::vector<cfid::cf_path_step_t>(all.begin() + first, all.begin() + upto), first);
  };
  SECTION("every window seen") {
    planner_export::ExporterParams params;
    params.out_dir = temp_dir();
    planner_export::Exporter ex(m, params);
    for (int upto = 100; upto <= kSteps; upto += 100) {
      auto [steps, first] = window(upto);
      CHECK_FALSE(ex.on_path(path(steps, steps.back().t_end, steps.back().t_end, true, 7, first)));
    }
    auto [steps, first] = window(kSteps);
    auto written = ex.on_path(path(steps, t_end + 2, t_end, false, 7, first));
    REQUIRE(written);
    const plan::Plan p = plan::read_plan(*written);
    CHECK(p.steps.size() == static_cast<size_t>(kSteps));
    CHECK(p.steps.front().t_start == Approx(1.0));
    CHECK(p.truncated.empty());
    check_plan_file(*written);
  }
  SECTION("a window moved past steps between two messages") {
    planner_export::ExporterParams params;
    params.out_dir = temp_dir();
    planner_export::Exporter ex(m, params);
    auto [s1, f1] = window(1000);
    CHECK_FALSE(ex.on_path(path(s1, s1.back().t_end, s1.back().t_end, true, 7, f1)));
    auto [s2, f2] = window(kSteps);  // steps 1000..1975 were never seen
    auto written = ex.on_path(path(s2, t_end + 2, t_end, false, 7, f2));
    REQUIRE(written);
    const plan::Plan p = plan::read_plan(*written);
    CHECK(p.steps.size() == static_cast<size_t>(1000 + kWindow));
    CHECK(p.truncated.find("976 step(s) of the path from index 1000 never reached the exporter") != std::string::npos);
    CHECK(ex.counters().steps_lost == 976);
    CHECK(ex.counters().truncated_plans == 1);
    check_plan_file(*written);
  }
}

TEST_CASE("an estimator restarted mid-demonstration: an explicitly truncated plan, then the new run's") {
  planner_export::ExporterParams params;
  params.out_dir = temp_dir();
  params.end_after_s = 0.5;
  planner_export::Exporter ex(rect_model(), params);
  // Run 7 in contact, its last step open; then run 8 starts with its own steps.
  CHECK_FALSE(ex.on_path(path(walk(1.0, false), 3.4, 3.4, true, 7)));
  auto truncated = ex.on_path(path({}, 5.0, 0, false, 8));
  REQUIRE(truncated);
  const plan::Plan p = plan::read_plan(*truncated);
  CHECK(p.steps.size() == 3);
  CHECK(p.truncated.find("the estimator run ended before the demonstration did") == 0);
  check_plan_file(*truncated);
  // The new run's demonstration is its own plan, complete.
  auto written = ex.on_path(path(walk(6.0), 9.0, 8.5, false, 8));
  REQUIRE(written);
  CHECK(plan::read_plan(*written).truncated.empty());
  CHECK(plan::read_plan(*written).steps.front().t_start == Approx(6.0));
  CHECK(ex.counters().estimator_runs == 2);
  CHECK(ex.counters().truncated_plans == 1);
  // Its truncated: key reads back through `cfid plan check`'s reader and checker.
  CHECK(read_file(*truncated).find("\ntruncated: \"the estimator run ended") != std::string::npos);
}

TEST_CASE("the exporter's state survives its restart: no plan twice, new steps only") {
  planner_export::ExporterParams params;
  params.out_dir = temp_dir();
  params.end_after_s = 0.5;
  params.state_file = planner_export::state_file_for(params.out_dir, rect_model().hash);
  {
    planner_export::Exporter ex(rect_model(), params);
    REQUIRE(ex.on_path(path(walk(1.0), 4.0, 3.5, false, 42)));
  }
  struct stat st;
  REQUIRE(::stat(params.state_file.c_str(), &st) == 0);
  {
    // The restarted exporter hears the estimator's re-published path: nothing is written again.
    planner_export::Exporter ex(rect_model(), params);
    CHECK_FALSE(ex.on_path(path(walk(1.0), 4.5, 3.5, false, 42)));
    CHECK_FALSE(ex.flush());
    // The next demonstration of the same run: its own plan, without the first one's steps.
    auto written = ex.on_path(path(concat(walk(1.0), walk(6.0)), 9.5, 8.5, false, 42));
    REQUIRE(written);
    const plan::Plan p = plan::read_plan(*written);
    REQUIRE(p.steps.size() == 3);
    CHECK(p.steps.front().t_start == Approx(6.0));
  }
  CHECK(count_plans(params.out_dir) == 2);
  {
    // A state of another run (the estimator restarted while the exporter was down): the new
    // run's steps are all new.
    planner_export::Exporter ex(rect_model(), params);
    auto written = ex.on_path(path(walk(1.0), 4.0, 3.5, false, 43));
    REQUIRE(written);
  }
  CHECK(count_plans(params.out_dir) == 3);
}

TEST_CASE("write errors keep the plan in memory, retried with back-off and reported") {
  const std::string dir = temp_dir();
  FaultScope scope(dir);
  planner_export::ExporterParams params;
  params.out_dir = dir;
  params.end_after_s = 0.5;
  params.state_file = planner_export::state_file_for(dir, rect_model().hash);
  planner_export::Exporter ex(rect_model(), params);
  struct Case {
    const char* what;
    std::atomic<int>* knob;
    int err;
    const char* message;
  };
  const Case cases[] = {{"disk full", &fault::write_errno, ENOSPC, "No space left on device"},
                        {"read-only", &fault::open_errno, EROFS, "Read-only file system"},
                        {"permission", &fault::open_errno, EACCES, "Permission denied"}};
  double t0 = 1.0;
  std::vector<cfid::cf_path_step_t> demo;  // the run's path so far
  for (const Case& c : cases) {
    INFO(c.what);
    *c.knob = c.err;
    demo = concat(demo, walk(t0));
    CHECK_FALSE(ex.on_path(path(demo, t0 + 3.0, t0 + 2.5, false, 5)));
    CHECK(ex.counters().plans_pending == 1);
    CHECK(ex.counters().last_error.find(c.message) != std::string::npos);
    CHECK(ex.counters().last_error.find("1 plan(s) kept in memory, retried in 0.5 s") != std::string::npos);
    const int64_t errors = ex.counters().write_errors;
    // Before its back-off nothing is tried; after it, a still failing write doubles it.
    CHECK_FALSE(ex.tick());
    CHECK(ex.counters().write_errors == errors);
    std::this_thread::sleep_for(std::chrono::milliseconds(550));
    CHECK_FALSE(ex.tick());
    CHECK(ex.counters().write_errors == errors + 1);
    CHECK(ex.counters().last_error.find("retried in 1.0 s") != std::string::npos);
    // The path goes on being re-published meanwhile: nothing more is queued.
    CHECK_FALSE(ex.on_path(path(demo, t0 + 3.5, t0 + 2.5, false, 5)));
    CHECK(ex.counters().plans_pending == 1);
    CHECK(count_plans(dir) == static_cast<int>(ex.written().size()));
    // The disk is back: the next retry writes it.
    *c.knob = 0;
    std::this_thread::sleep_for(std::chrono::milliseconds(1050));
    auto written = ex.tick();
    REQUIRE(written);
    CHECK(ex.counters().plans_pending == 0);
    check_plan_file(*written);
    CHECK(plan::read_plan(*written).steps.front().t_start == Approx(t0));
    t0 += 10;
  }
  CHECK(count_plans(dir) == 3);
  // The state followed: a restarted exporter writes none of them again.
  planner_export::Exporter again(rect_model(), params);
  CHECK_FALSE(again.on_path(path(concat(concat(walk(1.0), walk(11.0)), walk(21.0)), 26.0, 23.5, false, 5)));
  CHECK(count_plans(dir) == 3);
}

TEST_CASE("a flush with the disk full keeps the plan; the exporter never throws") {
  const std::string dir = temp_dir();
  FaultScope scope(dir);
  planner_export::ExporterParams params;
  params.out_dir = dir;
  planner_export::Exporter ex(rect_model(), params);
  fault::write_errno = ENOSPC;
  CHECK_FALSE(ex.on_path(path(walk(1.0, false), 3.0, 3.0, true)));
  CHECK_NOTHROW(ex.flush());
  CHECK(ex.counters().plans_pending == 1);
  CHECK_NOTHROW(ex.flush());  // a flush retries at once
  CHECK(ex.counters().write_errors == 2);
  fault::write_errno = 0;
  REQUIRE(ex.flush());
  CHECK(ex.counters().plans_pending == 0);
}

TEST_CASE("link(2) refused by the filesystem: the plan is written all the same, never over another") {
  const std::string dir = temp_dir();
  FaultScope scope(dir);
  SECTION("renameat2(RENAME_NOREPLACE) instead") {
    fault::link_errno = EPERM;
    write_new_file_atomically(dir + "/a.yaml", "first\n");
    CHECK(read_file(dir + "/a.yaml") == "first\n");
    CHECK(fault::rename2_calls == 1);
    CHECK_THROWS_WITH(write_new_file_atomically(dir + "/a.yaml", "second\n"), Catch::Contains("exists already"));
    CHECK(read_file(dir + "/a.yaml") == "first\n");
  }
  SECTION("neither link(2) nor renameat2: the name taken with O_EXCL, then a rename") {
    fault::link_errno = ENOTSUP;
    fault::rename2_errno = EINVAL;
    write_new_file_atomically(dir + "/b.yaml", "first\n");
    CHECK(read_file(dir + "/b.yaml") == "first\n");
    CHECK(fault::open_excl_calls == 1);
    CHECK_THROWS_WITH(write_new_file_atomically(dir + "/b.yaml", "second\n"), Catch::Contains("exists already"));
    CHECK(read_file(dir + "/b.yaml") == "first\n");
  }
  SECTION("through the exporter") {
    fault::link_errno = EPERM;
    planner_export::ExporterParams params;
    params.out_dir = dir;
    params.end_after_s = 0.5;
    planner_export::Exporter ex(rect_model(), params);
    auto written = ex.on_path(path(walk(1.0), 4.0, 3.5, false));
    REQUIRE(written);
    check_plan_file(*written);
    CHECK(ex.counters().write_errors == 0);
  }
  // No temporaries left behind.
  int tmp = 0;
  if (DIR* d = opendir(dir.c_str())) {
    while (dirent* e = readdir(d)) tmp += std::strstr(e->d_name, ".tmp.") != nullptr;
    closedir(d);
  }
  CHECK(tmp == 0);
}

TEST_CASE("out_dir's writability is probed at start") {
  const std::string dir = temp_dir();
  FaultScope scope(dir);
  planner_export::ExporterParams params;
  params.out_dir = dir;
  fault::open_errno = EROFS;
  CHECK_THROWS_WITH(planner_export::Exporter(rect_model(), params),
                    Catch::Contains("plans cannot be written there") && Catch::Contains("Read-only file system"));
  fault::open_errno = 0;
  fault::write_errno = ENOSPC;
  CHECK_THROWS_AS(planner_export::Exporter(rect_model(), params), IoError);
  fault::write_errno = 0;
  CHECK_NOTHROW(planner_export::Exporter(rect_model(), params));
  CHECK(count_plans(dir) == 0);
}

TEST_CASE("no CF_PATH for 5 s with a demonstration pending: the estimator is gone, a truncated plan") {
  planner_export::ExporterParams params;
  params.out_dir = temp_dir();
  params.end_after_s = 0.5;
  planner_export::Exporter ex(rect_model(), params);
  CHECK_FALSE(ex.on_path(path(walk(1.0, false), 3.4, 3.4, true, 9)));
  std::this_thread::sleep_for(std::chrono::milliseconds(2000));
  CHECK_FALSE(ex.tick());  // the estimator re-publishes at 2 Hz: 2 s is a hiccup, not its end
  std::this_thread::sleep_for(std::chrono::milliseconds(3100));
  auto written = ex.tick();
  REQUIRE(written);
  const plan::Plan p = plan::read_plan(*written);
  CHECK(p.truncated == "no CF_PATH for 5 s: the estimator stopped before the demonstration ended");
  CHECK(p.steps.size() == 3);
  check_plan_file(*written);
  // The same run back after all: its later steps only, not the written ones again.
  auto next = ex.on_path(path(concat(walk(1.0), walk(6.0)), 9.5, 8.5, false, 9));
  REQUIRE(next);
  CHECK(plan::read_plan(*next).steps.front().t_start == Approx(6.0));
  CHECK(ex.counters().estimator_runs == 1);
}
