// One classic CAN frame as every transport delivers it, plus the transport's own counters.
#pragma once

#include <array>
#include <cstdint>
#include <string>

namespace cfid::drivers {

struct CanFrame {
  uint32_t id = 0;          // 11-bit (or 29-bit when extended)
  uint8_t dlc = 0;          // 0..8
  std::array<uint8_t, 8> data{};
  bool extended = false;
  bool remote = false;
  int64_t host_utime = 0;   // host wall clock at arrival (us)
  int64_t device_utime = 0; // adapter/kernel timestamp (us), 0 when none
};

// What a transport saw, cumulative since open (reset_counters() clears them).
struct TransportCounters {
  int64_t frames_received = 0;
  int64_t frames_sent = 0;
  int64_t frames_dropped = 0;    // overruns the transport knows of (kernel queue, adapter)
  int64_t malformed = 0;         // lines or datagrams that do not parse as a frame
  int64_t errors = 0;            // CAN error frames, BEL replies, failed reads/writes
  int64_t bus_off = 0;
  int64_t restarts = 0;
  int64_t reconnects = 0;
};

// "t1230\r"-style hex helpers shared by slcan and candump parsing.
int hex_value(char c);  // -1 when not a hex digit
std::string format_frame(const CanFrame& f);  // "123#DEADBEEF" (candump style), for logs

}  // namespace cfid::drivers
