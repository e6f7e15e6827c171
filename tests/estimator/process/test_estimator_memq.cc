// The estimator core over memq:// (in-process LCM): what reaches CF_BELIEF, CF_STATUS,
// CF_MODEL per wrench, stale input, invalid and undecodable input, the memory budget.
#include <catch2/catch.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <thread>

#include "common/cli/process_main.h"
#include "common/errors.h"
#include "estimator/config/estimator_config.h"
#include "estimator/filter/particle_filter.h"
#include "estimator/process/estimator.h"
#include "estimator/process/process_params.h"
#include "estimator/simulate/simulate.h"
#include "tests/support/process_test_support.h"

using namespace cfid;
using process::Estimator;

namespace {

filter::FilterParams small_filter() {
  filter::FilterParams fp;
  fp.particles = 500;
  return fp;
}

process::ProcessParams test_params() {
  process::ProcessParams p;
  p.lcm_queue_capacity = 20000;
  return p;
}

// Runs an Estimator on its own thread for the scope of the object.
struct Running {
  Running(lcm::LCM& lcm, const model::Model& m, const filter::FilterParams& fp,
          const process::ProcessParams& pp)
      : lcm_(lcm), estimator(m, fp, pp, lcm, nullptr) {
    thread = std::thread([this] { report = estimator.run(stop, false); });
  }
  void finish() {
    if (!thread.joinable()) return;
    stop = true;
    thread.join();
    for (int i = 0; i < 20; ++i) lcm_.handleTimeout(5);  // deliver what was published last
  }
  ~Running() { finish(); }
  lcm::LCM& lcm_;
  Estimator estimator;
  std::atomic<bool> stop{false};
  std::thread thread;
  process::RunReport report;
};

void pace() { std::this_thread::sleep_for(std::chrono::microseconds(300)); }

}  // namespace

TEST_CASE("a belief per wrench, with the wrench's utime and seq and the model hash") {
  const model::Model m = test::corner_model_with_facets();
  simulate::SimParams sp;
  sp.seed = 4;
  const auto demo = simulate::simulate(m, {"B.v0/A.e0", "B.e0/A.e0"}, sp);
  lcm::LCM lcm("memq://");
  REQUIRE(lcm.good());
  test::Collector col(lcm);
  Running run(lcm, m, small_filter(), test_params());
  const int n = static_cast<int>(demo.samples.size());
  for (int i = 0; i < n; ++i) {
    const auto msg = test::make_wrench(100 + i, demo.samples[i].w, 1000000 + 1000 * i);
    lcm.publish("FT_WRENCH", &msg);
    pace();
  }
  REQUIRE(col.wait_for([&] {
    int fresh = 0;
    for (const auto& b : col.beliefs()) fresh += !b.stale;
    return fresh >= n;
  }, 20));
  run.finish();
  std::vector<cfid::cf_belief_t> fresh;
  for (const auto& b : col.beliefs())
    if (!b.stale) fresh.push_back(b);
  REQUIRE(static_cast<int>(fresh.size()) == n);
  int agree = 0, in_contact = 0;
  for (int i = 0; i < n; ++i) {
    const auto& b = fresh[i];
    REQUIRE(b.wrench_seq == 100 + i);
    REQUIRE(b.utime == 1000000 + 1000 * i);
    REQUIRE(b.model_hash == m.hash);
    REQUIRE(b.n_cf == m.n_cf());
    double sum = b.p_none;
    for (float p : b.probability) sum += p;
    REQUIRE(sum == Approx(1.0).margin(1e-3));
    if (demo.labels[i].cf != "none") {
      ++in_contact;
      agree += b.most_likely >= 0 && m.cfs[b.most_likely].name == demo.labels[i].cf;
    } else if (demo.clean[i].head<3>().norm() == 0) {
      REQUIRE(b.most_likely == -1);  // far below the force threshold: no contact
    }
  }
  // The process runs the same filter as offline: the same beliefs, sample by sample.
  filter::ParticleFilter offline(m, small_filter());
  int same = 0;
  for (int i = 0; i < n; ++i) {
    const auto st = offline.step(demo.samples[i].w);
    const bool eq = st.most_likely == fresh[i].most_likely &&
            std::abs(offline.p_none() - fresh[i].p_none) < 1e-5;
    same += eq;
  }
  CHECK(same == n);
  // The chain simulator -> process -> filter identifies much of the demonstration (the hand
  // model is ambiguous by design: a vertex on the floor at small angles looks like the edge).
  CHECK(agree > in_contact / 2);
  // CF_MODEL at start: the model's names and its edges.
  const auto models = col.models();
  REQUIRE(!models.empty());
  CHECK(models.front().model_hash == m.hash);
  CHECK(models.front().cf_names == std::vector<std::string>{m.cfs[0].name, m.cfs[1].name, m.cfs[2].name, m.cfs[3].name});
  CHECK(models.front().n_edges == 2);
  // CF_STATUS at 10 Hz while running.
  const auto statuses = col.statuses();
  CHECK(statuses.size() >= 5);
  CHECK(statuses.back().steps == n);
  CHECK(statuses.back().invalid_inputs == 0);
  CHECK(statuses.back().memory_in_use > 0);
  CHECK(statuses.back().memory_in_use <= statuses.back().memory_budget);
  CHECK(run.report.steps == static_cast<uint64_t>(n));
}

