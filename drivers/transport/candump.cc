#include "drivers/transport/candump.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>

#include "common/errors.h"

namespace cfid::drivers {

CandumpLine parse_candump_line(const std::string& raw) {
  CandumpLine out;
  std::string line = raw;
  while (!line.empty() && (line.back() == '\r' || line.back() == '\n' || line.back() == ' ')) {
    line.pop_back();
  }
  size_t p = 0;
  while (p < line.size() && line[p] == ' ') ++p;
  if (p == line.size() || line[p] == '#') return out;  // blank or comment
  auto bad = [&](const std::string& why) {
    out.kind = CandumpLine::kMalformed;
    out.problem = why;
    return out;
  };
  if (line[p] != '(') return bad("expected '(' and a timestamp");
  size_t close = line.find(')', p);
  if (close == std::string::npos) return bad("unterminated timestamp");
  const std::string stamp = line.substr(p + 1, close - p - 1);
  char* end = nullptr;
  const double seconds = std::strtod(stamp.c_str(), &end);
  // At most 1e10 s (the year 2286): the time becomes int64 microseconds, which a larger or an
  // infinite stamp would overflow.
  if (stamp.empty() || *end != '\0' || !(seconds >= 0 && seconds <= 1e10))
    return bad("bad timestamp '" + stamp + "'");
  p = close + 1;
  while (p < line.size() && line[p] == ' ') ++p;
  size_t space = line.find(' ', p);
  if (space == std::string::npos) return bad("expected an interface and a frame");
  out.interface = line.substr(p, space - p);
  p = space + 1;
  while (p < line.size() && line[p] == ' ') ++p;
  std::string frame = line.substr(p);
  size_t trailing = frame.find(' ');  // candump -L may append flags after a space
  if (trailing != std::string::npos) frame = frame.substr(0, trailing);
  size_t hash = frame.find('#');
  if (hash == std::string::npos) return bad("no '#' in frame '" + frame + "'");
  if (hash + 1 < frame.size() && frame[hash + 1] == '#') return bad("CAN FD frame: not supported");
  const std::string id_text = frame.substr(0, hash);
  if (id_text.size() != 3 && id_text.size() != 8) return bad("ID '" + id_text + "' must have 3 or 8 hex digits");
  uint32_t id = 0;
  for (char c : id_text) {
    int h = hex_value(c);
    if (h < 0) return bad("ID '" + id_text + "' is not hex");
    id = (id << 4) | static_cast<uint32_t>(h);
  }
  CanFrame f;
  f.device_utime = static_cast<int64_t>(seconds * 1e6 + 0.5);
  f.extended = id_text.size() == 8;
  std::string data = frame.substr(hash + 1);
  if (!data.empty() && (data[0] == 'R' || data[0] == 'r')) {
    f.remote = true;
    if (data.size() == 2 && data[1] >= '0' && data[1] <= '8') f.dlc = static_cast<uint8_t>(data[1] - '0');
    else if (data.size() != 1) return bad("bad remote frame '" + data + "'");
  } else {
    if (data.size() % 2 != 0) return bad("odd number of data digits");
    if (data.size() > 16) return bad("more than 8 data bytes");
    for (size_t i = 0; i < data.size(); i += 2) {
      int hi = hex_value(data[i]), lo = hex_value(data[i + 1]);
      if (hi < 0 || lo < 0) return bad("data '" + data + "' is not hex");
      f.data[i / 2] = static_cast<uint8_t>(hi * 16 + lo);
    }
    f.dlc = static_cast<uint8_t>(data.size() / 2);
  }
  if (f.extended && (id & 0x20000000u)) {
    out.kind = CandumpLine::kErrorFrame;
    f.id = id & 0x1FFFFFFFu;
  } else {
    if (f.extended ? id > 0x1FFFFFFFu : id > 0x7FFu) return bad("ID out of range");
    out.kind = CandumpLine::kFrame;
    f.id = id;
  }
  out.frame = f;
  return out;
}

std::string format_candump_line(const CanFrame& f, const std::string& interface) {
  char stamp[48];
  std::snprintf(stamp, sizeof stamp, "(%lld.%06lld) ", static_cast<long long>(f.device_utime / 1000000),
                static_cast<long long>(f.device_utime % 1000000));
  return stamp + interface + " " + format_frame(f);
}

CandumpTransport::CandumpTransport(CandumpParams params) : params_(std::move(params)) {
  if (!(params_.speed >= 0)) throw InputError("candump: speed must be >= 0");
}

void CandumpTransport::open() {
  std::ifstream in(params_.path);
  if (!in) throw InputError(params_.path + ": cannot open file");
  std::string line;
  int number = 0;
  lines_.clear();
  while (std::getline(in, line)) {
    ++number;
    CandumpLine l = parse_candump_line(line);
    if (l.kind == CandumpLine::kBlank) continue;
    if (l.kind == CandumpLine::kMalformed) l.problem = params_.path + ":" + std::to_string(number) + ": " + l.problem;
    lines_.push_back(std::move(l));
  }
  next_ = 0;
  start_us_ = -1;
}

int CandumpTransport::receive(CanFrame* out, int max, int64_t timeout_us, int wake_fd) {
  if (next_ >= lines_.size()) {
    wait_readable(-1, wake_fd, timeout_us);
    return 0;
  }
  const int64_t now = monotonic_us();
  if (start_us_ < 0) start_us_ = now;
  const int64_t t0 = lines_.front().frame.device_utime;
  int n = 0;
  while (n < max && next_ < lines_.size()) {
    const CandumpLine& l = lines_[next_];
    if (params_.speed > 0) {
      const int64_t due = start_us_ + static_cast<int64_t>((l.frame.device_utime - t0) / params_.speed);
      if (due > monotonic_us()) {
        if (n > 0) break;
        const int64_t wait = std::min<int64_t>(due - monotonic_us(), timeout_us);
        if (wait_readable(-1, wake_fd, wait) != 0 || due > monotonic_us()) break;
      }
    }
    ++next_;
    if (l.kind == CandumpLine::kMalformed) {
      counters_.malformed++;
      set_error(l.problem);
      continue;
    }
    if (l.kind == CandumpLine::kErrorFrame) {
      counters_.errors++;
      set_error(describe() + ": recorded error frame " + format_frame(l.frame));
      continue;
    }
    out[n] = l.frame;
    out[n].host_utime = wall_utime();
    ++n;
    counters_.frames_received++;
  }
  return n;
}

}  // namespace cfid::drivers
