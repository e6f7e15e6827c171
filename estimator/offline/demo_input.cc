#include "estimator/offline/demo_input.h"

#include <lcm/lcm-cpp.hpp>

#include <cfid/wrench_t.hpp>

#include <fstream>

#include "common/demo_csv.h"
#include "common/errors.h"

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
  while (const lcm::LogEvent* e = log.readNextEvent()) {
    if (e->channel != channel) continue;
    ++r.events;
    cfid::wrench_t msg;
    if (msg.decode(e->data, 0, e->datalen) < 0) {
      ++r.decode_errors;
      continue;
    }
    if (!have_first) {
      first = msg.utime;
      have_first = true;
    }
    WrenchSample s;
    s.t = static_cast<double>(msg.utime - first) * 1e-6;
    for (int i = 0; i < 3; ++i) {
      s.w[i] = msg.force[i];
      s.w[3 + i] = msg.torque[i];
    }
    if (!out.empty() && !(s.t > out.back().t)) {
      ++r.out_of_order;
      continue;
    }
    out.push_back(s);
  }
  if (out.empty())
    throw InputError(path + ": no decodable " + channel + " events (cfid.wrench_t) in the log");
  return out;
}

}  // namespace cfid::offline
