// wire_roundtrip: a wrench encoded with the installed LCM types passes the installed
// pre-decode check and decodes to what went in; a truncated encoding is refused.
#include <cstdio>
#include <string>
#include <vector>

#include <cfid/wrench_t.hpp>

#include "lcmtypes/wire_check.h"

int main() {
  cfid::wrench_t w{};
  w.utime = 1234567;
  w.seq = 42;
  w.force[0] = 1.5;
  w.torque[2] = -0.25;
  w.status = cfid::wrench_t::BIASED;
  std::vector<char> buf(w.getEncodedSize());
  w.encode(buf.data(), 0, static_cast<int>(buf.size()));
  const std::string whole = cfid::wire::check_wire<cfid::wrench_t>(buf.data(), buf.size());
  const std::string cut = cfid::wire::check_wire<cfid::wrench_t>(buf.data(), buf.size() - 1);
  cfid::wrench_t back{};
  back.decode(buf.data(), 0, static_cast<int>(buf.size()));
  const bool ok = whole.empty() && !cut.empty() && back.seq == 42 && back.force[0] == 1.5 &&
                  back.torque[2] == -0.25 && back.status == cfid::wrench_t::BIASED;
  std::printf("wire_roundtrip: %s (truncated: %s)\n", ok ? "ok" : "FAILED", cut.c_str());
  return ok ? 0 : 1;
}
