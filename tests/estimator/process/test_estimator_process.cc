// Whole cfid-estimator processes over udpm (ttl 0, ports 7651-7653 for this file): beliefs per
// wrench, stale input, invalid input, SIGTERM flushing CF_PATH, refusals with exit codes.
#include <catch2/catch.hpp>

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <thread>

#include "common/atomic_file.h"
#include "estimator/model/model_file.h"
#include "estimator/simulate/simulate.h"
#include "tests/support/process_test_support.h"
#include "tests/support/test_paths.h"

using namespace cfid;

namespace {

std::string temp_dir() {
  char tmpl[] = "/tmp/cfid_proc_XXXXXX";
  REQUIRE(mkdtemp(tmpl) != nullptr);
  return tmpl;
}

struct Child {
  pid_t pid = -1;
  std::string dir;
  // Exit code, or -1 when it did not end within timeout_s (it is then killed).
  int wait(double timeout_s) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (std::chrono::steady_clock::now() < deadline) {
      int status = 0;
      const pid_t r = waitpid(pid, &status, WNOHANG);
      if (r == pid) {
        pid = -1;
        return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    kill(pid, SIGKILL);
    waitpid(pid, nullptr, 0);
    pid = -1;
    return -1;
  }
  std::string out() const { return read_file(dir + "/stdout"); }
  std::string err() const { return read_file(dir + "/stderr"); }
  ~Child() {
    if (pid > 0) {
      kill(pid, SIGKILL);
      waitpid(pid, nullptr, 0);
    }
  }
};

Child spawn_estimator(const std::string& dir, const std::vector<std::string>& args) {
  Child c;
  c.dir = dir;
  const std::string bin = test::bin_dir() + "/cfid-estimator";
  std::vector<std::string> argv_s = {bin};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  // The output files exist before the child runs, so reading them never races its start.
  write_file_atomically(dir + "/stdout", "");
  write_file_atomically(dir + "/stderr", "");
  c.pid = fork();
  REQUIRE(c.pid >= 0);
  if (c.pid == 0) {
    const int out = open((dir + "/stdout").c_str(), O_WRONLY | O_TRUNC);
    const int err = open((dir + "/stderr").c_str(), O_WRONLY | O_TRUNC);
    dup2(out, 1);
    dup2(err, 2);
    std::vector<char*> argv;
    for (auto& a : argv_s) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(bin.c_str(), argv.data());
    _exit(127);
  }
  return c;
}

struct Setup {
  std::string dir, model_path, config_path;
  model::Model model;
};

Setup setup(const std::string& config_text) {
  Setup s;
  s.dir = temp_dir();
  s.model = test::corner_model_with_facets();
  s.model_path = s.dir + "/corner.cfm";
  model::save_model(s.model, s.model_path);  // sets the content hash
  s.config_path = s.dir + "/estimator.yaml";
  write_file_atomically(s.config_path, config_text);
  return s;
}

const char* kConfig =
    "filter:\n  particles: 500\ndecoder:\n  lag_s: 0.1\nprocess:\n  lcm_queue_capacity: 5000\n";

// Handles LCM on a thread of its own for the scope of the object.
struct Pump {
  explicit Pump(lcm::LCM& lcm) : lcm_(lcm), thread([this] {
    while (!stop) lcm_.handleTimeout(10);
  }) {}
  ~Pump() {
    stop = true;
    thread.join();
  }
  lcm::LCM& lcm_;
  std::atomic<bool> stop{false};
  std::thread thread;
};

}  // namespace

TEST_CASE("cfid-estimator over udpm: beliefs per wrench, stale and resume, bad input, SIGTERM") {
  const std::string url = "udpm://239.255.76.67:7651?ttl=0";
  Setup s = setup(kConfig);
  lcm::LCM lcm(url);
  REQUIRE(lcm.good());
  test::Collector col(lcm);
  Pump pump(lcm);
  Child est = spawn_estimator(s.dir, {"--model", s.model_path, "--config", s.config_path, "--lcm-url", url});
  // Ready when CF_MODEL arrives (published at start).
  const bool ready = col.wait_for([&] { return !col.models().empty(); }, 15);
  INFO(est.err());
  REQUIRE(ready);
  const auto model_msg = col.models().front();
  CHECK(model_msg.model_hash == s.model.hash);
  CHECK(model_msg.n_cf == s.model.n_cf());

  simulate::SimParams sp;
  sp.seed = 2;
  sp.start_gap_s = {0.1, 0.1};
  const auto demo = simulate::simulate(s.model, {"B.v0/A.e0", "B.e0/A.e0"}, sp);
  const int n = std::min<int>(1500, static_cast<int>(demo.samples.size()));
  auto send = [&](int i) {
    const auto msg = test::make_wrench(i, demo.samples[i % demo.samples.size()].w, 1000000 + 1000 * i);
    lcm.publish("FT_WRENCH", &msg);
    std::this_thread::sleep_for(std::chrono::microseconds(900));
  };
  for (int i = 0; i < n; ++i) send(i);
  auto fresh_seqs = [&] {
    std::vector<int64_t> seqs;
    for (const auto& b : col.beliefs()) if (!b.stale) seqs.push_back(b.wrench_seq);
    return seqs;
  };
  REQUIRE(col.wait_for([&] { return static_cast<int>(fresh_seqs().size()) >= n; }, 10));
  const auto seqs = fresh_seqs();
  for (int i = 0; i < n; ++i) REQUIRE(seqs[i] == i);
  for (const auto& b : col.beliefs()) REQUIRE(b.model_hash == s.model.hash);

  // Stale: no wrench for 50 ms; the belief of the last wrench is held.
  REQUIRE(col.wait_for([&] {
    for (const auto& st : col.statuses()) if (st.stale_input && st.steps == n) return true;
    return false;
  }, 5));
  bool held = false;
  for (const auto& b : col.beliefs()) held = held || (b.stale && b.wrench_seq == n - 1);
  CHECK(held);
  // Resume by itself.
  for (int i = n; i < n + 300; ++i) send(i);
  REQUIRE(col.wait_for([&] {
    for (const auto& st : col.statuses()) if (!st.stale_input && st.steps > n) return true;
    return false;
  }, 5));

  // A NaN wrench and a garbage message: counted, reported, skipped.
  auto bad = test::make_wrench(100000, demo.samples[0].w);
  bad.force[0] = std::numeric_limits<double>::quiet_NaN();
  lcm.publish("FT_WRENCH", &bad);
  const char garbage[] = "\x01\x02garbage";
  lcm.publish("FT_WRENCH", garbage, sizeof garbage);
  REQUIRE(col.wait_for([&] {
    for (const auto& st : col.statuses()) if (st.invalid_inputs == 1 && st.decode_errors == 1) return true;
    return false;
  }, 5));
  for (const auto& b : col.beliefs()) REQUIRE(b.wrench_seq != 100000);

  // SIGTERM: the step finishes, CF_PATH is flushed with every step final, exit 0.
  const size_t paths_before = col.paths().size();
  REQUIRE(kill(est.pid, SIGTERM) == 0);
  CHECK(est.wait(10) == 0);
  REQUIRE(col.wait_for([&] { return col.paths().size() > paths_before; }, 5));
  const auto last = col.paths().back();
  CHECK(last.model_hash == s.model.hash);
  CHECK(last.decoder == "fixed-lag");
  REQUIRE(last.n_steps >= 1);
  for (const auto& step : last.steps) CHECK(step.is_final);
  CHECK(est.out().find("stopped:") != std::string::npos);
}

TEST_CASE("cfid-estimator refuses to start over its memory budget (exit 1, by how much)") {
  Setup s = setup("filter:\n  particles: 200000\n  memory_budget: 1MiB\n");
  Child est = spawn_estimator(s.dir, {"--model", s.model_path, "--config", s.config_path,
                                      "--lcm-url", "udpm://239.255.76.67:7652?ttl=0"});
  CHECK(est.wait(20) == 1);
  INFO(est.err());
  CHECK(est.err().find("over by") != std::string::npos);
  CHECK(est.out().find("memory:") != std::string::npos);  // what it needs, printed first
}

TEST_CASE("cfid-estimator refuses bad configuration and a missing model (exit 2)") {
  Setup s = setup("filter:\n  particles: 500\nprocess:\n  stale_timeout: 0.05\n");
  Child bad = spawn_estimator(s.dir, {"--model", s.model_path, "--config", s.config_path,
                                      "--lcm-url", "udpm://239.255.76.67:7653?ttl=0"});
  CHECK(bad.wait(20) == 2);
  CHECK(bad.err().find("estimator.yaml:4") != std::string::npos);
  CHECK(bad.err().find("stale_timeout") != std::string::npos);
  write_file_atomically(s.config_path, kConfig);
  Child missing = spawn_estimator(s.dir, {"--model", s.dir + "/nope.cfm", "--config", s.config_path,
                                          "--lcm-url", "udpm://239.255.76.67:7653?ttl=0"});
  CHECK(missing.wait(20) == 2);
  CHECK(missing.err().find("nope.cfm") != std::string::npos);
}
