// Recorded CAN traffic in candump's log format (`candump -l`, `candump -L`):
//   (1700000000.123456) can0 123#DEADBEEF
//   (1700000000.123789) can0 123#R           remote frame
//   (1700000000.124000) can0 12345678#00     29-bit ID (8 hex digits)
// Error frames (ID with CAN_ERR_FLAG, 0x2xxxxxxx) are reported as such; CAN FD lines
// ("123##1...") and anything else that does not parse are malformed.
#pragma once

#include <string>
#include <vector>

#include "drivers/transport/transport.h"

namespace cfid::drivers {

struct CandumpLine {
  enum Kind { kFrame, kErrorFrame, kMalformed, kBlank } kind = kBlank;
  CanFrame frame;         // device_utime = the recorded time
  std::string interface;  // "can0"
  std::string problem;    // kMalformed: what is wrong
};

CandumpLine parse_candump_line(const std::string& line);
// One line as candump -L writes it.
std::string format_candump_line(const CanFrame& frame, const std::string& interface);

struct CandumpParams {
  std::string path;
  double speed = 1.0;  // 1: recorded pace; 0: as fast as asked for
};

// Replays a candump log as a transport (what is sent is dropped: a recording cannot answer).
class CandumpTransport : public CanTransport {
 public:
  explicit CandumpTransport(CandumpParams params);
  void open() override;  // reads the whole file; throws InputError when it cannot
  void close() override {}
  bool send(const CanFrame&) override { counters_.frames_sent++; return true; }
  int receive(CanFrame* out, int max, int64_t timeout_us, int wake_fd) override;
  bool connected() const override { return true; }
  bool finished() const override { return next_ >= lines_.size(); }
  std::string describe() const override { return "candump:" + params_.path; }

 private:
  CandumpParams params_;
  std::vector<CandumpLine> lines_;
  size_t next_ = 0;
  int64_t start_us_ = -1;
};

}  // namespace cfid::drivers
