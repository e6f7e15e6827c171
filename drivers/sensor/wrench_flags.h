// The status bits of cfid.wrench_t, without pulling in the generated LCM header.
#pragma once

#include <cstdint>

namespace cfid::drivers::flags {
constexpr int32_t kSaturated = 1;
constexpr int32_t kStale = 2;
constexpr int32_t kBiased = 4;
constexpr int32_t kCompensated = 8;
constexpr int32_t kSensorError = 16;
constexpr int32_t kIncomplete = 32;
}  // namespace cfid::drivers::flags
