// candump log lines (drivers/transport/candump.h), built with float-cast-overflow checks like
// the whole fuzz set (a timestamp becomes integer microseconds). Input: lines. Properties: a
// frame line formats (format_candump_line) into a line that parses to the same frame,
// interface and time (within the double's resolution); every malformed line says why.
#include <cstdlib>
#include <string>

#include "drivers/transport/candump.h"
#include "tests/fuzz/fuzz_util.h"

using namespace cfid;
using drivers::CandumpLine;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  size_t start = 0;
  while (start <= text.size()) {
    size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    const CandumpLine a = drivers::parse_candump_line(text.substr(start, end - start));
    start = end + 1;
    if (a.kind == CandumpLine::kMalformed) CFID_FUZZ_CHECK(!a.problem.empty());
    // Error frames are left out: a CanFrame has no error flag for format_candump_line to write.
    if (a.kind != CandumpLine::kFrame) continue;
    CFID_FUZZ_CHECK(a.frame.dlc <= 8 && a.frame.device_utime >= 0);
    const std::string line = drivers::format_candump_line(a.frame, a.interface);
    const CandumpLine b = drivers::parse_candump_line(line);
    if (b.kind != a.kind) std::fprintf(stderr, "%s\n", line.c_str());
    CFID_FUZZ_CHECK(b.kind == a.kind && b.interface == a.interface);
    CFID_FUZZ_CHECK(b.frame.id == a.frame.id && b.frame.dlc == a.frame.dlc &&
                    b.frame.extended == a.frame.extended && b.frame.remote == a.frame.remote);
    CFID_FUZZ_CHECK(std::llabs(b.frame.device_utime - a.frame.device_utime) <= 2);
    if (!a.frame.remote)
      for (int i = 0; i < a.frame.dlc; ++i) CFID_FUZZ_CHECK(b.frame.data[i] == a.frame.data[i]);
  }
  return 0;
}
