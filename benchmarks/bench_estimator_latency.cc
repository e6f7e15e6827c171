// cfid-bench-estimator-latency: latency from an FT_WRENCH publish to the receipt of its
// CF_BELIEF in another process (a real cfid-estimator started here), at a fixed rate, with the
// estimator's deadline misses and resident memory (VmRSS / VmHWM from /proc) against its budget.
//
//   cfid-bench-estimator-latency --model M.cfm [--config config/estimator.yaml]
//       [--duration 60] [--rate 1000] [--lcm-url udpm://239.255.76.67:7659?ttl=0]
//       [--demo D.csv] [--estimator PATH] [--start-timeout 120] [--realtime]
// Wrenches come from --demo, or from a random walk simulated through the model, looped.
// Every exit path (an estimator that exits at start or loads its model for longer than
// --start-timeout, a failed publish, an exception) stops and joins the LCM thread and ends
// the estimator it started: tests/tools/test_bench_latency_start.sh.
#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <lcm/lcm-cpp.hpp>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <cfid/cf_belief_t.hpp>
#include <cfid/cf_model_t.hpp>
#include <cfid/cf_status_t.hpp>
#include <cfid/wrench_t.hpp>

#include "common/demo_csv.h"
#include "common/errors.h"
#include "estimator/model/model_file.h"
#include "estimator/simulate/simulate.h"
#include <map>

namespace {

int64_t mono_ns() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

// "VmRSS:  1234 kB" -> bytes; 0 when absent.
size_t proc_status_bytes(pid_t pid, const char* key) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  const size_t n = std::strlen(key);
  while (std::getline(in, line))
    if (line.compare(0, n, key) == 0 && line.size() > n && line[n] == ':')
      return static_cast<size_t>(std::stoll(line.substr(n + 1))) * 1024;
  return 0;
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  const size_t k = std::min(v.size() - 1, static_cast<size_t>(q * (v.size() - 1) + 0.5));
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return v[k];
}

struct Listener {
  std::mutex mutex;
  const std::vector<int64_t>* sent_ns = nullptr;
  std::vector<double> latency_us;
  uint64_t beliefs = 0, stale = 0, unknown = 0;
  bool have_model = false;
  cfid::cf_status_t last_status{};
  bool have_status = false;
  std::vector<double> step_medians_us;  // per status period that ran steps
  double step_max_us = 0;
  int64_t last_steps = 0;

  void on_belief(const lcm::ReceiveBuffer*, const std::string&, const cfid::cf_belief_t* b) {
    const int64_t now = mono_ns();
    std::lock_guard<std::mutex> lock(mutex);
    ++beliefs;
    if (b->stale) {
      ++stale;
      return;
    }
    if (b->wrench_seq < 0 || b->wrench_seq >= static_cast<int64_t>(sent_ns->size()) ||
        (*sent_ns)[b->wrench_seq] == 0) {
      ++unknown;
      return;
    }
    latency_us.push_back((now - (*sent_ns)[b->wrench_seq]) * 1e-3);
  }
  void on_model(const lcm::ReceiveBuffer*, const std::string&, const cfid::cf_model_t*) {
    std::lock_guard<std::mutex> lock(mutex);
    have_model = true;
  }
  void on_status(const lcm::ReceiveBuffer*, const std::string&, const cfid::cf_status_t* s) {
    std::lock_guard<std::mutex> lock(mutex);
    last_status = *s;
    have_status = true;
    if (s->steps > last_steps) {
      step_medians_us.push_back(s->step_time_median_us);
      step_max_us = std::max<double>(step_max_us, s->step_time_max_us);
    }
    last_steps = s->steps;
  }
};

std::string self_dir() {
  char buf[4096];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) return ".";
  buf[n] = 0;
  std::string p(buf);
  return p.substr(0, p.find_last_of('/'));
}

