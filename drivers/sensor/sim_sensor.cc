#include "drivers/sensor/sim_sensor.h"

#include <algorithm>
#include <cmath>

#include "common/errors.h"

namespace cfid::drivers {

SimSensor::SimSensor(SimSensorParams params, std::vector<WrenchSample> samples, ToReading to_reading)
    : params_(std::move(params)),
      samples_(std::move(samples)),
      to_reading_(std::move(to_reading)),
      emulator_(params_.calibration, params_.identity),
      rng_(params_.seed) {
  if (samples_.empty()) throw InputError("sim:" + params_.csv_path + ": no samples to play");
  if (!(params_.speed > 0)) throw InputError("sim: speed must be > 0");
  if (!(params_.lead_in_s >= 0)) throw InputError("sim: lead_in_s must be >= 0");
}

double SimSensor::duration() const {
  return params_.lead_in_s + (samples_.back().t - samples_.front().t);
}

Wrench SimSensor::contact_at(double t) const {
  if (t < params_.lead_in_s) return Wrench::Zero();
  const double tf = samples_.front().t + (t - params_.lead_in_s);
  // The newest sample at or before tf (a sensor shows what is there now).
  auto it = std::upper_bound(samples_.begin(), samples_.end(), tf,
                             [](double v, const WrenchSample& s) { return v < s.t; });
  if (it == samples_.begin()) return samples_.front().w;
  return std::prev(it)->w;
}

bool SimSensor::send(const CanFrame& frame) {
  if (!open_) return false;
  counters_.frames_sent++;
  if (finished_) return true;
  const int64_t now = monotonic_us();
  Wrench load = Wrench::Zero();
  const bool gauge_poll = (frame.id & 0xF) == ati::kReadGauges && frame.dlc == 0;
  if (gauge_poll) {
    if (start_us_ < 0) start_us_ = now;
    double t = (now - start_us_) * 1e-6 * params_.speed;
    const double d = duration();
    if (t > d) {
      if (!params_.loop) {
        finished_ = true;
        return true;
      }
      t = std::fmod(t, d);
    }
    load = to_reading_(contact_at(t));
    if (params_.noise_force > 0 || params_.noise_torque > 0) {
      for (int i = 0; i < 3; ++i) load[i] += params_.noise_force * rng_.normal();
      for (int i = 3; i < 6; ++i) load[i] += params_.noise_torque * rng_.normal();
    }
  }
  CanFrame out[3];
  const int n = emulator_.respond(frame, load, 0, out);
  const int64_t host = wall_utime();
  for (int i = 0; i < n; ++i) {
    out[i].host_utime = host;
    queue_.push_back(out[i]);
  }
  return true;
}

int SimSensor::receive(CanFrame* out, int max, int64_t timeout_us, int wake_fd) {
  if (queue_.empty()) {
    wait_readable(-1, wake_fd, timeout_us);
    return 0;
  }
  int n = 0;
  while (n < max && !queue_.empty()) {
    out[n] = queue_.front();
    out[n].host_utime = wall_utime();
    queue_.pop_front();
    ++n;
    counters_.frames_received++;
  }
  return n;
}

}  // namespace cfid::drivers
