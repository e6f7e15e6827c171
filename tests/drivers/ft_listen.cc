// cfid-test-ft-listen URL SECONDS [COUNT]: prints FT_WRENCH and FT_STATUS messages as text
// lines until SECONDS pass or COUNT wrenches arrived (the python peers read them).
//   W seq utime status fx fy fz tx ty tz recv_us
//   S samples frames_received malformed wrong_dlc unknown_opcodes stray_ids incomplete stale
//     transport_errors reconnects sequence_gaps frames_dropped frames_late connected biased
//     sensor... | last_error
#include <cfid/ft_status_t.hpp>
#include <cfid/wrench_t.hpp>
#include <lcm/lcm-cpp.hpp>
#include <time.h>

#include <cstdio>
#include <cstdlib>
#include <string>

namespace {
long long now_us() {
  timespec ts;
  clock_gettime(CLOCK_REALTIME, &ts);
  return ts.tv_sec * 1000000LL + ts.tv_nsec / 1000;
}
struct Printer {
  long count = 0;
  void wrench(const lcm::ReceiveBuffer*, const std::string&, const cfid::wrench_t* m) {
    std::printf("W %lld %lld %d %.17g %.17g %.17g %.17g %.17g %.17g %lld\n", (long long)m->seq,
                (long long)m->utime, m->status, m->force[0], m->force[1], m->force[2], m->torque[0],
                m->torque[1], m->torque[2], now_us());
    ++count;
  }
  void status(const lcm::ReceiveBuffer*, const std::string&, const cfid::ft_status_t* m) {
    std::printf("S %lld %lld %lld %lld %lld %lld %lld %lld %lld %lld %lld %lld %lld %d %d %s | %s\n", (long long)m->samples,
                (long long)m->frames_received, (long long)m->frames_malformed, (long long)m->wrong_dlc,
                (long long)m->unknown_opcodes, (long long)m->stray_ids, (long long)m->incomplete_samples,
                (long long)m->stale_samples, (long long)m->transport_errors, (long long)m->reconnects,
                (long long)m->sequence_gaps, (long long)m->frames_dropped, (long long)m->frames_late,
                m->connected ? 1 : 0, m->biased ? 1 : 0, m->sensor.c_str(), m->last_error.c_str());
  }
};
}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: cfid-test-ft-listen URL SECONDS [COUNT]\n");
    return 2;
  }
  lcm::LCM lcm(argv[1]);
  if (!lcm.good()) return 1;
  Printer p;
  lcm.subscribe("FT_WRENCH", &Printer::wrench, &p);
  lcm.subscribe("FT_STATUS", &Printer::status, &p);
  const long limit = argc > 3 ? std::atol(argv[3]) : 0;
  const long long end = now_us() + static_cast<long long>(std::atof(argv[2]) * 1e6);
  std::printf("READY\n");
  std::fflush(stdout);
  while (now_us() < end && (limit == 0 || p.count < limit)) {
    lcm.handleTimeout(50);
    std::fflush(stdout);
  }
  return 0;
}
