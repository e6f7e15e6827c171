// Figures of the F/T driver:
//  1. per sample, in-process: decode (two gauge frames), compensate (bias, payload, frames)
//     and publish FT_RAW + FT_WRENCH on udpm: median and p99;
//  2. CPU use of the cfid-ft-driver process at 7 kHz input, with the simulated sensor and
//     over a pty speaking slcan (this program is the adapter and the sensor);
//  3. latency from the second gauge frame written on the pty to FT_WRENCH received here, in
//     another process than the driver.
//   build/bin/cfid-ft-bench-ft-driver [--seconds S]     (run from the repository root)
#include <cfid/wrench_t.hpp>
#include <fcntl.h>
#include <lcm/lcm-cpp.hpp>
#include <poll.h>
#include <pty.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <deque>
#include <fstream>
#include <string>
#include <vector>

#include "drivers/process/driver_params.h"
#include "drivers/process/ft_driver.h"
#include "drivers/sensor/ati_netcan.h"
#include "drivers/transport/slcan.h"

using namespace cfid::drivers;

namespace {

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(p * (v.size() - 1) + 0.5))];
}

double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

class NullTransport : public CanTransport {
 public:
  void open() override {}
  void close() override {}
  bool send(const CanFrame&) override { return true; }
  int receive(CanFrame*, int, int64_t, int) override { return 0; }
  bool connected() const override { return true; }
  std::string describe() const override { return "null:"; }
};

std::string exe_dir() {
  char buf[4096];
  ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) return "build/bin";
  buf[n] = 0;
  std::string s(buf);
  return s.substr(0, s.find_last_of('/'));
}

std::string write_temp(const std::string& name, const std::string& text) {
  const std::string path = "/tmp/cfid-bench-ft-" + std::to_string(getpid()) + "-" + name;
  std::ofstream(path) << text;
  return path;
}

std::string sim_csv(double seconds) {
  std::string s = "t,fx,fy,fz,tx,ty,tz\n";
  char line[160];
  for (int i = 0; i < static_cast<int>(seconds * 1000); ++i) {
    const double t = i * 0.001;
    std::snprintf(line, sizeof line, "%.3f,%.4f,%.4f,%.4f,%.5f,%.5f,%.5f\n", t, 3 * std::sin(t), -2.0, 5 * std::cos(t),
                  0.1, 0.05 * std::sin(3 * t), -0.02);
    s += line;
  }
  return write_temp("sim.csv", s);
}

const char* kCompensation =
    "bias: {tare_at_start: false, initial: [0.1, 0.2, 0.3, 0.01, 0.02, 0.03]}\n"
    "payload: {gripper: {mass: 0.6, com: [0, 0, 0.045]}, object: {mass: 0.2, com: [0, 0.01, 0.12]}}\n"
    "gravity: {source: fixed, fixed: [0, 0, -9.81]}\n"
    "frames: {sensor_to_gripper: {translation: [0, 0, 0.03], rpy: [0, 0, 0.7]}, gripper_to_object: {translation: [0.02, 0, 0.09]}}\n";

// --- 1 ------------------------------------------------------------------------------------
void per_sample(int n) {
  const DriverParams p = parse_driver_params(std::string("transport: {url: 'slcan:/dev/null'}\nsensor: {calibration: {matrix: "
                                                         "[[1,0,0,0,0,0],[0,1,0,0,0,0],[0,0,1,0,0,0],[0,0,0,1,0,0],[0,0,0,0,1,0],[0,0,0,0,0,1]], "
                                                         "counts_per_force: 100, counts_per_torque: 1000}}\n") +
                                                 kCompensation,
                                             "bench.yaml");
  lcm::LCM lcm("udpm://239.255.76.67:7703?ttl=0");
  FtDriver driver(p, lcm, std::make_unique<NullTransport>());
  AtiNetCanDecoder decoder(0);
  decoder.set_calibration(simulated_calibration());
  AtiNetCanEmulator emu(simulated_calibration(), {});
  std::vector<double> decode_us, total_us;
  decode_us.reserve(n);
  total_us.reserve(n);
  RawSample s[2];
  for (int i = 0; i < n; ++i) {
    CanFrame a, b;
    AtiNetCanEmulator::gauge_frames(0, emu.gauges_for((cfid::Wrench() << i % 7, 2, 3, 0.1, 0.2, 0.3).finished()), 0, a, b);
    const auto t0 = std::chrono::steady_clock::now();
    decoder.on_frame(a, s);
    const int k = decoder.on_frame(b, s);
    const auto t1 = std::chrono::steady_clock::now();
    if (k == 1) driver.handle_sample(s[0]);
    const auto t2 = std::chrono::steady_clock::now();
    decode_us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    total_us.push_back(std::chrono::duration<double, std::micro>(t2 - t0).count());
  }
  std::printf("per sample (%d samples, in-process, udpm ttl 0):\n", n);
  std::printf("  decode 2 frames:                     median %.2f us, p99 %.2f us\n", percentile(decode_us, 0.5), percentile(decode_us, 0.99));
  std::printf("  decode + compensate + publish x2:    median %.2f us, p99 %.2f us\n", percentile(total_us, 0.5), percentile(total_us, 0.99));
}

