// ATI Net CAN OEM board (9105-NETCANOEM; Schunk FT-CAN speaks the same protocol;
// docs/formats.md, "Sensor protocols"):
//   ID = (base_id << 4) | opcode, responses big-endian;
//   0x0 read gauges -> 0x0 (DLC 8: u16 status, SG0, SG2, SG4) + 0x1 (DLC 6: SG1, SG3, SG5)
//   0x2 calibration row r -> 0x2, 0x3, 0x4 (two float32 each); 0x5 serial; 0x6 set active
//   calibration; 0x7 counts per unit (u32 CpF, u32 CpT); 0x8 unit codes; 0xF firmware.
// The decoder is a pure state machine over frames (no I/O); read_ati_device_info() runs
// the start-up reads over a transport; AtiNetCanEmulator answers like a sensor (the
// simulated transport and the benchmarks use it).
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <string>

#include "drivers/sensor/raw_sample.h"
#include "drivers/transport/transport.h"

namespace cfid::drivers {

using Matrix6d = Eigen::Matrix<double, 6, 6>;

namespace ati {
enum Opcode : uint8_t {
  kReadGauges = 0x0,
  kGaugesSecond = 0x1,
  kCalibrationRow = 0x2,  // responses 0x2, 0x3, 0x4
  kSerialNumber = 0x5,
  kActiveCalibration = 0x6,
  kCountsPerUnit = 0x7,
  kUnitCodes = 0x8,
  kAdcDiagnostics = 0x9,
  kReset = 0xC,
  kSetBaseId = 0xD,
  kSetBaudDivisor = 0xE,
  kFirmwareVersion = 0xF,
};
// Status word bits.
constexpr uint16_t kStatusAnyError = 1u << 15;
// Error bits: everything but bit 15 itself that the manual names.
constexpr uint16_t kStatusErrorMask = 0x59FF;  // bits 0-8, 11, 12, 14
std::string describe_status(uint16_t status);  // "watchdog reset, supply too low" or "ok"
// SI factor of an ATI unit code (force: 1 lbf, 2 N, 3 klbf, 4 kN, 5 kgf, 6 gf; torque:
// 1 lbf-in, 2 lbf-ft, 3 N-m, 4 N-mm, 5 kgf-cm, 6 kN-m); 0 for an unknown code.
double force_unit_to_newton(int code);
double torque_unit_to_newton_metre(int code);
}  // namespace ati

struct AtiCalibration {
  Matrix6d matrix = Matrix6d::Identity();  // rows Fx..Tz, columns SG0..SG5
  double counts_per_force = 1;             // CpF
  double counts_per_torque = 1;            // CpT
  double force_unit = 1;                   // SI factor of the sensor's force unit
  double torque_unit = 1;
  // wrench (N, N m) = scale * matrix * gauges
  Matrix6d gauges_to_wrench() const;
};

struct AtiDeviceInfo {
  std::string serial;    // "" when the sensor did not answer
  std::string firmware;  // "1.0.17"
  int force_unit_code = 0, torque_unit_code = 0;
  bool calibration_read = false;
  AtiCalibration calibration;
  std::string describe() const;  // "ATI Net CAN OEM, serial FT12345, firmware 1.0.17"
};

struct AtiReadOptions {
  int base_id = 0;
  int timeout_ms = 100;       // per request
  int retries = 3;
  bool read_calibration = true;
  int active_calibration = -1;  // 0..15: select it first; -1 leaves it alone
};

// Reads serial, firmware, units, counts per unit and (when asked) the calibration matrix.
// Throws IoError naming the request the sensor did not answer.
AtiDeviceInfo read_ati_device_info(CanTransport& transport, const AtiReadOptions& options);

class AtiNetCanDecoder {
 public:
  explicit AtiNetCanDecoder(int base_id);
  void set_calibration(const AtiCalibration& calibration);

  CanFrame gauge_request() const;
  CanFrame request(uint8_t opcode, int data_byte = -1) const;