TEST_CASE("stale input holds the belief and resumes by itself") {
  const model::Model m = test::corner_model_with_facets();
  lcm::LCM lcm("memq://");
  test::Collector col(lcm);
  Running run(lcm, m, small_filter(), test_params());
  Wrench w = Wrench::Zero();
  w << 0.5, 4.0, 0, 0, 0, -0.2;
  for (int i = 0; i < 30; ++i) {
    const auto msg = test::make_wrench(i, w);
    lcm.publish("FT_WRENCH", &msg);
    pace();
  }
  // No input for longer than 50 ms: a held belief of the last wrench, flagged stale.
  REQUIRE(col.wait_for([&] {
    for (const auto& b : col.beliefs()) if (b.stale) return true;
    return false;
  }, 5));
  cfid::cf_belief_t held;
  for (const auto& b : col.beliefs()) if (b.stale) { held = b; break; }
  CHECK(held.wrench_seq == 29);
  const auto last_fresh = [&] {
    cfid::cf_belief_t f;
    for (const auto& b : col.beliefs()) if (!b.stale && b.wrench_seq == 29) f = b;
    return f;
  }();
  CHECK(held.probability == last_fresh.probability);
  REQUIRE(col.wait_for([&] {
    for (const auto& s : col.statuses()) if (s.stale_input) return true;
    return false;
  }, 5));
  // Fresh input again: beliefs are fresh, and the status clears.
  const size_t statuses_before = col.statuses().size();
  for (int i = 30; i < 60; ++i) {
    const auto msg = test::make_wrench(i, w);
    lcm.publish("FT_WRENCH", &msg);
    pace();
  }
  REQUIRE(col.wait_for([&] {
    for (const auto& b : col.beliefs()) if (!b.stale && b.wrench_seq == 59) return true;
    return false;
  }, 5));
  // A status sent while input flows says it is not stale (keep feeding for a status period).
  for (int i = 60; i < 400; ++i) {
    const auto msg = test::make_wrench(i, w);
    lcm.publish("FT_WRENCH", &msg);
    pace();
  }
  const auto statuses = col.statuses();
  bool cleared = false;
  for (size_t k = statuses_before; k < statuses.size(); ++k) cleared = cleared || !statuses[k].stale_input;
  CHECK(cleared);
}

