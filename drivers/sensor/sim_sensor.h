// `sim:`: an emulated ATI Net CAN OEM board behind the transport interface: the driver talks
// to it as to a bus with the sensor on it. It plays a demonstration CSV (the contact wrench of
// A on B in B's frame) in real time: each gauge poll is answered with the two gauge frames
// that make the configured compensation reproduce the CSV's wrench (the caller supplies that
// inverse as `to_reading`), through the calibration inverted and rounded to int16 gauges.
// Reads of serial, firmware, units, counts per unit and the calibration matrix are answered
// too, so the driver's start-up and protocol layer run exactly as with hardware.
#pragma once

#include <deque>
#include <functional>
#include <string>
#include <vector>

#include "common/rng.h"
#include "common/wrench.h"
#include "drivers/sensor/ati_netcan.h"
#include "drivers/transport/transport.h"

namespace cfid::drivers {

struct SimSensorParams {
  std::string csv_path;           // for describe()
  bool loop = false;              // start again at the end (else the transport finishes)
  double lead_in_s = 0.5;         // free samples (zero contact) before the file starts
  double speed = 1.0;             // playback speed factor
  double noise_force = 0;         // extra Gaussian noise (N, N m, sigma per axis)
  double noise_torque = 0;
  uint32_t seed = 1;
  AtiCalibration calibration = simulated_calibration();
  AtiNetCanEmulator::Identity identity;
};

class SimSensor : public CanTransport {
 public:
  using ToReading = std::function<Wrench(const Wrench& contact_b)>;
  SimSensor(SimSensorParams params, std::vector<WrenchSample> samples, ToReading to_reading);

  void open() override { open_ = true; }
  void close() override { open_ = false; }
  bool send(const CanFrame& frame) override;
  int receive(CanFrame* out, int max, int64_t timeout_us, int wake_fd) override;
  bool connected() const override { return open_; }
  bool finished() const override { return finished_; }
  std::string describe() const override { return "sim:" + params_.csv_path; }

  // The contact wrench (B's frame) the simulation plays at playback time t (s).
  Wrench contact_at(double t) const;
  double duration() const;  // lead-in + file

 private:
  SimSensorParams params_;
  std::vector<WrenchSample> samples_;
  ToReading to_reading_;
  AtiNetCanEmulator emulator_;
  std::deque<CanFrame> queue_;
  Rng rng_;  // the extra noise
  int64_t start_us_ = -1;
  bool open_ = false;
  bool finished_ = false;
};

}  // namespace cfid::drivers
