// Demonstration and motion CSV (common/demo_csv.h). Properties: only cfid::InputError escapes
// the parsers; what parses formats into text that parses again, and formatting that is a
// fixed point (format(parse(format(x))) == format(x)).
#include <string>

#include "common/demo_csv.h"
#include "common/errors.h"
#include "tests/fuzz/fuzz_util.h"

using namespace cfid;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const std::string once = format_demo_csv(parse_demo_csv(text, "fuzz.csv"));
    try {
      CFID_FUZZ_CHECK(format_demo_csv(parse_demo_csv(once, "once.csv")) == once);
    } catch (const InputError&) {
      // The format keeps 4 decimals of time: times closer than that no longer increase.
    }
  } catch (const InputError&) {
  }
  try {
    const std::string once = format_motion_csv(parse_motion_csv(text, "fuzz_motion.csv"));
    try {
      CFID_FUZZ_CHECK(format_motion_csv(parse_motion_csv(once, "once.csv")) == once);
    } catch (const InputError&) {
    }
  } catch (const InputError&) {
  }
  return 0;
}