  // Feeds one received frame; writes 0..2 finished samples to out[] and returns how many.
  // Frames that do not belong to the sensor, wrong DLCs and opcodes are counted.
  //
  // Frames are paired by reply: a second frame (0x1) completes the newest first frame (0x0)
  // not completed yet, so a reply is never mixed with another. A reply whose second frame
  // comes after the next poll is late, not lost: it completes then (counted in frames_late)
  // and its sample is whole. A reply that cannot be completed (its second frame never came
  // before the next reply began, or two polls passed; a second frame without its first)
  // gives an INCOMPLETE copy of the last complete sample, never its own half with another's.
  int on_frame(const CanFrame& frame, RawSample out[2]);
  // Call when a new poll is about to be sent: a previous poll that got no frame at all gives
  // a STALE copy of the last complete sample (its reply may still come, late); one whose
  // first frame came is waited for one more poll. Returns 0 or 1 samples in out[0].
  int on_poll(int64_t host_utime, RawSample out[1]);

  // Forgets the polls in flight without counting them (the transport was reconnected).
  void abandon_poll() {
    have_first_ = false;
    outstanding_ = 0;
  }

  const SensorCounters& counters() const { return counters_; }
  void reset_counters() { counters_ = SensorCounters{}; }
  int base_id() const { return base_id_; }
  bool ever_sampled() const { return have_last_; }

 private:
  void finish(int64_t host_utime, int64_t device_utime, int32_t extra_flags, RawSample& out);
  // A reply is complete or given up: one poll fewer waits.
  void reply_done() {
    if (outstanding_ > 0) --outstanding_;
  }
  static constexpr int kMaxOutstanding = 2;  // polls waited for; older replies are lost
  int base_id_;
  Matrix6d to_wrench_ = Matrix6d::Identity();
  std::array<int32_t, 6> gauges_{};  // of the last complete reply
  int32_t status_ = 0;
  // The newest reply's first frame, waiting for its second.
  bool have_first_ = false;
  std::array<int32_t, 3> first_gauges_{};  // SG0, SG2, SG4
  int32_t first_status_ = 0;
  int polls_since_first_ = 0;  // polls sent since it came
  int outstanding_ = 0;        // polls sent whose reply is neither complete nor given up
  bool have_last_ = false;     // a complete sample was ever produced
  int64_t first_utime_ = 0, first_device_utime_ = 0;
  SensorCounters counters_;
};

// Answers like a Net CAN OEM sensor with a given calibration.
class AtiNetCanEmulator {
 public:
  struct Identity {
    std::string serial = "SIM00001";
    int firmware_major = 1, firmware_minor = 0, firmware_build = 0;
    int force_unit_code = 2, torque_unit_code = 3;  // N, N m
    int base_id = 0;
  };
  AtiNetCanEmulator(const AtiCalibration& calibration, Identity identity);

  // Gauges that make the sensor read `load` (N, N m, sensor frame): the calibration
  // inverted and rounded; `saturated` tells whether any gauge hit the int16 limits.
  std::array<int32_t, 6> gauges_for(const Wrench& load, bool* saturated = nullptr) const;
  // The frames the sensor sends in answer to `request` with the current load; returns how
  // many (0 for requests it ignores). out needs room for 3.
  int respond(const CanFrame& request, const Wrench& load, uint16_t status, CanFrame out[3]) const;
  static void gauge_frames(int base_id, const std::array<int32_t, 6>& gauges, uint16_t status,
                           CanFrame& first, CanFrame& second);

 private:
  AtiCalibration calibration_;
  Identity identity_;
  Matrix6d wrench_to_gauges_;
};

// A well-conditioned calibration for the simulated sensor (~0.01 N and 0.0005 N m per
// count, ±330 N, ±16 N m) with some cross coupling, as real matrices have.
AtiCalibration simulated_calibration();

}  // namespace cfid::drivers
