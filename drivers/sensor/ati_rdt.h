// ATI RDT over UDP (Net F/T, Ethernet Axia80; docs/formats.md, "Sensor protocols"):
// request (8 bytes, big-endian) u16 0x1234, u16 command, u32 sample_count (0: endless);
// commands 0x0000 stop, 0x0002 real-time stream, 0x0042 set software bias; records
// (36 bytes, big-endian) u32 rdt_sequence, u32 ft_sequence, u32 status, i32 Fx Fy Fz Tx Ty Tz,
// divided by counts per force / torque. The stream is pushed by the sensor (no polling);
// gaps in rdt_sequence are counted.
#pragma once

#include <cstdint>
#include <string>

#include "drivers/sensor/raw_sample.h"

namespace cfid::drivers {

struct RdtParams {
  std::string host;        // sensor address (IPv4 or a name)
  int port = 49152;
  double counts_per_force = 1000000;   // Net F/T: from its configuration page
  double counts_per_torque = 1000000;
};

// Parses one 36-byte record; false when the size is wrong.
bool parse_rdt_record(const uint8_t* data, size_t size, RawSample& out, uint32_t& rdt_sequence,
                      double counts_per_force, double counts_per_torque);
// Encodes a request.
void format_rdt_request(uint16_t command, uint32_t sample_count, uint8_t out[8]);

class RdtStream {
 public:
  explicit RdtStream(RdtParams params);
  ~RdtStream();
  void open();   // resolves the host and starts the real-time stream; throws IoError
  void close();  // sends stop
  // Waits up to timeout_us; writes up to `max` samples; returns how many.
  int receive(RawSample* out, int max, int64_t timeout_us, int wake_fd);
  std::string describe() const { return "rdt:" + params_.host + ":" + std::to_string(params_.port); }
  bool connected() const { return fd_ >= 0; }
  void restart_stream();  // sends the start request again (the sensor stops after a gap)

  int64_t datagrams = 0, malformed = 0, sequence_gaps = 0, errors = 0;
  std::string last_error;

 private:
  RdtParams params_;
  int fd_ = -1;
  bool have_sequence_ = false;
  uint32_t last_sequence_ = 0;
};

}  // namespace cfid::drivers
