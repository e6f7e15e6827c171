#include "estimator/offline/demo_input.h"

#include <lcm/lcm-cpp.hpp>

#include <cfid/wrench_t.hpp>

#include <fstream>

#include "common/demo_csv.h"
#include "common/errors.h"
#include "estimator/filter/filter.h"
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
                                    DemoReadReport* report, const filter::FilterParams* measurement) {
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
  int64_t first = 0, last = 0;  // utimes of the first and the last sample taken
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
    // The live estimator's rule (lcmtypes/wire_check.h), with the log's time as the receipt.
    if (const char* problem = wire::utime_problem(msg.utime, e->timestamp)) {
      ++r.out_of_order;
      note(std::string(problem) + " (" + std::to_string(msg.utime) + "), skipped");
      continue;
    }
    WrenchSample s;
    for (int i = 0; i < 3; ++i) {
      s.w[i] = msg.force[i];
      s.w[3 + i] = msg.torque[i];
    }
    if (measurement) {
      const filter::InputProblem problem = filter::input_problem(s.w, *measurement);
      if (problem != filter::InputProblem::kNone) {
        ++r.invalid;
        const bool implausible = problem == filter::InputProblem::kImplausible;
        r.implausible += implausible;
        note(implausible ? "beyond filter.max_force / max_torque, skipped" : "NaN or infinite value, skipped");
        continue;
      }
    }
    // Only samples taken set the order and the first time.
    if (!out.empty() && msg.utime <= last) {
      ++r.out_of_order;
      note("utime " + std::to_string(msg.utime) + " does not increase, skipped");
      continue;
    }
    if (out.empty()) first = msg.utime;
    last = msg.utime;
    s.t = static_cast<double>(msg.utime - first) * 1e-6;  // both >= 0: no overflow
    out.push_back(s);
  }
  if (out.empty())
    throw InputError(path + ": no decodable " + channel + " events (cfid.wrench_t) in the log");
  return out;
}

}  // namespace cfid::offline
