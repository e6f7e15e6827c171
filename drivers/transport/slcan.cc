#include "drivers/transport/slcan.h"

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "common/errors.h"

namespace cfid::drivers {

namespace {
constexpr size_t kMaxLine = 64;  // longest valid line: "T" 8 id, 1 dlc, 16 data, 4 stamp

bool parse_hex(const std::string& s, size_t pos, size_t count, uint32_t& out) {
  if (pos + count > s.size()) return false;
  uint32_t v = 0;
  for (size_t i = 0; i < count; ++i) {
    int h = hex_value(s[pos + i]);
    if (h < 0) return false;
    v = (v << 4) | static_cast<uint32_t>(h);
  }
  out = v;
  return true;
}

speed_t baud_constant(int baud) {
  switch (baud) {
    case 9600: return B9600;
    case 19200: return B19200;
    case 38400: return B38400;
    case 57600: return B57600;
    case 115200: return B115200;
    case 230400: return B230400;
    case 460800: return B460800;
    case 500000: return B500000;
    case 921600: return B921600;
    case 1000000: return B1000000;
    case 2000000: return B2000000;
    case 3000000: return B3000000;
    default: return 0;
  }
}
}  // namespace

bool SlcanParser::parse_frame_line(const std::string& line, CanFrame& frame, int& timestamp_ms) {
  timestamp_ms = -1;
  if (line.empty()) return false;
  const char kind = line[0];
  const bool extended = kind == 'T' || kind == 'R';
  const bool remote = kind == 'r' || kind == 'R';
  if (kind != 't' && kind != 'T' && kind != 'r' && kind != 'R') return false;
  const size_t id_digits = extended ? 8 : 3;
  uint32_t id = 0, dlc = 0;
  if (!parse_hex(line, 1, id_digits, id)) return false;
  if (!parse_hex(line, 1 + id_digits, 1, dlc) || dlc > 8) return false;
  if (extended ? id > 0x1FFFFFFFu : id > 0x7FFu) return false;
  const size_t data_start = 2 + id_digits;
  const size_t data_chars = remote ? 0 : 2 * dlc;
  const size_t base_len = data_start + data_chars;
  if (line.size() != base_len && line.size() != base_len + 4) return false;
  CanFrame f;
  f.id = id;
  f.dlc = static_cast<uint8_t>(dlc);
  f.extended = extended;
  f.remote = remote;
  for (size_t i = 0; i < data_chars / 2; ++i) {
    uint32_t byte = 0;
    if (!parse_hex(line, data_start + 2 * i, 2, byte)) return false;
    f.data[i] = static_cast<uint8_t>(byte);
  }
  if (line.size() == base_len + 4) {
    uint32_t ts = 0;
    if (!parse_hex(line, base_len, 4, ts) || ts >= 60000) return false;
    timestamp_ms = static_cast<int>(ts);
  }
  frame = f;
  return true;
}

std::string SlcanParser::format_frame_command(const CanFrame& f) {
  static const char* digits = "0123456789ABCDEF";
  std::string s;
  s.reserve(32);
  s.push_back(f.remote ? (f.extended ? 'R' : 'r') : (f.extended ? 'T' : 't'));
  const int id_digits = f.extended ? 8 : 3;
  for (int i = id_digits - 1; i >= 0; --i) s.push_back(digits[(f.id >> (4 * i)) & 0xF]);
  const int dlc = f.dlc > 8 ? 8 : f.dlc;
  s.push_back(digits[dlc]);
  if (!f.remote) {
    for (int i = 0; i < dlc; ++i) {
      s.push_back(digits[f.data[i] >> 4]);
      s.push_back(digits[f.data[i] & 0xF]);
    }
  }
  s.push_back('\r');
  return s;
}

void SlcanParser::finish_line(std::vector<SlcanEvent>& events) {
  SlcanEvent e;
  if (overflow_) {
    e.kind = SlcanEvent::kMalformed;
    e.text = line_.substr(0, 32) + "...";
  } else if (line_.empty()) {
    e.kind = SlcanEvent::kOk;
  } else if (line_ == "z" || line_ == "Z") {
    e.kind = SlcanEvent::kAck;
  } else if (line_[0] == 't' || line_[0] == 'T' || line_[0] == 'r' || line_[0] == 'R') {
    int ts = -1;
    if (parse_frame_line(line_, e.frame, ts)) {
      e.kind = SlcanEvent::kFrame;
      e.frame.device_utime = ts >= 0 ? static_cast<int64_t>(ts) * 1000 : 0;
      if (ts >= 0) e.text = "ts";  // marks a timestamped frame for the transport
    } else {
      e.kind = SlcanEvent::kMalformed;
      e.text = line_;
    }
  } else if (line_[0] == 'V' || line_[0] == 'v' || line_[0] == 'N' || line_[0] == 'F') {
    e.kind = SlcanEvent::kInfo;
    e.text = line_;
  } else {
    e.kind = SlcanEvent::kMalformed;
    e.text = line_;
  }
  events.push_back(std::move(e));
  line_.clear();
  overflow_ = false;
}

void SlcanParser::feed(const char* data, size_t size, std::vector<SlcanEvent>& events) {
  for (size_t i = 0; i < size; ++i) {
    const char c = data[i];
    if (c == '\r') {
      finish_line(events);
    } else if (c == '\a') {
      if (!line_.empty() || overflow_) {
        SlcanEvent bad;
        bad.kind = SlcanEvent::kMalformed;
        bad.text = line_;
        events.push_back(std::move(bad));
      }
      line_.clear();
      overflow_ = false;
      SlcanEvent e;
      e.kind = SlcanEvent::kBell;
      events.push_back(std::move(e));
    } else if (c == '\n') {
      // some adapters end lines with "\r\n": the '\n' carries nothing
    } else if (line_.size() >= kMaxLine) {
      overflow_ = true;
    } else {
      line_.push_back(c);
    }
  }
}

std::string slcan_bitrate_command(int bitrate) {
  switch (bitrate) {
    case 10000: return "S0";
    case 20000: return "S1";
    case 50000: return "S2";
    case 100000: return "S3";
    case 125000: return "S4";
    case 250000: return "S5";
    case 500000: return "S6";
    case 800000: return "S7";
    case 1000000: return "S8";
    default: return "";
  }
}

SlcanTransport::SlcanTransport(SlcanParams params) : params_(std::move(params)) {
  if (params_.device.empty()) throw InputError("slcan: no device given (slcan:/dev/ttyACM0)");
  if (slcan_bitrate_command(params_.bitrate).empty()) {
    throw InputError("slcan: bit rate " + std::to_string(params_.bitrate) +
                     " is not one of 10000 20000 50000 100000 125000 250000 500000 800000 1000000");
  }
  if (baud_constant(params_.tty_baudrate) == 0) {
    throw InputError("slcan: tty baud rate " + std::to_string(params_.tty_baudrate) +
                     " is not supported");
  }
  events_.reserve(64);
  pending_.reserve(64);
}

SlcanTransport::~SlcanTransport() {
  if (fd_ >= 0) {
    (void)!::write(fd_, "C\r", 2);
    ::close(fd_);
  }
}

bool SlcanTransport::write_all(const char* data, size_t size) {
  const int64_t deadline = monotonic_us() + 100000;
  while (size > 0) {
    ssize_t n = ::write(fd_, data, size);
    if (n > 0) {
      data += n;
      size -= static_cast<size_t>(n);
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && errno == EAGAIN && monotonic_us() < deadline) {
      pollfd p{fd_, POLLOUT, 0};
      ::poll(&p, 1, 5);
      continue;
    }
    return false;
  }
  return true;
}

void SlcanTransport::command(const std::string& cmd, bool must_succeed) {
  const std::string line = cmd + "\r";
  if (!write_all(line.data(), line.size())) {
    throw IoError(describe() + ": write of '" + cmd + "' failed: " + std::strerror(errno));
  }
  const int64_t deadline = monotonic_us() + static_cast<int64_t>(params_.reply_timeout_ms) * 1000;
  char buf[256];
  while (monotonic_us() < deadline) {
    int w = wait_readable(fd_, -1, deadline - monotonic_us());
    if (w & 1) {
      ssize_t n = ::read(fd_, buf, sizeof buf);
      if (n < 0 && (errno == EAGAIN || errno == EINTR)) continue;
      if (n <= 0) throw IoError(describe() + ": device went away during '" + cmd + "'");
      events_.clear();
      parser_.feed(buf, static_cast<size_t>(n), events_);
      for (const auto& e : events_) {
        if (e.kind == SlcanEvent::kOk) return;
        if (e.kind == SlcanEvent::kInfo) {
          if (cmd == "V") version_ = e.text;
          return;
        }
        if (e.kind == SlcanEvent::kBell) {
          if (must_succeed) {
            throw IoError(describe() + ": adapter refused '" + cmd + "' (BEL)");
          }
          return;
        }
      }
    } else if (w & 4) {
      throw IoError(describe() + ": device hung up during '" + cmd + "'");
    }
  }
  if (must_succeed) {
    throw IoError(describe() + ": no reply to '" + cmd + "' within " +
                  std::to_string(params_.reply_timeout_ms) + " ms (is it an slcan adapter?)");
  }
}

void SlcanTransport::drain_input(int quiet_ms) {
  char buf[256];
  const int64_t give_up = monotonic_us() + 10 * static_cast<int64_t>(quiet_ms) * 1000;
  while (monotonic_us() < give_up) {
    if (!(wait_readable(fd_, -1, static_cast<int64_t>(quiet_ms) * 1000) & 1)) break;
    if (::read(fd_, buf, sizeof buf) <= 0) break;
  }
  parser_.reset();
}

void SlcanTransport::open_device() {
  int fd = ::open(params_.device.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    const int err = errno;
    if (err == ENOENT || err == ENODEV || err == ENXIO) {
      throw IoError(describe() + ": no such device (" + std::strerror(err) + ")");
    }
    throw IoError(describe() + ": cannot open: " + std::strerror(err) +
                  (err == EACCES ? " (add yourself to the dialout group)" : ""));
  }
  termios tio{};
  if (tcgetattr(fd, &tio) != 0) {
    const int err = errno;
    ::close(fd);
    throw IoError(describe() + ": not a serial device: " + std::strerror(err));
  }
  cfmakeraw(&tio);
  tio.c_cflag |= CLOCAL | CREAD;
  tio.c_cc[VMIN] = 1;  // with O_NONBLOCK: EAGAIN when empty, 0 only at hang-up
  tio.c_cc[VTIME] = 0;
  const speed_t speed = baud_constant(params_.tty_baudrate);
  cfsetispeed(&tio, speed);
  cfsetospeed(&tio, speed);
  if (tcsetattr(fd, TCSANOW, &tio) != 0) {
    const int err = errno;
    ::close(fd);
    throw IoError(describe() + ": cannot set the serial mode: " + std::strerror(err));
  }
  tcflush(fd, TCIOFLUSH);
  fd_ = fd;
  parser_.reset();
  pending_.clear();
  try {
    // Empty commands flush a half-typed line in the adapter; "C" closes a channel left open.
    write_all("\r\r\r", 3);
    drain_input(50);  // their replies must not be taken for the next commands
    command("C", false);
    command("V", false);
    command(slcan_bitrate_command(params_.bitrate), true);
    command(params_.timestamps ? "Z1" : "Z0", false);
    command("O", true);
  } catch (...) {
    ::close(fd_);
    fd_ = -1;
    throw;
  }
  last_timestamp_ms_ = -1;
}

void SlcanTransport::open() {
  open_device();
  backoff_ms_ = 0;
}

void SlcanTransport::close() {
  if (fd_ < 0) return;
  write_all("C\r", 2);
  ::close(fd_);
  fd_ = -1;
}

void SlcanTransport::lost(const std::string& why) {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  counters_.errors++;
  set_error(describe() + ": " + why + "; reconnecting");
  backoff_ms_ = params_.reconnect_min_ms;
  next_reconnect_us_ = monotonic_us() + static_cast<int64_t>(backoff_ms_) * 1000;
}

void SlcanTransport::try_reconnect() {
  if (monotonic_us() < next_reconnect_us_) return;
  try {
    open_device();
    counters_.reconnects++;
    set_error(describe() + ": reconnected");
    backoff_ms_ = 0;
  } catch (const Error& e) {
    set_error(std::string(e.what()) + "; retry in " + std::to_string(backoff_ms_) + " ms");
    backoff_ms_ = std::min(params_.reconnect_max_ms, std::max(1, backoff_ms_ * 2));
    next_reconnect_us_ = monotonic_us() + static_cast<int64_t>(backoff_ms_) * 1000;
  }
}

bool SlcanTransport::send(const CanFrame& frame) {
  if (fd_ < 0) return false;
  const std::string cmd = SlcanParser::format_frame_command(frame);
  if (!write_all(cmd.data(), cmd.size())) {
    lost(std::string("write failed: ") + std::strerror(errno));
    return false;
  }
  counters_.frames_sent++;
  return true;
}

void SlcanTransport::handle_events(CanFrame* out, int max, int& n) {
  const int64_t now = wall_utime();
  for (auto& e : events_) {
    switch (e.kind) {
      case SlcanEvent::kFrame: {
        counters_.frames_received++;
        e.frame.host_utime = now;
        if (!e.text.empty()) {  // adapter timestamp: ms within a minute, unwrapped here
          const int64_t ms = e.frame.device_utime / 1000;
          if (last_timestamp_ms_ >= 0 && ms < last_timestamp_ms_) timestamp_wraps_++;
          last_timestamp_ms_ = ms;
          e.frame.device_utime = (timestamp_wraps_ * 60000 + ms) * 1000;
        }
        if (n < max) {
          out[n++] = e.frame;
        } else {
          pending_.push_back(e.frame);
        }
        break;
      }
      case SlcanEvent::kBell:
        counters_.errors++;
        set_error(describe() + ": adapter reported an error (BEL)");
        break;
      case SlcanEvent::kMalformed:
        counters_.malformed++;
        set_error(describe() + ": unparsable line '" + e.text + "'");
        break;
      default:
        break;
    }
  }
  events_.clear();
}

int SlcanTransport::receive(CanFrame* out, int max, int64_t timeout_us, int wake_fd) {
  int n = 0;
  if (!pending_.empty()) {
    size_t take = std::min(pending_.size(), static_cast<size_t>(max));
    for (size_t i = 0; i < take; ++i) out[n++] = pending_[i];
    pending_.erase(pending_.begin(), pending_.begin() + static_cast<long>(take));
    if (n > 0) return n;
  }
  if (fd_ < 0) {
    try_reconnect();
    if (fd_ < 0) {
      const int64_t wait = std::min(timeout_us, std::max<int64_t>(0, next_reconnect_us_ - monotonic_us()));
      wait_readable(-1, wake_fd, wait);
      return 0;
    }
  }
  const int w = wait_readable(fd_, wake_fd, timeout_us);
  if (w & 1) {
    char buf[4096];
    for (;;) {
      ssize_t got = ::read(fd_, buf, sizeof buf);
      if (got > 0) {
        parser_.feed(buf, static_cast<size_t>(got), events_);
        if (got < static_cast<ssize_t>(sizeof buf)) break;
        continue;
      }
      if (got < 0 && (errno == EAGAIN || errno == EINTR)) break;
      handle_events(out, max, n);
      lost(got == 0 ? "device closed" : std::string("read failed: ") + std::strerror(errno));
      return n;
    }
    handle_events(out, max, n);
  } else if (w & 4) {
    lost("device went away");
  }
  return n;
}

}  // namespace cfid::drivers