TEST_CASE("NaN wrenches and undecodable messages are counted, reported and skipped") {
  const model::Model m = test::corner_model_with_facets();
  lcm::LCM lcm("memq://");
  test::Collector col(lcm);
  Running run(lcm, m, small_filter(), test_params());
  Wrench w = Wrench::Zero();
  w << 0.5, 4.0, 0, 0, 0, -0.2;
  // Waits for a status with these counts whose last_error contains `text`.
  auto reported = [&](int64_t invalid, int64_t undecodable, const std::string& text) {
    return col.wait_for([&] {
      for (const auto& s : col.statuses())
        if (s.invalid_inputs == invalid && s.decode_errors == undecodable &&
            s.last_error.find(text) != std::string::npos)
          return true;
      return false;
    }, 5);
  };
  auto send = [&](int64_t seq, int bad) {
    auto msg = test::make_wrench(seq, w);
    if (bad == 1) msg.force[1] = std::numeric_limits<double>::quiet_NaN();
    if (bad == 2) msg.torque[2] = -std::numeric_limits<double>::infinity();
    if (bad == 3) msg.status |= cfid::wrench_t::SATURATED;
    if (bad == 4) msg.status |= cfid::wrench_t::STALE;       // the driver's held value
    if (bad == 5) msg.status |= cfid::wrench_t::INCOMPLETE;  // likewise
    lcm.publish("FT_WRENCH", &msg);
    pace();
  };
  for (int i = 0; i < 4; ++i) send(i, 0);
  send(4, 1);
  CHECK(reported(1, 0, "FT_WRENCH seq 4: NaN or infinite value, skipped"));
  send(5, 0);
  send(6, 2);
  CHECK(reported(2, 0, "seq 6: NaN or infinite"));
  send(7, 0);
  send(8, 3);
  CHECK(reported(3, 0, "seq 8: flagged SATURATED"));
  send(9, 0);
  const char garbage[] = "definitely not a cfid.wrench_t";
  lcm.publish("FT_WRENCH", garbage, sizeof garbage);
  CHECK(reported(3, 1, "1 message(s) failed to decode as cfid.wrench_t"));
  cfid::cf_status_t wrong_type{};
  lcm.publish("FT_WRENCH", &wrong_type);  // a valid message of another type: refused by its hash
  CHECK(reported(3, 2, "2 message(s) failed to decode"));
  send(10, 0);
  REQUIRE(col.wait_for([&] {
    for (const auto& b : col.beliefs()) if (b.wrench_seq == 10) return true;
    return false;
  }, 5));
  // STALE and INCOMPLETE samples are held values, not fresh measurements: skipped too.
  send(11, 4);
  CHECK(reported(4, 2, "seq 11: flagged STALE"));
  send(12, 5);
  CHECK(reported(5, 2, "seq 12: flagged INCOMPLETE"));
  send(13, 0);
  REQUIRE(col.wait_for([&] {
    for (const auto& b : col.beliefs()) if (b.wrench_seq == 13) return true;
    return false;
  }, 5));
  std::vector<int64_t> seqs;
  for (const auto& b : col.beliefs()) if (!b.stale) seqs.push_back(b.wrench_seq);
  CHECK(seqs == std::vector<int64_t>{0, 1, 2, 3, 5, 7, 9, 10, 13});
  run.finish();
  CHECK(run.report.invalid_inputs == 5);
  CHECK(run.report.decode_errors == 2);
  CHECK(run.report.steps == 9);
}

