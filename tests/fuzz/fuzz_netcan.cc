// ATI Net CAN OEM frame sequences (drivers/sensor/ati_netcan.h AtiNetCanDecoder). The input
// is a base ID, then records: a poll (on_poll) or a frame (ID, DLC, data, flags) for
// on_frame, so that answers come in any order, half, doubled, foreign or malformed.
// Properties: no more samples than the API says (2 per frame, 1 per poll), each counted,
// finite wrenches from the simulated calibration, and no sanitizer finding.
#include <cmath>

#include "drivers/sensor/ati_netcan.h"
#include "tests/fuzz/fuzz_util.h"

using namespace cfid;
using namespace cfid::drivers;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  fuzz::Bytes in(data, size);
  AtiNetCanDecoder dec(in.u8() & 0x7f);
  if (in.u8() & 1) dec.set_calibration(simulated_calibration());
  int64_t host = 1'000'000;
  int64_t samples = 0;
  while (in.left() > 0) {
    const uint8_t op = in.u8();
    host += op >> 4;
    RawSample out[2];
    int n = 0;
    if (op & 1) {
      n = dec.on_poll(host, out);
      CFID_FUZZ_CHECK(n >= 0 && n <= 1);
    } else {
      CanFrame f;
      // Mostly the sensor's own IDs (base << 4 | opcode), sometimes anything.
      f.id = (op & 2) ? in.u32() & 0x1fffffff : ((dec.base_id() << 4) | (in.u8() & 0xf));
      f.extended = op & 4;
      f.remote = op & 8;
      f.dlc = in.u8() % 9;
      in.take(f.data.data(), 8);
      f.host_utime = host;
      f.device_utime = (op & 2) ? in.i64() : host;
      n = dec.on_frame(f, out);
      CFID_FUZZ_CHECK(n >= 0 && n <= 2);
    }
    for (int k = 0; k < n; ++k) CFID_FUZZ_CHECK(out[k].wrench.allFinite());
    samples += n;
  }
  CFID_FUZZ_CHECK(dec.counters().samples == samples);
  return 0;
}
