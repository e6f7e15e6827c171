// A sample as the sensor layer delivers it: gauges (or counts), the sensor's status word,
// the calibrated wrench in the sensor frame (bias not removed) and the wrench_t flags
// that apply (SATURATED, STALE, SENSOR_ERROR, INCOMPLETE).
#pragma once

#include <array>
#include <cstdint>

#include "common/wrench.h"

namespace cfid::drivers {

struct RawSample {
  int64_t host_utime = 0;    // arrival of the frame that completed the sample
  int64_t sensor_utime = 0;  // transport or sensor timestamp, 0 when none
  int64_t sensor_seq = -1;   // the sensor's own sample counter, -1 when it has none
  std::array<int32_t, 6> gauges{};
  int32_t status = 0;
  Wrench wrench = Wrench::Zero();  // N, N m in the sensor frame
  int32_t flags = 0;
};

// Counters of the sensor layer, cumulative.
struct SensorCounters {
  int64_t samples = 0;
  int64_t frames_used = 0;
  int64_t wrong_dlc = 0;
  int64_t unknown_opcodes = 0;
  int64_t stray_ids = 0;
  int64_t incomplete = 0;     // replies with a frame missing (a held copy was published)
  int64_t stale = 0;          // polls without an answer by the next poll (a held copy)
  int64_t frames_lost = 0;    // response frames that never came (or came unusable)
  int64_t frames_late = 0;    // response frames that came after the next poll, and were used
  int64_t saturated = 0;
  int64_t status_errors = 0;
  int64_t sequence_gaps = 0;
  int32_t last_status = 0;
  int64_t malformed() const { return wrong_dlc + unknown_opcodes + stray_ids; }
};

}  // namespace cfid::drivers