TEST_CASE("wrenches whose utime or seq does not increase are counted, reported and skipped") {
  const model::Model m = test::corner_model_with_facets();
  lcm::LCM lcm("memq://");
  test::Collector col(lcm);
  Running run(lcm, m, small_filter(), test_params());
  Wrench w = Wrench::Zero();
  w << 0.5, 4.0, 0, 0, 0, -0.2;
  auto reported = [&](int64_t invalid, const std::string& text) {
    return col.wait_for([&] {
      for (const auto& s : col.statuses())
        if (s.invalid_inputs == invalid && s.last_error.find(text) != std::string::npos) return true;
      return false;
    }, 5);
  };
  auto send = [&](int64_t seq, int64_t utime) {
    auto msg = test::make_wrench(seq, w);
    msg.utime = utime;
    lcm.publish("FT_WRENCH", &msg);
    pace();
  };
  for (int i = 1; i <= 4; ++i) send(i, 1000 * i);
  send(5, 4000);  // the same utime again
  CHECK(reported(1, "FT_WRENCH seq 5 utime 4000: utime does not increase, skipped"));
  send(6, 1000);  // back in time (an NTP step, a log replayed into the live URL)
  CHECK(reported(2, "seq 6 utime 1000: utime does not increase"));
  send(7, 5000);
  send(3, 6000);  // a second driver counting on its own
  CHECK(reported(3, "seq 3 utime 6000: seq does not increase"));
  send(7, 7000);  // the same seq again
  CHECK(reported(4, "seq 7 utime 7000: seq does not increase"));
  // Hostile times: no signed overflow, no step.
  send(8, std::numeric_limits<int64_t>::min());
  CHECK(reported(5, "utime is negative"));
  send(9, std::numeric_limits<int64_t>::max());
  CHECK(reported(6, "utime is more than 60 s ahead of its receipt"));
  send(10, 8000);
  // A restarted driver counts from 1 again after a pause longer than the stale timeout
  // (50 ms of the wrenches' own clock): taken.
  send(1, 8000 + 200000);
  send(2, 8000 + 201000);
  REQUIRE(col.wait_for([&] {
    for (const auto& b : col.beliefs()) if (!b.stale && b.utime == 8000 + 201000) return true;
    return false;
  }, 5));
  run.finish();
  std::vector<int64_t> utimes;
  for (const auto& b : col.beliefs()) if (!b.stale) utimes.push_back(b.utime);
  CHECK(utimes == std::vector<int64_t>{1000, 2000, 3000, 4000, 5000, 8000, 208000, 209000});
  CHECK(run.report.invalid_inputs == 6);
  CHECK(run.report.out_of_order == 6);
  CHECK(run.report.implausible == 0);
  CHECK(run.report.steps == 8);
}

TEST_CASE("a hostile first wrench does not shut out the driver's") {
  const model::Model m = test::corner_model_with_facets();
  lcm::LCM lcm("memq://");
  test::Collector col(lcm);
  Running run(lcm, m, small_filter(), test_params());
  Wrench w = Wrench::Zero();
  w << 0.5, 4.0, 0, 0, 0, -0.2;
  auto send = [&](int64_t seq, int64_t utime) {
    auto msg = test::make_wrench(seq, w);
    msg.utime = utime;
    lcm.publish("FT_WRENCH", &msg);
    pace();
  };
  // Before any wrench was taken: -2^63 (every difference to it would overflow), a seq of
  // 2^63 - 1 at a time of 0; then the driver's.
  send(1, std::numeric_limits<int64_t>::min());
  send(std::numeric_limits<int64_t>::max(), 0);
  for (int i = 1; i <= 5; ++i) send(i, 1000000 + 1000 * i);
  REQUIRE(col.wait_for([&] {
    for (const auto& b : col.beliefs()) if (!b.stale && b.wrench_seq == 5) return true;
    return false;
  }, 5));
  run.finish();
  CHECK(run.report.out_of_order == 1);
  CHECK(run.report.steps == 6);
}

TEST_CASE("wrenches beyond filter.max_force / max_torque are implausible: counted and skipped") {
  const model::Model m = test::corner_model_with_facets();
  lcm::LCM lcm("memq://");
  test::Collector col(lcm);
  filter::FilterParams fp = small_filter();
  fp.max_force = 100;
  fp.max_torque = 10;
  Running run(lcm, m, fp, test_params());
  Wrench w = Wrench::Zero();
  w << 0.5, 4.0, 0, 0, 0, -0.2;
  auto send = [&](int64_t seq, double fx, double tz) {
    auto msg = test::make_wrench(seq, w);
    msg.force[0] = fx;
    msg.torque[2] = tz;
    lcm.publish("FT_WRENCH", &msg);
    pace();
  };
  send(1, 0.5, -0.2);
  send(2, 101, -0.2);
  send(3, 1e300, 1e300);  // the norm overflows: still implausible, not a NaN
  send(4, 0.5, 10.5);
  send(5, 0.5, -0.2);
  REQUIRE(col.wait_for([&] {
    for (const auto& b : col.beliefs()) if (!b.stale && b.wrench_seq == 5) return true;
    return false;
  }, 5));
  REQUIRE(col.wait_for([&] {
    for (const auto& s : col.statuses())
      if (s.invalid_inputs == 3 && s.last_error.find("seq 4: |f| or |tau| beyond filter.max_force 100 N") != std::string::npos)
        return true;
    return false;
  }, 5));
  run.finish();
  CHECK(run.report.invalid_inputs == 3);
  CHECK(run.report.implausible == 3);
  CHECK(run.report.out_of_order == 0);
  CHECK(run.report.steps == 2);
}

