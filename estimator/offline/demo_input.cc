#include "estimator/offline/demo_input.h"

#include <lcm/lcm-cpp.hpp>

#include <cfid/wrench_t.hpp>

#include <fstream>

#include "common/demo_csv.h"
#include "common/errors.h"
#include "lcmtypes/wire_check.h"

namespace cfid::offline {

namespace {

bool looks_like_lcm_log(const std::string& path) {
  if (path.size() >= 7 && path.compare(path.size() - 7, 7, ".lcmlog") == 0) return true;
  std::ifstream in(path, std::ios::binary);
  unsigned char magic[4] = {0, 0, 0, 0};
  in.read(reinterpret_cast<char*>(magic), 4);
  return in.gcount() == 4 && magic[0] == 0xED && magic[1] == 0xA1 && magic[2] == 0xDA &&
         magic[3] == 0x01;
}

}  // namespace

std::vector<WrenchSample> read_demo(const std::string& path, const std::string& channel,
                                    DemoReadReport* report) {
  DemoReadReport local;
  DemoReadReport& r = report ? *report : local;
  if (!looks_like_lcm_log(path)) return read_demo_csv(path);
  {
    std::ifstream probe(path);
    if (!probe) throw InputError(path + ": cannot open file");
  }
  lcm::LogFile log(path, "r");
  if (!log.good()) throw InputError(path + ": cannot open as an LCM log");
  std::vector<WrenchSample> out;
  int64_t first = 0;
  bool have_first = false;
  int64_t event_number = 0;  // 1-based, over every event of the log
  auto note = [&](const std::string& what) {
    if (r.problems.size() < DemoReadReport::kMaxProblems)
      r.problems.push_back(path + ": event " + std::to_string(event_number) + " (" + channel + "): " + what);
  };
  while (const lcm::LogEvent* e = log.readNextEvent()) {
    ++event_number;
    if (e->channel != channel) continue;
    ++r.events;
    cfid::wrench_t msg;
    std::string why;
    if (e->datalen < 0 || !wire::decode_checked(e->data, static_cast<size_t>(e->datalen), msg, &why)) {
      ++r.decode_errors;
      note(why + ", skipped");
      continue;
    }
    if (!have_first) {
      first = msg.utime;
      have_first = true;
    }
    int64_t since_first = 0;
    if (__builtin_sub_overflow(msg.utime, first, &since_first)) {
      ++r.out_of_order;
      note("utime " + std::to_string(msg.utime) + " is out of range, skipped");
      continue;
    }
    WrenchSample s;
    s.t = static_cast<double>(since_first) * 1e-6;
    for (int i = 0; i < 3; ++i) {
      s.w[i] = msg.force[i];
      s.w[3 + i] = msg.torque[i];
    }
    if (!out.empty() && !(s.t > out.back().t)) {
      ++r.out_of_order;
      note("utime " + std::to_string(msg.utime) + " does not increase, skipped");
      continue;
    }
    out.push_back(s);
  }
  if (out.empty())
    throw InputError(path + ": no decodable " + channel + " events (cfid.wrench_t) in the log");
  return out;
}

}  // namespace cfid::offline
