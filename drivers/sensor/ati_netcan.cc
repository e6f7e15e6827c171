#include "drivers/sensor/ati_netcan.h"

#include <Eigen/LU>

#include <cmath>
#include <cstring>

#include "common/errors.h"
#include "drivers/sensor/wrench_flags.h"

namespace cfid::drivers {

namespace {
int16_t be_i16(const uint8_t* p) { return static_cast<int16_t>((p[0] << 8) | p[1]); }
uint16_t be_u16(const uint8_t* p) { return static_cast<uint16_t>((p[0] << 8) | p[1]); }
uint32_t be_u32(const uint8_t* p) {
  return (static_cast<uint32_t>(p[0]) << 24) | (static_cast<uint32_t>(p[1]) << 16) |
         (static_cast<uint32_t>(p[2]) << 8) | p[3];
}
float be_f32(const uint8_t* p) {
  uint32_t u = be_u32(p);
  float f;
  std::memcpy(&f, &u, 4);
  return f;
}
void put_u16(uint8_t* p, uint16_t v) {
  p[0] = static_cast<uint8_t>(v >> 8);
  p[1] = static_cast<uint8_t>(v);
}
void put_u32(uint8_t* p, uint32_t v) {
  p[0] = static_cast<uint8_t>(v >> 24);
  p[1] = static_cast<uint8_t>(v >> 16);
  p[2] = static_cast<uint8_t>(v >> 8);
  p[3] = static_cast<uint8_t>(v);
}
void put_f32(uint8_t* p, float f) {
  uint32_t u;
  std::memcpy(&u, &f, 4);
  put_u32(p, u);
}
std::string hex_id(int id) {
  char b[16];
  std::snprintf(b, sizeof b, "0x%02X", id);
  return b;
}
}  // namespace

namespace ati {
std::string describe_status(uint16_t s) {
  static const char* names[16] = {"watchdog reset", "DAC/ADC too high", "DAC/ADC too low",
                                  "artificial ground out of range", "supply too high",
                                  "supply too low", "bad active calibration", "EEPROM failure",
                                  "invalid configuration", "bit 9", "bit 10",
                                  "temperature too high", "temperature too low", "bit 13",
                                  "CAN bus error", "error"};
  std::string out;
  for (int b = 0; b < 15; ++b) {
    if (s & (1u << b)) out += (out.empty() ? "" : ", ") + std::string(names[b]);
  }
  if (out.empty() && (s & kStatusAnyError)) out = "error (no detail bit)";
  return out.empty() ? "ok" : out;
}
double force_unit_to_newton(int code) {
  switch (code) {
    case 1: return 4.4482216152605;
    case 2: return 1.0;
    case 3: return 4448.2216152605;
    case 4: return 1000.0;
    case 5: return 9.80665;
    case 6: return 0.00980665;
    default: return 0;
  }
}
double torque_unit_to_newton_metre(int code) {
  switch (code) {
    case 1: return 0.1129848290276167;
    case 2: return 1.3558179483314004;
    case 3: return 1.0;
    case 4: return 0.001;
    case 5: return 0.0980665;
    case 6: return 1000.0;
    default: return 0;
  }
}
}  // namespace ati

Matrix6d AtiCalibration::gauges_to_wrench() const {
  Matrix6d m = matrix;
  m.topRows<3>() *= force_unit / counts_per_force;
  m.bottomRows<3>() *= torque_unit / counts_per_torque;
  return m;
}

std::string AtiDeviceInfo::describe() const {
  std::string s = "ATI Net CAN OEM";
  s += ", serial " + (serial.empty() ? std::string("unknown") : serial);
  s += ", firmware " + (firmware.empty() ? std::string("unknown") : firmware);
  return s;
}

// ---------------------------------------------------------------------------------------
// Start-up reads

namespace {
// Sends `request` and collects the frames of `base` with the given response opcodes.
// Returns false on timeout after all retries.
bool transact(CanTransport& t, const AtiReadOptions& o, const CanFrame& request,
              std::initializer_list<uint8_t> opcodes, uint8_t expected_dlc, CanFrame* got) {
  const size_t want = opcodes.size();
  for (int attempt = 0; attempt < std::max(1, o.retries); ++attempt) {
    bool seen[8] = {false};
    size_t have = 0;
    if (!t.send(request)) continue;
    const int64_t deadline = monotonic_us() + static_cast<int64_t>(o.timeout_ms) * 1000;
    CanFrame frames[16];
    while (have < want && monotonic_us() < deadline) {
      int n = t.receive(frames, 16, deadline - monotonic_us(), -1);
      for (int i = 0; i < n; ++i) {
        const CanFrame& f = frames[i];
        if (f.extended || f.remote || static_cast<int>(f.id >> 4) != o.base_id) continue;
        size_t k = 0;
        for (uint8_t op : opcodes) {
          if ((f.id & 0xF) == op && !seen[k] && (expected_dlc == 0 || f.dlc == expected_dlc)) {
            seen[k] = true;
            got[k] = f;
            ++have;
          }
          ++k;
        }
      }
    }
    if (have == want) return true;
  }
  return false;
}
}  // namespace

AtiDeviceInfo read_ati_device_info(CanTransport& t, const AtiReadOptions& o) {
  if (o.base_id < 0 || o.base_id > 0x7F) throw InputError("base_id must be 0..127");
  AtiNetCanDecoder d(o.base_id);
  AtiDeviceInfo info;
  CanFrame got[3];
  const std::string who = t.describe() + ": sensor at base ID " + hex_id(o.base_id);
  auto fail = [&](const std::string& what) {
    throw IoError(who + " did not answer '" + what + "' within " + std::to_string(o.timeout_ms) +
                  " ms (" + std::to_string(std::max(1, o.retries)) +
                  " tries): check the base ID, the bit rate and the wiring");
  };
  if (o.active_calibration >= 0) {
    t.send(d.request(ati::kActiveCalibration, o.active_calibration));
    CanFrame junk[16];
    t.receive(junk, 16, 10000, -1);  // the board needs a moment; nothing is answered
  }
  if (transact(t, o, d.request(ati::kSerialNumber), {ati::kSerialNumber}, 8, got)) {
    for (int i = 0; i < 8; ++i) {
      char c = static_cast<char>(got[0].data[i]);
      if (c == '\0') break;
      info.serial.push_back((c >= 32 && c < 127) ? c : '?');
    }
    while (!info.serial.empty() && info.serial.back() == ' ') info.serial.pop_back();
  } else if (!o.read_calibration) {
    fail("read serial number");
  }
  if (transact(t, o, d.request(ati::kFirmwareVersion), {ati::kFirmwareVersion}, 4, got)) {
    info.firmware = std::to_string(got[0].data[0]) + "." + std::to_string(got[0].data[1]) + "." +
                    std::to_string(be_u16(got[0].data.data() + 2));
  }
  if (transact(t, o, d.request(ati::kUnitCodes), {ati::kUnitCodes}, 2, got)) {
    info.force_unit_code = got[0].data[0];
    info.torque_unit_code = got[0].data[1];
  }
  if (!o.read_calibration) return info;

  AtiCalibration c;
  if (!transact(t, o, d.request(ati::kCountsPerUnit), {ati::kCountsPerUnit}, 8, got)) {
    fail("read counts per unit");
  }
  c.counts_per_force = be_u32(got[0].data.data());
  c.counts_per_torque = be_u32(got[0].data.data() + 4);
  if (c.counts_per_force <= 0 || c.counts_per_torque <= 0) {
    throw IoError(who + ": counts per unit are zero (CpF " + std::to_string(c.counts_per_force) +
                  ", CpT " + std::to_string(c.counts_per_torque) + "): bad active calibration?");
  }
  for (int row = 0; row < 6; ++row) {
    if (!transact(t, o, d.request(ati::kCalibrationRow, row), {0x2, 0x3, 0x4}, 8, got)) {
      fail("read calibration row " + std::to_string(row));
    }
    for (int k = 0; k < 3; ++k) {
      c.matrix(row, 2 * k) = be_f32(got[k].data.data());
      c.matrix(row, 2 * k + 1) = be_f32(got[k].data.data() + 4);
    }
  }
  if (!c.matrix.allFinite() || std::abs(c.matrix.determinant()) == 0) {
    throw IoError(who + ": the calibration matrix read from the sensor is singular or not finite");
  }
  if (info.force_unit_code != 0) {
    c.force_unit = ati::force_unit_to_newton(info.force_unit_code);
    c.torque_unit = ati::torque_unit_to_newton_metre(info.torque_unit_code);
    if (c.force_unit == 0 || c.torque_unit == 0) {
      throw IoError(who + ": unknown unit codes " + std::to_string(info.force_unit_code) + "/" +
                    std::to_string(info.torque_unit_code));
    }
  }
  info.calibration = c;
  info.calibration_read = true;
  return info;
}

// ---------------------------------------------------------------------------------------
// Decoder

AtiNetCanDecoder::AtiNetCanDecoder(int base_id) : base_id_(base_id) {
  if (base_id < 0 || base_id > 0x7F) throw InputError("base_id must be 0..127");
}

void AtiNetCanDecoder::set_calibration(const AtiCalibration& c) { to_wrench_ = c.gauges_to_wrench(); }

CanFrame AtiNetCanDecoder::request(uint8_t opcode, int data_byte) const {
  CanFrame f;
  f.id = static_cast<uint32_t>((base_id_ << 4) | (opcode & 0xF));
  if (data_byte >= 0) {
    f.dlc = 1;
    f.data[0] = static_cast<uint8_t>(data_byte);
  }
  return f;
}

CanFrame AtiNetCanDecoder::gauge_request() const { return request(ati::kReadGauges); }

void AtiNetCanDecoder::finish(int64_t host_utime, int64_t device_utime, int32_t extra_flags,
                              RawSample& out) {
  out.host_utime = host_utime;
  out.sensor_utime = device_utime;
  out.sensor_seq = -1;
  out.gauges = gauges_;
  out.status = status_;
  out.flags = extra_flags;
  Eigen::Matrix<double, 6, 1> g;
  bool saturated = false;
  for (int i = 0; i < 6; ++i) {
    g[i] = gauges_[i];
    saturated = saturated || gauges_[i] == -32768 || gauges_[i] == 32767;
  }
  out.wrench = to_wrench_ * g;
  if (saturated) {
    out.flags |= flags::kSaturated;
    counters_.saturated++;
  }
  if ((status_ & ati::kStatusAnyError) || (status_ & ati::kStatusErrorMask)) {
    out.flags |= flags::kSensorError;
    counters_.status_errors++;
  }
  counters_.last_status = status_;
  counters_.samples++;
  have_last_ = true;
}

int AtiNetCanDecoder::on_frame(const CanFrame& f, RawSample out[2]) {
  if (f.extended || f.remote || static_cast<int>(f.id >> 4) != base_id_) {
    counters_.stray_ids++;
    return 0;
  }
  const uint8_t op = f.id & 0xF;
  int n = 0;
  // A frame that comes while a later poll than its own waits too answers an older poll.
  if (op == ati::kReadGauges) {
    if (f.dlc == 0) return 0;  // a gauge request on the bus (ours, or another host's)
    if (f.dlc != 8) {
      counters_.wrong_dlc++;
      return 0;
    }
    counters_.frames_used++;
    if (have_first_) {  // the previous reply's second frame never came: that reply is lost
      counters_.incomplete++;
      counters_.frames_lost++;
      reply_done();
      if (have_last_) finish(f.host_utime, 0, flags::kIncomplete, out[n++]);  // held, not mixed
    }
    if (outstanding_ > 1) counters_.frames_late++;
    first_status_ = be_u16(f.data.data());
    first_gauges_[0] = be_i16(f.data.data() + 2);
    first_gauges_[1] = be_i16(f.data.data() + 4);
    first_gauges_[2] = be_i16(f.data.data() + 6);
    have_first_ = true;
    polls_since_first_ = 0;
    first_utime_ = f.host_utime;
    first_device_utime_ = f.device_utime;
    return n;
  }
  if (op == ati::kGaugesSecond) {
    if (f.dlc != 6) {
      counters_.wrong_dlc++;
      return 0;
    }
    counters_.frames_used++;
    if (!have_first_) {  // its first frame was lost (or unusable): the reply cannot be completed
      counters_.incomplete++;
      counters_.frames_lost++;
      reply_done();
      if (have_last_) finish(f.host_utime, 0, flags::kIncomplete, out[n++]);  // held, not mixed
      return n;
    }
    if (outstanding_ > 1) counters_.frames_late++;
    status_ = first_status_;
    gauges_[0] = first_gauges_[0];
    gauges_[2] = first_gauges_[1];
    gauges_[4] = first_gauges_[2];
    gauges_[1] = be_i16(f.data.data());
    gauges_[3] = be_i16(f.data.data() + 2);
    gauges_[5] = be_i16(f.data.data() + 4);
    have_first_ = false;
    reply_done();
    finish(f.host_utime, f.device_utime, 0, out[n++]);
    return n;
  }
  // Requests of other opcodes seen on the bus (DLC 0, or 1 for row/calibration selects).
  if ((f.dlc == 0 && op != ati::kGaugesSecond) ||
      (f.dlc == 1 && (op == ati::kCalibrationRow || op == ati::kActiveCalibration ||
                      op == ati::kSetBaseId || op == ati::kSetBaudDivisor))) {
    return 0;
  }
  counters_.unknown_opcodes++;
  return 0;
}

int AtiNetCanDecoder::on_poll(int64_t host_utime, RawSample out[1]) {
  int n = 0;
  if (outstanding_ > 0) {  // the previous poll's reply is not complete
    if (have_first_ && polls_since_first_ == 0) {
      ++polls_since_first_;  // its second frame may still come: late, not lost
    } else if (have_first_) {  // waited a whole poll more: lost
      counters_.incomplete++;
      counters_.frames_lost++;
      have_first_ = false;
      reply_done();
      if (have_last_) finish(host_utime, 0, flags::kIncomplete, out[n++]);
    } else {  // nothing came for it (yet)
      counters_.stale++;
      if (have_last_) finish(host_utime, 0, flags::kStale, out[n++]);
    }
  }
  if (++outstanding_ > kMaxOutstanding) {  // the oldest reply waited for never came
    counters_.frames_lost += 2;
    outstanding_ = kMaxOutstanding;
  }
  return n;
}

// ---------------------------------------------------------------------------------------
// Emulator

AtiNetCanEmulator::AtiNetCanEmulator(const AtiCalibration& calibration, Identity identity)
    : calibration_(calibration), identity_(std::move(identity)) {
  wrench_to_gauges_ = calibration_.gauges_to_wrench().inverse();
}

std::array<int32_t, 6> AtiNetCanEmulator::gauges_for(const Wrench& load, bool* saturated) const {
  const Eigen::Matrix<double, 6, 1> g = wrench_to_gauges_ * load;
  std::array<int32_t, 6> out{};
  bool sat = false;
  for (int i = 0; i < 6; ++i) {
    double v = std::nearbyint(g[i]);
    if (!(v > -32768)) {
      v = -32768;
      sat = true;
    } else if (v >= 32767) {
      v = 32767;
      sat = true;
    }
    out[i] = static_cast<int32_t>(v);
  }
  if (saturated) *saturated = sat;
  return out;
}

void AtiNetCanEmulator::gauge_frames(int base_id, const std::array<int32_t, 6>& g, uint16_t status,
                                     CanFrame& first, CanFrame& second) {
  first = CanFrame{};
  second = CanFrame{};
  first.id = static_cast<uint32_t>(base_id << 4) | 0x0;
  first.dlc = 8;
  put_u16(first.data.data(), status);
  put_u16(first.data.data() + 2, static_cast<uint16_t>(static_cast<int16_t>(g[0])));
  put_u16(first.data.data() + 4, static_cast<uint16_t>(static_cast<int16_t>(g[2])));
  put_u16(first.data.data() + 6, static_cast<uint16_t>(static_cast<int16_t>(g[4])));
  second.id = static_cast<uint32_t>(base_id << 4) | 0x1;
  second.dlc = 6;
  put_u16(second.data.data(), static_cast<uint16_t>(static_cast<int16_t>(g[1])));
  put_u16(second.data.data() + 2, static_cast<uint16_t>(static_cast<int16_t>(g[3])));
  put_u16(second.data.data() + 4, static_cast<uint16_t>(static_cast<int16_t>(g[5])));
}

int AtiNetCanEmulator::respond(const CanFrame& req, const Wrench& load, uint16_t status,
                               CanFrame out[3]) const {
  if (req.extended || req.remote || static_cast<int>(req.id >> 4) != identity_.base_id) return 0;
  const uint8_t op = req.id & 0xF;
  const uint32_t base = static_cast<uint32_t>(identity_.base_id << 4);
  auto frame = [&](uint8_t opcode, uint8_t dlc) {
    CanFrame f;
    f.id = base | opcode;
    f.dlc = dlc;
    return f;
  };
  switch (op) {
    case ati::kReadGauges:
      if (req.dlc != 0) return 0;
      gauge_frames(identity_.base_id, gauges_for(load), status, out[0], out[1]);
      return 2;
    case ati::kCalibrationRow: {
      if (req.dlc != 1 || req.data[0] > 5) return 0;
      const int row = req.data[0];
      for (int k = 0; k < 3; ++k) {
        out[k] = frame(static_cast<uint8_t>(0x2 + k), 8);
        put_f32(out[k].data.data(), static_cast<float>(calibration_.matrix(row, 2 * k)));
        put_f32(out[k].data.data() + 4, static_cast<float>(calibration_.matrix(row, 2 * k + 1)));
      }
      return 3;
    }
    case ati::kSerialNumber: {
      out[0] = frame(ati::kSerialNumber, 8);
      for (size_t i = 0; i < 8; ++i) {
        out[0].data[i] = i < identity_.serial.size() ? static_cast<uint8_t>(identity_.serial[i]) : 0;
      }
      return 1;
    }
    case ati::kCountsPerUnit:
      out[0] = frame(ati::kCountsPerUnit, 8);
      put_u32(out[0].data.data(), static_cast<uint32_t>(calibration_.counts_per_force));
      put_u32(out[0].data.data() + 4, static_cast<uint32_t>(calibration_.counts_per_torque));
      return 1;
    case ati::kUnitCodes:
      out[0] = frame(ati::kUnitCodes, 2);
      out[0].data[0] = static_cast<uint8_t>(identity_.force_unit_code);
      out[0].data[1] = static_cast<uint8_t>(identity_.torque_unit_code);
      return 1;
    case ati::kFirmwareVersion:
      out[0] = frame(ati::kFirmwareVersion, 4);
      out[0].data[0] = static_cast<uint8_t>(identity_.firmware_major);
      out[0].data[1] = static_cast<uint8_t>(identity_.firmware_minor);
      put_u16(out[0].data.data() + 2, static_cast<uint16_t>(identity_.firmware_build));
      return 1;
    default:
      return 0;
  }
}

AtiCalibration simulated_calibration() {
  AtiCalibration c;
  c.counts_per_force = 1000000;
  c.counts_per_torque = 1000000;
  // 1 count ~ 0.01 N (forces) and 0.0005 N m (torques): matrix entries in counts per gauge
  // count, times CpF or CpT. Cross coupling of a few percent, fixed (not random).
  Matrix6d m;
  m << 10000, 300, -200, 150, 100, -50,
       -250, 10000, 180, -120, 60, 90,
       120, -90, 10000, 80, -150, 200,
       20, -15, 10, 500, 12, -8,
       -12, 18, -9, 10, 500, 15,
       8, 10, -14, -6, 9, 500;
  c.matrix = m;
  return c;
}

}  // namespace cfid::drivers