TEST_CASE("the memory budget is checked before anything starts, saying by how much") {
  const model::Model m = test::corner_model_with_facets();
  filter::FilterParams fp = small_filter();
  const process::MemoryPlan plan = process::plan_memory(m, fp, test_params(), 0);
  CHECK(plan.filter == filter::required_bytes(m, fp));
  CHECK(plan.total == plan.model + plan.filter + plan.input_ring + plan.output_rings + plan.decoder + plan.messages);
  CHECK(plan.input_ring >= 4096 * sizeof(process::InputWrench));
  CHECK_NOTHROW(process::check_budget(plan));
  fp.memory_budget = plan.total - 1000;
  const process::MemoryPlan tight = process::plan_memory(m, fp, test_params(), 0);
  try {
    process::check_budget(tight);
    FAIL("no BudgetError");
  } catch (const BudgetError& e) {
    CHECK(std::string(e.what()).find("over by") != std::string::npos);
    CHECK(std::string(e.what()).find("(1000 bytes)") != std::string::npos);
  }
  lcm::LCM lcm("memq://");
  CHECK_THROWS_AS(Estimator(m, fp, test_params(), lcm, nullptr), BudgetError);
  // More particles need more memory: the plan follows the filter.
  filter::FilterParams big = small_filter();
  big.particles = 50000;
  CHECK(process::plan_memory(m, big, test_params(), 0).filter > plan.filter);
}

TEST_CASE("process params: defaults, every key, refusals with file and line") {
  auto parse = [](const std::string& text) {
    return process::parse_process_params(text, "est.yaml");
  };
  const auto d = parse("filter:\n  particles: 10\n");
  CHECK(d.ring_capacity == 4096);
  CHECK(d.stale_timeout_s == 0.05);
  CHECK(d.channels.wrench == "FT_WRENCH");
  const auto p = parse("process:\n  ring_capacity: 64\n  stale_timeout_s: 0.1\n  channels:\n    belief: B2\n");
  CHECK(p.ring_capacity == 64);
  CHECK(p.stale_timeout_s == 0.1);
  CHECK(p.channels.belief == "B2");
  try {
    parse("process:\n  ring_capacty: 64\n");
    FAIL("unknown key accepted");
  } catch (const InputError& e) {
    CHECK(std::string(e.what()).find("est.yaml:2") != std::string::npos);
    CHECK(std::string(e.what()).find("ring_capacty") != std::string::npos);
  }
  CHECK_THROWS_AS(parse("process:\n  ring_capacity: 0\n"), InputError);
  CHECK_THROWS_AS(parse("process:\n  stale_timeout_s: -1\n"), InputError);
  CHECK_THROWS_AS(parse("process:\n  status_rate_hz: nan\n"), InputError);
  CHECK_THROWS_AS(config::parse_estimator_config("filtre: {}\n", "x.yaml"), InputError);
  CHECK_NOTHROW(config::parse_estimator_config("filter: {}\ndecoder: {}\nprocess: {}\n", "x.yaml"));
}

TEST_CASE("the LCM URL: flag, then LCM_DEFAULT_URL, then the default") {
  unsetenv("LCM_DEFAULT_URL");
  CHECK(cli::resolve_lcm_url("") == cli::kDefaultLcmUrl);
  setenv("LCM_DEFAULT_URL", "memq://", 1);
  CHECK(cli::resolve_lcm_url("") == "memq://");
  CHECK(cli::resolve_lcm_url("udpm://239.255.76.67:7699?ttl=0") == "udpm://239.255.76.67:7699?ttl=0");
  unsetenv("LCM_DEFAULT_URL");
}

