// Serial-line CAN (Lawicel / slcan) adapters: USB-CAN dongles such as CANable, CANUSB,
// USBtin. Two parts: SlcanParser turns the adapter's byte stream into events (pure, no
// I/O, tested on its own), SlcanTransport drives a tty with it: open with bit rate,
// close, frame I/O, BEL errors, reconnection with back-off when the device goes away.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "drivers/transport/transport.h"

namespace cfid::drivers {

struct SlcanEvent {
  enum Kind {
    kFrame,      // a received frame (t, T, r, R)
    kOk,         // "\r": the last command succeeded
    kAck,        // "z\r" / "Z\r": a transmitted frame was accepted
    kBell,       // "\a": the last command failed
    kInfo,       // a reply such as "V1013", "F00", "N1234"
    kMalformed,  // a line that does not parse; `text` holds it
  };
  Kind kind = kMalformed;
  CanFrame frame;    // kFrame
  std::string text;  // kInfo, kMalformed
};

class SlcanParser {
 public:
  // Appends the events found in `data` (any split of the stream is fine).
  void feed(const char* data, size_t size, std::vector<SlcanEvent>& events);
  void reset() { line_.clear(); overflow_ = false; }

  // Parses one frame line without its '\r' ("t1238DEADBEEF00112233", optionally followed
  // by 4 hex digits of ms timestamp). Returns false when malformed.
  static bool parse_frame_line(const std::string& line, CanFrame& frame, int& timestamp_ms);
  // Formats a frame as the transmit command, '\r' included.
  static std::string format_frame_command(const CanFrame& frame);

 private:
  void finish_line(std::vector<SlcanEvent>& events);
  std::string line_;
  bool overflow_ = false;
};

struct SlcanParams {
  std::string device;            // /dev/ttyACM0, /dev/ttyUSB0, a pty, ...
  int bitrate = 1000000;         // CAN bit rate: 10k..1M (S0..S8)
  int tty_baudrate = 115200;     // UART rate (USB-CDC adapters ignore it)
  bool timestamps = false;       // Z1: adapter timestamps (ms, wrapping at 60 s)
  int reply_timeout_ms = 500;    // for each set-up command
  int reconnect_min_ms = 100;    // back-off after the device went away: doubles up to max
  int reconnect_max_ms = 5000;
};

// Lawicel bit rate command for a bit rate ("S8" for 1000000); "" when unsupported.
std::string slcan_bitrate_command(int bitrate);

class SlcanTransport : public CanTransport {
 public:
  explicit SlcanTransport(SlcanParams params);
  ~SlcanTransport() override;

  void open() override;   // throws IoError when the device is missing or refuses set-up
  void close() override;  // sends "C" and closes the tty
  bool send(const CanFrame& frame) override;
  int receive(CanFrame* out, int max, int64_t timeout_us, int wake_fd) override;
  bool connected() const override { return fd_ >= 0; }
  std::string describe() const override { return "slcan:" + params_.device; }

  const std::string& adapter_version() const { return version_; }

 private:
  void open_device();               // open + termios + set-up commands; throws IoError
  void command(const std::string& cmd, bool must_succeed);
  void drain_input(int quiet_ms);
  void lost(const std::string& why);  // the device went away: close and schedule reconnect
  void try_reconnect();
  bool write_all(const char* data, size_t size);
  void handle_events(CanFrame* out, int max, int& n);

  SlcanParams params_;
  int fd_ = -1;
  SlcanParser parser_;
  std::vector<SlcanEvent> events_;
  std::vector<CanFrame> pending_;  // frames parsed beyond `max`
  std::string version_;
  int64_t next_reconnect_us_ = 0;
  int backoff_ms_ = 0;
  int64_t last_timestamp_ms_ = -1;
  int64_t timestamp_wraps_ = 0;
};

}  // namespace cfid::drivers