// --- a child cfid-ft-driver ----------------------------------------------------------------
pid_t spawn_driver(const std::string& config, const std::string& url, double seconds) {
  const std::string exe = exe_dir() + "/cfid-ft-driver";
  const std::string dur = std::to_string(seconds);
  pid_t pid = fork();
  if (pid == 0) {
    int devnull = open("/dev/null", O_WRONLY);
    dup2(devnull, 2);
    execl(exe.c_str(), exe.c_str(), "--config", config.c_str(), "--lcm-url", url.c_str(), "--duration", dur.c_str(),
          static_cast<char*>(nullptr));
    _exit(127);
  }
  return pid;
}

struct ChildUse {
  double cpu_s = 0, wall_s = 0;
  int status = 0;
};

ChildUse wait_child(pid_t pid, double t_start) {
  ChildUse u;
  rusage ru{};
  wait4(pid, &u.status, 0, &ru);
  u.wall_s = now_s() - t_start;
  u.cpu_s = ru.ru_utime.tv_sec + ru.ru_utime.tv_usec * 1e-6 + ru.ru_stime.tv_sec + ru.ru_stime.tv_usec * 1e-6;
  return u;
}

// --- the adapter + sensor on a pty master ---------------------------------------------------
struct PtyPeer {
  int master = -1;
  std::string slave_path;
  SlcanParser parser;
  AtiNetCanEmulator emu{simulated_calibration(), {}};
  std::vector<SlcanEvent> events;
  long polls = 0;
  // Poll k is answered with fx = (k mod 3000) * 0.1 N - 150 N, so that each wrench names
  // its poll; written_us[k mod 3000] is when its answer was written.
  std::vector<int64_t> written_us = std::vector<int64_t>(3000, 0);

  PtyPeer() {
    int slave = -1;
    char name[256];
    if (openpty(&master, &slave, name, nullptr, nullptr) != 0) throw std::runtime_error("openpty failed");
    termios t;
    tcgetattr(slave, &t);
    cfmakeraw(&t);
    tcsetattr(slave, TCSANOW, &t);
    slave_path = name;
    // keep `slave` open: the pty stays up across the driver's open/close
  }
  void write_all(const std::string& s) {
    size_t off = 0;
    while (off < s.size()) {
      ssize_t n = ::write(master, s.data() + off, s.size() - off);
      if (n > 0) off += n;
      else if (errno != EINTR && errno != EAGAIN) return;
    }
  }
  void serve_readable() {
    char buf[4096];
    ssize_t n = ::read(master, buf, sizeof buf);
    if (n <= 0) return;
    events.clear();
    parser.feed(buf, n, events);
    for (const auto& e : events) {
      if (e.kind == SlcanEvent::kFrame) {
        CanFrame out[3];
        const double fx = (polls % 3000) * 0.1 - 150;
        const int k = emu.respond(e.frame, (cfid::Wrench() << fx, 2, 3, 0.1, 0.2, 0.3).finished(), 0, out);
        std::string reply = "z\r";
        for (int i = 0; i < k; ++i) reply += SlcanParser::format_frame_command(out[i]);
        write_all(reply);
        if ((e.frame.id & 0xF) == 0 && e.frame.dlc == 0) {
          written_us[polls % 3000] = wall_utime();
          ++polls;
        }
      } else if (e.kind == SlcanEvent::kInfo && e.text == "V") {
        write_all("V1013\r");
      } else {
        write_all("\r");
      }
    }
  }
};

std::string slcan_config(const std::string& dev, double rate, bool compensate) {
  return write_temp("slcan.yaml", "transport: {url: 'slcan:" + dev + "'}\nsensor: {poll_rate_hz: " + std::to_string(rate) +
                                      ", info_timeout_ms: 500}\nbias: {tare_at_start: false}\n" +
                                      (compensate ? kCompensation : ""));
}