TEST_CASE("the LCM URL: the default sizes the receive buffer; the kernel's limit is checked") {
  CHECK(cli::url_recv_buf_size(cli::kDefaultLcmUrl) == cli::kDefaultRecvBufBytes);
  CHECK(cli::url_recv_buf_size("udpm://239.255.76.67:7667?ttl=0") == -1);
  CHECK(cli::url_recv_buf_size("udpm://239.255.76.67:7667?recv_buf_size=4096&ttl=0") == 4096);
  CHECK(cli::url_recv_buf_size("udpm://239.255.76.67:7667?ttl=0&recv_buf_size=") == -1);
  CHECK(cli::url_recv_buf_size("udpm://239.255.76.67:7667?ttl=0&recv_buf_size=2M") == -1);
  CHECK(cli::url_recv_buf_size("udpm://239.255.76.67:7667?ttl=0&xrecv_buf_size=9") == -1);
  CHECK(cli::url_recv_buf_size("memq://") == -1);
  // A URL given is kept as it is, recv_buf_size or not.
  CHECK(cli::resolve_lcm_url("udpm://239.255.76.67:7699?ttl=0") == "udpm://239.255.76.67:7699?ttl=0");

  const std::string url = "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=2097152";
  CHECK(cli::recv_buf_limit_warning(url, 2097152).empty());
  CHECK(cli::recv_buf_limit_warning(url, 8388608).empty());
  CHECK(cli::recv_buf_limit_warning(url, -1).empty());  // limit unknown: nothing to say
  CHECK(cli::recv_buf_limit_warning("udpm://239.255.76.67:7667?ttl=0", 212992).empty());
  const std::string w = cli::recv_buf_limit_warning(url, 212992);
  CHECK_THAT(w, Catch::Contains("212992") && Catch::Contains("2097152") &&
                    Catch::Contains("sudo sysctl -w net.core.rmem_max=2097152"));
  // The value read is the kernel's (a number, or -1 where /proc is not there).
  const long rmem_max = cli::read_rmem_max();
  CHECK((rmem_max > 0 || rmem_max == -1));
}

