// The transport layer: moves CAN frames to and from a bus, knows nothing about sensors.
// Implementations: SocketCAN (socketcan.h), serial slcan (slcan.h) and recorded candump logs
// (candump.h); the emulated ATI board (sensor/sim_sensor.h) is one too.
#pragma once

#include <cstdint>
#include <string>

#include "drivers/transport/can_frame.h"

namespace cfid::drivers {

class CanTransport {
 public:
  virtual ~CanTransport() = default;

  // Opens the device. Throws cfid::IoError ("slcan:/dev/ttyACM0: no such device") or
  // cfid::InputError for a malformed device name.
  virtual void open() = 0;
  virtual void close() = 0;

  // Sends one frame. Returns false when it could not be sent (counted in errors; the
  // reason is in last_error()). Never throws for device trouble.
  virtual bool send(const CanFrame& frame) = 0;

  // Waits up to timeout_us for frames and stores up to `max` of them in `out`; returns
  // how many. Returns early (possibly with 0) when `wake_fd` (>= 0) becomes readable.
  // A device that went away is reconnected here with back-off; never throws for that.
  virtual int receive(CanFrame* out, int max, int64_t timeout_us, int wake_fd) = 0;

  virtual bool connected() const = 0;
  // "slcan:/dev/ttyACM0", "socketcan:can0", "sim:demo.csv".
  virtual std::string describe() const = 0;
  // True when the transport has nothing more to deliver (end of a recording or simulation).
  virtual bool finished() const { return false; }

  const TransportCounters& counters() const { return counters_; }
  void reset_counters() { counters_ = TransportCounters{}; }
  // The most recent problem ("" when none); kept until the next one.
  const std::string& last_error() const { return last_error_; }

 protected:
  void set_error(std::string what) { last_error_ = std::move(what); }
  TransportCounters counters_;
  std::string last_error_;
};

// Host wall clock in microseconds (the utime of every LCM message).
int64_t wall_utime();
// Monotonic clock in microseconds (for rates and deadlines).
int64_t monotonic_us();

// Waits for `fd` (may be -1) and `wake_fd` (may be -1) to become readable, up to
// timeout_us (ns-resolution ppoll). Returns a bit set: 1 fd readable, 2 wake_fd readable,
// 4 fd hung up or in error. EINTR returns 0.
int wait_readable(int fd, int wake_fd, int64_t timeout_us);

}  // namespace cfid::drivers