// --- 2 ------------------------------------------------------------------------------------
void cpu_sim(double seconds) {
  const std::string csv = sim_csv(seconds + 2);
  const std::string cfg = write_temp("sim.yaml", "transport: {url: 'sim:" + csv + "'}\nsensor: {poll_rate_hz: 7000}\nsim: {lead_in_s: 0}\n" +
                                                     kCompensation);
  const double t0 = now_s();
  pid_t pid = spawn_driver(cfg, "udpm://239.255.76.67:7704?ttl=0", seconds);
  const ChildUse u = wait_child(pid, t0);
  std::printf("CPU at 7 kHz, sim sensor:  %.1f%% of one core (%.2f s CPU over %.2f s, exit %d)\n", 100 * u.cpu_s / u.wall_s,
              u.cpu_s, u.wall_s, WEXITSTATUS(u.status));
  unlink(cfg.c_str());
  unlink(csv.c_str());
}

void pty_run(double seconds, double rate, bool latency) {
  PtyPeer peer;
  const std::string url = "udpm://239.255.76.67:7705?ttl=0";
  lcm::LCM lcm(url);
  std::vector<double> lat_us;
  long wrenches = 0;
  struct Sub {
    PtyPeer* peer;
    std::vector<double>* lat;
    long* count;
    void on(const lcm::ReceiveBuffer*, const std::string&, const cfid::wrench_t* m) {
      const int64_t now = wall_utime();
      ++*count;
      if (m->status & (cfid::wrench_t::STALE | cfid::wrench_t::INCOMPLETE)) return;
      const long k = std::lround((m->force[0] + 150) / 0.1);
      if (k < 0 || k >= 3000) return;
      if (peer->written_us[k] > 0) lat->push_back(static_cast<double>(now - peer->written_us[k]));
    }
  } sub{&peer, &lat_us, &wrenches};
  lcm.subscribe("FT_WRENCH", &Sub::on, &sub);
  const std::string cfg = slcan_config(peer.slave_path, rate, !latency);
  const double t0 = now_s();
  pid_t pid = spawn_driver(cfg, url, seconds);
  bool streaming = false;
  ChildUse u;
  bool exited = false;
  while (now_s() - t0 < seconds + 10) {
    rusage ru{};
    if (wait4(pid, &u.status, WNOHANG, &ru) == pid) {
      u.wall_s = now_s() - t0;
      u.cpu_s = ru.ru_utime.tv_sec + ru.ru_utime.tv_usec * 1e-6 + ru.ru_stime.tv_sec + ru.ru_stime.tv_usec * 1e-6;
      exited = true;
      break;
    }
    pollfd fds[2] = {{peer.master, POLLIN, 0}, {lcm.getFileno(), POLLIN, 0}};
    ::poll(fds, 2, 20);
    if (fds[0].revents & POLLIN) peer.serve_readable();
    if (fds[1].revents & POLLIN) lcm.handleTimeout(0);
    if (!streaming && peer.polls > 0) {
      streaming = true;
      lat_us.clear();
    }
  }
  if (!exited) {
    kill(pid, SIGKILL);
    u = wait_child(pid, t0);
  }
  if (latency) {
    std::printf("latency pty frame written -> FT_WRENCH received in another process (%.0f Hz polls, %zu samples):\n"
                "  median %.0f us, p99 %.0f us, max %.0f us\n",
                rate, lat_us.size(), percentile(lat_us, 0.5), percentile(lat_us, 0.99), percentile(lat_us, 1.0));
  } else {
    std::printf("CPU at %.0f Hz, slcan over a pty: %.1f%% of one core (%.2f s CPU over %.2f s; %ld polls answered, %ld wrenches)\n", rate,
                100 * u.cpu_s / u.wall_s, u.cpu_s, u.wall_s, peer.polls, wrenches);
  }
  unlink(cfg.c_str());
}

}  // namespace

int main(int argc, char** argv) {
  double seconds = 5;
  for (int i = 1; i + 1 < argc; ++i) {
    if (!std::strcmp(argv[i], "--seconds")) seconds = std::atof(argv[i + 1]);
  }
  signal(SIGPIPE, SIG_IGN);
  per_sample(50000);
  cpu_sim(seconds);
  pty_run(seconds, 7000, false);
  pty_run(seconds, 500, true);
  return 0;
}