TEST_CASE("CF_PATH is re-published at path_refresh_hz, unchanged, with its run and window place") {
  // A lost CF_PATH (the final one above all) is recovered by the next: the estimator sends
  // the path again and again while nothing changes, and t_now follows the input.
  const model::Model m = test::corner_model_with_facets();
  simulate::SimParams sp;
  sp.seed = 4;
  const auto demo = simulate::simulate(m, {"B.v0/A.e0", "B.e0/A.e0"}, sp);
  lcm::LCM lcm("memq://");
  test::Collector col(lcm);
  process::ProcessParams pp = test_params();
  pp.path_refresh_hz = 10;
  pp.path_max_steps = 1;  // the window: the newest step only
  decode::DecoderParams dp;
  dp.method = decode::Method::kFixedLag;
  dp.lag_s = 0.1;
  auto decoder = std::make_unique<decode::FixedLagDecoder>(m, dp);
  Estimator estimator(m, small_filter(), pp, lcm, std::move(decoder));
  std::atomic<bool> stop{false};
  process::RunReport report;
  std::thread thread([&] { report = estimator.run(stop, false); });
  // The demonstration up to 20 ms after its last contact (less than the decoder's lag): only
  // the estimator's flush of the stopped input can make the last step final before a stop.
  int n = 0;
  for (int i = 0; i < static_cast<int>(demo.samples.size()); ++i)
    if (demo.labels[i].cf != "none") n = i + 1;
  REQUIRE(n > 0);
  n = std::min(n + 20, static_cast<int>(demo.samples.size()));
  for (int i = 0; i < n; ++i) {
    const auto msg = test::make_wrench(1 + i, demo.samples[i].w, 1000000 + 1000 * i);
    lcm.publish("FT_WRENCH", &msg);
    pace();
  }
  // Input stopped; the path goes on being sent, identical but for utime.
  const size_t before = col.paths().size();
  REQUIRE(col.wait_for([&] { return col.paths().size() >= before + 5; }, 5));
  stop = true;
  thread.join();
  for (int i = 0; i < 20; ++i) lcm.handleTimeout(5);
  const auto paths = col.paths();
  REQUIRE(paths.size() >= before + 5);
  const auto& a = paths[paths.size() - 3];
  const auto& b = paths[paths.size() - 2];
  CHECK(b.utime > a.utime);
  CHECK(a.run_id == b.run_id);
  CHECK(a.run_id > 1'600'000'000'000'000);  // the run's start, wall clock us
  CHECK(a.t_now == Approx(1.0 + 0.001 * (n - 1)));
  CHECK(b.t_now == a.t_now);
  CHECK(a.n_steps == b.n_steps);
  CHECK(a.first_step == b.first_step);
  REQUIRE(a.n_steps == 1);
  CHECK(a.steps[0].cf == b.steps[0].cf);
  CHECK(a.steps[0].t_start == b.steps[0].t_start);
  // The input stopped out of contact for longer than the decoder's lag: the steps are final
  // before any stop (the decoder got the lag's worth of no-contact samples).
  CHECK_FALSE(a.in_contact);
  CHECK(a.steps[0].is_final);
  // Two CFs were demonstrated, the window holds one: the newest, at index >= 1 of the run.
  CHECK(paths.back().first_step >= 1);
  int64_t run_id = paths.front().run_id;
  for (const auto& p : paths) CHECK(p.run_id == run_id);
}

namespace {
// Publishes `n` wrenches (seq from `seq0`) as fast as memq takes them: a backlog for the
// filter thread.
void burst(lcm::LCM& lcm, int64_t seq0, int n, const Wrench& w) {
  for (int i = 0; i < n; ++i) {
    const auto msg = test::make_wrench(seq0 + i, w, 1000000 + 1000 * (seq0 + i));
    lcm.publish("FT_WRENCH", &msg);
  }
}
}  // namespace

TEST_CASE("a backlog is not stale input; beyond max_backlog_ms the oldest are dropped, counted, reported") {
  const model::Model m = test::corner_model_with_facets();
  filter::FilterParams fp = small_filter();
  fp.particles = 4000;  // slow steps: a burst is a backlog of a second or so
  process::ProcessParams pp = test_params();
  pp.ring_capacity = 20000;
  Wrench w = Wrench::Zero();
  w << 0.5, 4.0, 0, 0, 0, -0.2;
  constexpr int kBurst = 5000;
  // Beliefs before the last fresh one, and statuses sent while steps were still to come: the
  // input stopped only after the burst, and is stale (rightly) once the ring is empty.
  auto none_stale_before_the_end = [](test::Collector& col, int64_t last_seq, uint64_t steps) {
    const auto beliefs = col.beliefs();
    size_t end = 0;
    for (size_t i = 0; i < beliefs.size(); ++i)
      if (!beliefs[i].stale && beliefs[i].wrench_seq == last_seq) end = i;
    int stale = 0;
    for (size_t i = 0; i < end; ++i) stale += beliefs[i].stale;
    for (const auto& s : col.statuses()) stale += s.stale_input && s.steps < static_cast<int64_t>(steps);
    return stale;
  };
  SECTION("no drops: the backlog is stepped, and input is never judged stale while it lasts") {
    pp.max_backlog_ms = 0;
    lcm::LCM lcm("memq://");
    test::Collector col(lcm);
    Running run(lcm, m, fp, pp);
    const auto t0 = std::chrono::steady_clock::now();
    burst(lcm, 1, kBurst, w);
    REQUIRE(col.wait_for([&] {
      for (const auto& b : col.beliefs()) if (!b.stale && b.wrench_seq == kBurst) return true;
      return false;
    }, 120));
    const double backlog_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    INFO("the burst took " << backlog_s << " s to step");
    CHECK(backlog_s > 0.1);  // a backlog twice the stale timeout at least
    CHECK(none_stale_before_the_end(col, kBurst, kBurst) == 0);
    run.finish();
    CHECK(run.report.steps == static_cast<uint64_t>(kBurst));
    CHECK(run.report.backlog_dropped == 0);
  }
  SECTION("max_backlog_ms 20: what waited longer is dropped, counted in CF_STATUS and the report") {
    pp.max_backlog_ms = 20;
    lcm::LCM lcm("memq://");
    test::Collector col(lcm);
    Running run(lcm, m, fp, pp);
    burst(lcm, 1, kBurst, w);
    REQUIRE(col.wait_for([&] {
      for (const auto& s : col.statuses()) if (s.backlog_dropped > 0 && s.queue_depth == 0) return true;
      return false;
    }, 60));
    run.finish();
    const auto statuses = col.statuses();
    CHECK(run.report.backlog_dropped > 0);
    CHECK(run.report.steps + run.report.backlog_dropped == static_cast<uint64_t>(kBurst));
    CHECK(statuses.back().backlog_dropped == static_cast<int64_t>(run.report.backlog_dropped));
    bool reported = false;
    for (const auto& s : statuses) reported = reported || s.last_error.find("max_backlog_ms") != std::string::npos;
    CHECK(reported);
    // Dropped wrenches are not "no input".
    CHECK(none_stale_before_the_end(col, kBurst, run.report.steps) == 0);
  }
  SECTION("SIGTERM (the stop flag) during a backlog: what is queued is stepped") {
    pp.max_backlog_ms = 0;
    lcm::LCM lcm("memq://");
    Running run(lcm, m, fp, pp);
    burst(lcm, 1, kBurst, w);
    // The LCM thread queues them all within a few ms; the filter is far behind. Stop.
    std::this_thread::sleep_for(std::chrono::milliseconds(60));
    run.finish();
    INFO("steps " << run.report.steps << ", drained " << run.report.drained_at_stop << ", dropped "
                  << run.report.dropped_at_stop);
    CHECK(run.report.drained_at_stop > 0);
    CHECK(run.report.dropped_at_stop == 0);
    CHECK(run.report.steps == run.report.wrenches_received);
  }
}

TEST_CASE("FT_WRENCH seqs that never arrived are counted in CF_STATUS.wrenches_lost and the report") {
  const model::Model m = test::corner_model_with_facets();
  lcm::LCM lcm("memq://");
  REQUIRE(lcm.good());
  test::Collector col(lcm);
  Running run(lcm, m, small_filter(), test_params());
  Wrench w = Wrench::Zero();
  w << 0.5, 4.0, 0, 0, 0, -0.2;
  // Seqs 1..300 with 50, 51 and 120 missing (lost), 200 sent twice (no loss), then the count
  // restarting at 1 after a second's pause (a restarted driver: no loss) with 5 missing.
  const std::vector<int64_t> missing = {50, 51, 120};
  int sent = 0;
  int64_t utime = 1000000;
  auto send = [&](int64_t seq) {
    const auto msg = test::make_wrench(seq, w, utime);
    utime += 1000;
    lcm.publish("FT_WRENCH", &msg);
    ++sent;
    pace();
  };
  for (int64_t s = 1; s <= 300; ++s) {
    if (std::find(missing.begin(), missing.end(), s) != missing.end()) continue;
    send(s);
    if (s == 200) send(s);
  }
  const uint8_t garbage[5] = {1, 2, 3, 4, 5};  // undecodable: no seq, no loss
  lcm.publish("FT_WRENCH", garbage, sizeof garbage);
  utime += 1000000;
  for (int64_t s = 1; s <= 10; ++s)
    if (s != 5) send(s);
  REQUIRE(col.wait_for([&] {
    const auto st = col.statuses();
    return !st.empty() && st.back().wrenches_lost == 4;
  }, 20));
  run.finish();
  CHECK(run.report.wrenches_received == static_cast<uint64_t>(sent));
  CHECK(run.report.wrenches_lost == 4);
  CHECK(run.report.seq_duplicates == 1);
  CHECK(run.report.seq_restarts == 1);
  CHECK(run.report.first_seq == 1);
  CHECK(run.report.last_seq == 10);
  CHECK(col.statuses().back().wrenches_lost == 4);
}