int run(int argc, char** argv) {
  using namespace cfid;
  // benchmarks link cfid_all only (no tools/args): a small --key value parser.
  struct Options {
    std::map<std::string, std::string> values = {
        {"config", "config/estimator.yaml"}, {"duration", "60"}, {"rate", "1000"},
        {"lcm-url", "udpm://239.255.76.67:7659?ttl=0"}, {"start-timeout", "120"}};
    bool has(const std::string& k) const { return values.count(k) > 0; }
    std::string get(const std::string& k) const { return has(k) ? values.at(k) : std::string(); }
    double get_double(const std::string& k) const {
      char* end = nullptr;
      const std::string v = get(k);
      const double d = std::strtod(v.c_str(), &end);
      if (v.empty() || *end) throw InputError("--" + k + ": '" + v + "' is not a number");
      return d;
    }
  } parser;
  const char* usage =
      "usage: cfid-bench-estimator-latency --model M.cfm [--config FILE] [--duration S] [--rate HZ]\n"
      "       [--lcm-url URL] [--demo D.csv] [--estimator PATH] [--start-timeout S] [--realtime]\n"
      "--start-timeout: seconds the estimator may take to load its model and send CF_MODEL (120)\n";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      std::fputs(usage, stdout);
      return kExitOk;
    }
    if (a == "--realtime") {
      parser.values["realtime"] = "1";
      continue;
    }
    static const char* known[] = {"--model",    "--config",    "--duration",     "--rate",
                                  "--lcm-url", "--demo", "--estimator", "--start-timeout"};
    bool ok = false;
    for (const char* k : known) ok = ok || a == k;
    if (!ok || i + 1 >= argc) throw InputError("unknown option or missing value: '" + a + "'\n" + usage);
    parser.values[a.substr(2)] = argv[++i];
  }
  if (!parser.has("model")) throw InputError("--model is required");
  const double duration = parser.get_double("duration");
  const double rate = parser.get_double("rate");
  if (!(duration > 0 && duration <= 86400)) throw InputError("--duration: must be in (0, 86400]");
  if (!(rate > 0 && rate <= 100000)) throw InputError("--rate: must be in (0, 100000]");
  const double start_timeout = parser.get_double("start-timeout");
  if (!(start_timeout > 0 && start_timeout <= 3600)) throw InputError("--start-timeout: must be in (0, 3600]");
  const std::string url = parser.get("lcm-url");
  const std::string model_path = parser.get("model");
  const model::Model model = model::load_model(model_path);

  std::vector<WrenchSample> samples;
  if (parser.has("demo")) {
    samples = read_demo_csv(parser.get("demo"));
  } else {
    simulate::SimParams sp;
    sp.walk_length = {6, 10};
    std::vector<std::string> walk = simulate::random_walk(model, sp, 7);
    samples = simulate::simulate(model, walk, sp).samples;
  }

  const long total = static_cast<long>(duration * rate);
  std::vector<int64_t> sent_ns(static_cast<size_t>(total), 0);
  Listener listener;
  listener.sent_ns = &sent_ns;
  listener.latency_us.reserve(static_cast<size_t>(total));
  lcm::LCM lcm(url);
  if (!lcm.good()) throw IoError("LCM: cannot open " + url);
  lcm.subscribe("CF_BELIEF", &Listener::on_belief, &listener)->setQueueCapacity(100000);
  lcm.subscribe("CF_MODEL", &Listener::on_model, &listener);
  lcm.subscribe("CF_STATUS", &Listener::on_status, &listener);
  // The LCM thread, stopped and joined on every way out of this function (a thread destroyed
  // while joinable is std::terminate).
  struct Pump {
    lcm::LCM& lcm;
    std::atomic<bool> stop{false};
    std::thread thread;
    explicit Pump(lcm::LCM& l) : lcm(l), thread([this] {
      while (!stop) lcm.handleTimeout(10);
    }) {}
    void join() {
      stop = true;
      if (thread.joinable()) thread.join();
    }
    ~Pump() { join(); }
  } pump(lcm);

  const std::string estimator = parser.has("estimator") ? parser.get("estimator") : self_dir() + "/cfid-estimator";
  std::vector<std::string> args = {estimator, "--model", model_path, "--config", parser.get("config"),
                                   "--lcm-url", url};
  if (parser.has("realtime")) args.push_back("--realtime");
  const pid_t pid = fork();
  if (pid < 0) throw IoError("fork failed");
  if (pid == 0) {
    const int devnull = open("/dev/null", O_WRONLY);
    dup2(devnull, 1);
    std::vector<char*> av;
    for (auto& a : args) av.push_back(const_cast<char*>(a.c_str()));
    av.push_back(nullptr);
    execv(estimator.c_str(), av.data());
    _exit(127);
  }
  // The estimator, ended (SIGKILL) and reaped on any way out that did not end it already.
  struct Child {
    pid_t pid;
    bool reaped = false;
    int finish(int sig) {
      if (reaped) return -1;
      kill(pid, sig);
      int status = 0;
      while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
      }
      reaped = true;
      return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    }
    ~Child() { finish(SIGKILL); }
  } child{pid};
  auto finish_child = [&](int sig) { return child.finish(sig); };
  const int64_t ready_deadline = mono_ns() + static_cast<int64_t>(start_timeout * 1e9);
  for (;;) {
    {
      std::lock_guard<std::mutex> lock(listener.mutex);
      if (listener.have_model) break;
    }
    int status;
    if (waitpid(pid, &status, WNOHANG) == pid) {
      child.reaped = true;
      throw IoError("cfid-estimator exited at start (" +
                    (WIFEXITED(status) ? "exit " + std::to_string(WEXITSTATUS(status))
                                       : "signal " + std::to_string(WTERMSIG(status))) + ")");
    }
    if (mono_ns() > ready_deadline) {
      finish_child(SIGKILL);
      char text[128];
      std::snprintf(text, sizeof text, "cfid-estimator: no CF_MODEL within %.1f s (--start-timeout)", start_timeout);
      throw IoError(text);
    }
    usleep(10000);
  }

  std::printf("publishing %ld wrenches at %.0f Hz for %.1f s on %s\n", total, rate, duration, url.c_str());
  std::fflush(stdout);
  size_t rss_max = 0;
  const int64_t period_ns = static_cast<int64_t>(1e9 / rate);
  const int64_t t0 = mono_ns();
  int64_t late_sends = 0;
  int64_t next_rss = t0;
  cfid::wrench_t msg{};
  for (long i = 0; i < total; ++i) {
    const int64_t due = t0 + i * period_ns;
    timespec ts{static_cast<time_t>(due / 1000000000), static_cast<long>(due % 1000000000)};
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
    const WrenchSample& s = samples[static_cast<size_t>(i) % samples.size()];
    msg.utime = i * 1000000 / static_cast<long>(rate);
    msg.seq = i;
    for (int k = 0; k < 3; ++k) msg.force[k] = s.w[k], msg.torque[k] = s.w[3 + k];
    msg.status = cfid::wrench_t::BIASED | cfid::wrench_t::COMPENSATED;
    const int64_t now = mono_ns();
    if (now - due > period_ns) ++late_sends;
    sent_ns[static_cast<size_t>(i)] = now;
    lcm.publish("FT_WRENCH", &msg);
    if (now >= next_rss) {
      rss_max = std::max(rss_max, proc_status_bytes(pid, "VmRSS"));
      next_rss = now + 1000000000;
    }
  }
  usleep(300000);  // the last beliefs and a status
  const size_t rss = proc_status_bytes(pid, "VmRSS");
  const size_t hwm = proc_status_bytes(pid, "VmHWM");
  rss_max = std::max(rss_max, rss);
  const int code = finish_child(SIGTERM);
  pump.join();

  std::lock_guard<std::mutex> lock(listener.mutex);
  const auto& lat = listener.latency_us;
  const double mib = 1024.0 * 1024.0;
  std::printf("beliefs received: %zu of %ld (%ld lost), %llu stale, %llu unknown seq\n", lat.size(),
              total, total - static_cast<long>(lat.size()),
              static_cast<unsigned long long>(listener.stale),
              static_cast<unsigned long long>(listener.unknown));
  std::printf("latency FT_WRENCH publish -> CF_BELIEF receipt (us): median %.1f  p90 %.1f  p99 %.1f  "
              "p99.9 %.1f  max %.1f\n",
              percentile(lat, 0.5), percentile(lat, 0.9), percentile(lat, 0.99),
              percentile(lat, 0.999), lat.empty() ? 0.0 : *std::max_element(lat.begin(), lat.end()));
  long over_period = 0;
  for (double l : lat) over_period += l > 1e6 / rate;
  std::printf("beliefs later than one sample period (%.0f us): %ld (%.3f%%)\n", 1e6 / rate, over_period,
              lat.empty() ? 0.0 : 100.0 * over_period / lat.size());
  if (listener.have_status) {
    const auto& s = listener.last_status;
    std::printf("estimator: %lld steps, %lld deadline misses (step > period), %lld ring overflows, "
                "%lld invalid, step time median %.1f us (median over status periods), max %.1f us, "
                "%d particles\n",
                static_cast<long long>(s.steps), static_cast<long long>(s.deadline_misses),
                static_cast<long long>(s.queue_overflows), static_cast<long long>(s.invalid_inputs),
                percentile(listener.step_medians_us, 0.5), listener.step_max_us, s.particles);
    std::printf("memory: VmRSS %.2f MiB (max seen %.2f MiB), VmHWM %.2f MiB; planned %.2f MiB of a "
                "%.2f MiB budget (VmHWM / budget %.2f)\n",
                rss / mib, rss_max / mib, hwm / mib, s.memory_in_use / mib, s.memory_budget / mib,
                s.memory_budget > 0 ? hwm / static_cast<double>(s.memory_budget) : 0.0);
  }
  std::printf("publisher sends later than one period: %lld; estimator exit code on SIGTERM: %d\n",
              static_cast<long long>(late_sends), code);
  return code == 0 ? kExitOk : kExitFailure;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const cfid::InputError& e) {
    std::fprintf(stderr, "cfid-bench-estimator-latency: %s\n", e.what());
    return cfid::kExitBadInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "cfid-bench-estimator-latency: %s\n", e.what());
    return cfid::kExitFailure;
  }
}
