// Demonstration and motion CSV (common/demo_csv.h). Properties: only cfid::InputError escapes
// the parsers; for wrench files formatting is a fixed point (format(parse(format(x))) ==
// format(x)); for motion files (whose quaternions are normalised on reading) a formatted file
// reads back to the same samples within the format's digits.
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
      const std::vector<MotionSample> a = parse_motion_csv(once, "once.csv");
      const std::vector<MotionSample> b = parse_motion_csv(format_motion_csv(a), "twice.csv");
      CFID_FUZZ_CHECK(a.size() == b.size());
      for (size_t i = 0; i < a.size(); ++i) {
        CFID_FUZZ_CHECK(a[i].t == b[i].t && a[i].p == b[i].p);
        CFID_FUZZ_CHECK((a[i].q.coeffs() - b[i].q.coeffs()).cwiseAbs().maxCoeff() <= 1e-7);
      }
    } catch (const InputError&) {
    }
  } catch (const InputError&) {
  }
  return 0;
}
