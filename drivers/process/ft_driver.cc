#include "drivers/process/ft_driver.h"

#include <cfid/ft_command_t.hpp>
#include <cfid/ft_raw_t.hpp>
#include <cfid/ft_status_t.hpp>
#include <cfid/object_pose_t.hpp>
#include <cfid/robot_state_t.hpp>
#include <cfid/wrench_t.hpp>

#include <cmath>
#include <cstdio>

#include "common/demo_csv.h"
#include "common/errors.h"
#include "lcmtypes/wire_check.h"
#include "drivers/sensor/sim_sensor.h"
#include "drivers/sensor/wrench_flags.h"

namespace cfid::drivers {

static_assert(flags::kSaturated == cfid::wrench_t::SATURATED, "wrench_t flags");
static_assert(flags::kStale == cfid::wrench_t::STALE, "wrench_t flags");
static_assert(flags::kBiased == cfid::wrench_t::BIASED, "wrench_t flags");
static_assert(flags::kCompensated == cfid::wrench_t::COMPENSATED, "wrench_t flags");
static_assert(flags::kSensorError == cfid::wrench_t::SENSOR_ERROR, "wrench_t flags");
static_assert(flags::kIncomplete == cfid::wrench_t::INCOMPLETE, "wrench_t flags");

std::unique_ptr<CanTransport> make_transport(const DriverParams& p) {
  if (p.transport_kind == "slcan") return std::make_unique<SlcanTransport>(p.slcan);
  if (p.transport_kind == "socketcan") return std::make_unique<SocketCanTransport>(p.socketcan);
  if (p.transport_kind == "candump") return std::make_unique<CandumpTransport>(p.candump);
  if (p.transport_kind == "rdt") return nullptr;
  if (p.transport_kind == "sim") {
    std::vector<WrenchSample> samples = read_demo_csv(p.transport_target);
    // The sim sensor reads what the configured compensation turns back into the CSV's
    // wrench, plus its own bias (the tare at start removes it).
    CompensatorParams cp = p.compensator();
    cp.bias = p.sim_bias;
    auto inverse = std::make_shared<Compensator>(cp);
    MotionState motion;
    motion.gravity = p.sim_gravity;
    return std::make_unique<SimSensor>(p.sim, std::move(samples),
                                          [inverse, motion](const Wrench& contact_b) {
                                            return inverse->reading_for(contact_b, motion);
                                          });
  }
  throw InputError("transport '" + p.transport_url + "': unknown kind");
}

FtDriver::FtDriver(const DriverParams& params, lcm::LCM& lcm, std::unique_ptr<CanTransport> transport)
    : params_(params),
      lcm_(lcm),
      transport_(std::move(transport)),
      decoder_(params.base_id),
      compensator_(params.compensator()) {
  if (!lcm_.good()) throw IoError("LCM: cannot initialise (check --lcm-url and the network)");
  if (!transport_) {
    if (params_.transport_kind != "rdt") throw InputError("FtDriver: no transport");
    rdt_ = std::make_unique<RdtStream>(params_.rdt);
  }
  fixed_motion_.gravity = params_.fixed_gravity;
  raw_buffer_.resize(static_cast<size_t>(cfid::ft_raw_t().getEncodedSize()));
  wrench_buffer_.resize(static_cast<size_t>(cfid::wrench_t().getEncodedSize()));
  pose_buffer_.resize(static_cast<size_t>(cfid::object_pose_t().getEncodedSize()));
  flange_T_object_ = params_.flange_T_object();
  command_sub_ = lcm_.subscribe(params_.channels.command, &FtDriver::on_command_message, this);
  if (params_.gravity_from_robot || params_.publish_object_pose) {
    state_sub_ = lcm_.subscribe(params_.robot_state_channel, &FtDriver::on_robot_state_message, this);
  }
}

FtDriver::~FtDriver() {
  if (command_sub_) lcm_.unsubscribe(command_sub_);
  if (state_sub_) lcm_.unsubscribe(state_sub_);
  if (transport_) transport_->close();
  if (rdt_) rdt_->close();
}

std::string FtDriver::transport_description() const {
  return rdt_ ? rdt_->describe() : transport_->describe();
}

void FtDriver::log(const std::string& line) { std::fprintf(stderr, "cfid-ft-driver: %s\n", line.c_str()); }

void FtDriver::note_error(const std::string& what) {
  last_error_ = what;
  const int64_t now = monotonic_us();
  if (what != last_logged_error_ || now - last_error_log_us_ > 5000000) {
    if (now - last_error_log_us_ > 200000 || what != last_logged_error_) log(what);
    last_logged_error_ = what;
    last_error_log_us_ = now;
  }
}

// The start tare; until it has a bias, no FT_WRENCH goes out (handle_sample).
void FtDriver::start_tare_at_start() {
  if (params_.tare_at_start) compensator_.start_tare(params_.tare_samples);
  awaiting_first_bias_ = params_.tare_at_start;
}

void FtDriver::start() {
  if (rdt_) {
    rdt_->open();
    sensor_description_ = "ATI RDT (Net F/T) at " + params_.rdt.host + " (CpF " +
                          std::to_string(params_.rdt.counts_per_force) + ", CpT " +
                          std::to_string(params_.rdt.counts_per_torque) + ")";
    log("transport " + rdt_->describe() + " streaming; sensor: " + sensor_description_);
    start_tare_at_start();
    return;
  }
  transport_->open();
  log("transport " + transport_->describe() + " open");
  AtiCalibration calibration = params_.calibration;
  if (params_.poll) {
    AtiReadOptions o;
    o.base_id = params_.base_id;
    o.timeout_ms = params_.info_timeout_ms;
    o.retries = params_.info_retries;
    o.read_calibration = params_.calibration_from_sensor;
    o.active_calibration = params_.active_calibration;
    try {
      AtiDeviceInfo info = read_ati_device_info(*transport_, o);
      sensor_description_ = info.describe();
      if (info.calibration_read) calibration = info.calibration;
    } catch (const IoError& e) {
      if (params_.calibration_from_sensor) throw;
      sensor_description_ = "ATI Net CAN OEM (identity not read: " + std::string(e.what()) + ")";
    }
  } else {
    sensor_description_ = "ATI Net CAN OEM (listen only)";
  }
  decoder_.set_calibration(calibration);
  log("sensor: " + sensor_description_ + "; calibration " +
      (params_.calibration_from_sensor ? "read from the sensor" : "from the config") +
      " (CpF " + std::to_string(calibration.counts_per_force) + ", CpT " +
      std::to_string(calibration.counts_per_torque) + ")");
  start_tare_at_start();
  last_reconnects_ = transport_->counters().reconnects;
}

const MotionState* FtDriver::current_motion(bool* fresh) {
  *fresh = true;
  if (!params_.gravity_from_robot) return &fixed_motion_;
  if (!have_robot_state_) {
    *fresh = false;
    return nullptr;
  }
  if (monotonic_us() - robot_state_us_ > static_cast<int64_t>(params_.robot_state_timeout_s * 1e6)) {
    *fresh = false;
  }
  return &robot_motion_;
}

void FtDriver::handle_sample(const RawSample& raw) {
  ++seq_;
  ++published_since_reset_;
  ++rate_window_samples_;
  if (raw.flags & flags::kSaturated) ++saturation_count_;
  if (raw.flags & flags::kSensorError) ++sensor_errors_;

  bool fresh = true;
  const MotionState* motion = current_motion(&fresh);
  if (compensator_.tare_active() && !(raw.flags & (flags::kStale | flags::kIncomplete | flags::kSaturated))) {
    if (compensator_.add_tare_sample(raw.wrench, fresh ? motion : nullptr)) {
      awaiting_first_bias_ = false;
      const Wrench& b = compensator_.bias();
      char buf[200];
      std::snprintf(buf, sizeof buf, "tare done: bias [%.4f %.4f %.4f N, %.5f %.5f %.5f N m]", b[0], b[1],
                    b[2], b[3], b[4], b[5]);
      log(buf);
    }
  }

  cfid::ft_raw_t r;
  r.utime = raw.host_utime;
  r.sensor_utime = raw.sensor_utime;
  r.seq = seq_;
  for (int i = 0; i < 6; ++i) r.gauges[i] = raw.gauges[i];
  r.status = raw.status;
  for (int i = 0; i < 3; ++i) {
    r.force[i] = raw.wrench[i];
    r.torque[i] = raw.wrench[i + 3];
  }
  r.flags = raw.flags;
  r.encode(raw_buffer_.data(), 0, static_cast<int>(raw_buffer_.size()));
  lcm_.publish(params_.channels.raw, raw_buffer_.data(), static_cast<unsigned>(raw_buffer_.size()));
  // Until the start tare has a bias, a "contact wrench" would be the sensor's offset: an
  // estimator would take it for contact. FT_RAW carries the samples meanwhile.
  if (awaiting_first_bias_) return;

  int32_t status = raw.flags;
  const Wrench w = compensator_.contact(raw.wrench, motion, &status);
  if (!fresh && params_.payload_enabled) {
    status &= ~flags::kCompensated;  // gravity unknown or old: not trustworthy
    ++stale_robot_state_;
  }
  if (params_.publish_object_pose) publish_object_pose(raw.host_utime, seq_);
  cfid::wrench_t m;
  m.utime = raw.host_utime;
  m.seq = seq_;
  for (int i = 0; i < 3; ++i) {
    m.force[i] = w[i];
    m.torque[i] = w[i + 3];
  }
  m.status = status;
  last_contact_force_ = w.head<3>().norm();
  m.encode(wrench_buffer_.data(), 0, static_cast<int>(wrench_buffer_.size()));
  lcm_.publish(params_.channels.wrench, wrench_buffer_.data(), static_cast<unsigned>(wrench_buffer_.size()));
}

void FtDriver::publish_status() {
  const int64_t now = monotonic_us();
  if (rate_window_start_us_ == 0) rate_window_start_us_ = now;
  if (now - rate_window_start_us_ >= 1000000) {
    sample_rate_hz_ = rate_window_samples_ * 1e6 / static_cast<double>(now - rate_window_start_us_);
    rate_window_samples_ = 0;
    rate_window_start_us_ = now;
  }
  const SensorCounters& s = decoder_.counters();
  static const TransportCounters kNone;
  const TransportCounters& t = transport_ ? transport_->counters() : kNone;
  cfid::ft_status_t st;
  st.utime = wall_utime();
  st.transport = transport_description();
  st.sensor = sensor_description_;
  st.sample_rate_hz = sample_rate_hz_;
  st.samples = published_since_reset_;
  st.frames_received = t.frames_received;
  st.frames_dropped = t.frames_dropped + s.frames_lost;
  st.frames_late = s.frames_late;
  st.frames_malformed = t.malformed + s.malformed();
  st.sequence_gaps = s.sequence_gaps;
  st.saturation_count = saturation_count_;
  st.sensor_errors = sensor_errors_;
  st.last_status_word = s.last_status;
  for (int i = 0; i < 6; ++i) st.bias[i] = compensator_.bias()[i];
  st.biased = compensator_.biased();
  st.connected = rdt_ ? rdt_->connected() : transport_->connected();
  st.reconnects = t.reconnects;
  std::string err = last_error_;
  if (err.empty()) err = rdt_ ? rdt_->last_error : transport_->last_error();
  st.last_error = err;
  st.stale_samples = s.stale;
  st.incomplete_samples = s.incomplete;
  st.wrong_dlc = s.wrong_dlc;
  st.unknown_opcodes = s.unknown_opcodes;
  st.stray_ids = s.stray_ids;
  st.transport_errors = t.errors;
  st.bus_off = t.bus_off;
  st.restarts = t.restarts;
  if (rdt_) {
    st.frames_received = rdt_->datagrams;
    st.frames_malformed = rdt_->malformed;
    st.sequence_gaps = rdt_->sequence_gaps;
    st.transport_errors = rdt_->errors;
  }
  lcm_.publish(params_.channels.status, &st);
}

void FtDriver::reset_counters() {
  decoder_.reset_counters();
  if (transport_) transport_->reset_counters();
  if (rdt_) rdt_->datagrams = rdt_->malformed = rdt_->sequence_gaps = rdt_->errors = 0;
  published_since_reset_ = 0;
  saturation_count_ = 0;
  sensor_errors_ = 0;
  stale_robot_state_ = 0;
  last_reconnects_ = 0;
  last_error_.clear();
}

void FtDriver::on_command_message(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  cfid::ft_command_t msg;
  std::string why;
  if (!wire::decode_checked(rbuf->data, rbuf->data_size, msg, &why)) {
    ++messages_rejected_;
    note_error(channel + ": " + why + ", ignored");
    return;
  }
  on_command(msg);
}

void FtDriver::on_robot_state_message(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  cfid::robot_state_t msg;
  std::string why;
  if (!wire::decode_checked(rbuf->data, rbuf->data_size, msg, &why)) {
    ++messages_rejected_;
    note_error(channel + ": " + why + ", ignored");
    return;
  }
  on_robot_state(msg);
}

void FtDriver::on_command(const cfid::ft_command_t& cmd) {
  const cfid::ft_command_t* msg = &cmd;
  auto refuse = [&](const std::string& why) {
    ++commands_refused_;
    note_error("FT_COMMAND refused: " + why);
  };
  try {
    switch (msg->command) {
      case cfid::ft_command_t::TARE:
      case cfid::ft_command_t::TARE_FORCED: {
        if (msg->tare_samples < 0 || msg->tare_samples > kMaxTareSamples) {
          refuse("tare_samples " + std::to_string(msg->tare_samples) + " outside [0, " +
                 std::to_string(kMaxTareSamples) + "]");
          break;
        }
        // In contact, a tare would take the contact for the bias (before the first bias the
        // wrench is the sensor's offset, and a tare is what it needs).
        if (msg->command == cfid::ft_command_t::TARE && compensator_.biased() &&
            !(last_contact_force_ <= params_.tare_max_force)) {
          refuse("TARE in contact (|f| " + std::to_string(last_contact_force_) + " N above bias.tare_max_force " +
                 std::to_string(params_.tare_max_force) + " N); TARE_FORCED tares anyway");
          break;
        }
        const int n = msg->tare_samples > 0 ? msg->tare_samples : params_.tare_samples;
        compensator_.start_tare(n);
        log("FT_COMMAND: tare over " + std::to_string(n) + " samples");
        break;
      }
      case cfid::ft_command_t::SET_PAYLOAD: {
        const Eigen::Vector3d com(msg->com[0], msg->com[1], msg->com[2]);
        if (std::string p = payload_problem(msg->mass, com); !p.empty()) {
          refuse("SET_PAYLOAD: " + p);
          break;
        }
        compensator_.set_payload(msg->mass, com);
        log("FT_COMMAND: payload set to " + std::to_string(msg->mass) + " kg");
        break;
      }
      case cfid::ft_command_t::RESET_COUNTERS:
        reset_counters();
        log("FT_COMMAND: counters reset");
        break;
      default:
        refuse("unknown command " + std::to_string(msg->command));
    }
  } catch (const InputError& e) {
    refuse(e.what());
  }
}

void FtDriver::on_robot_state(const cfid::robot_state_t& state) {
  const cfid::robot_state_t* msg = &state;
  const Eigen::Quaterniond q(msg->orientation[0], msg->orientation[1], msg->orientation[2], msg->orientation[3]);
  const double norm = q.norm();
  if (!std::isfinite(norm) || std::abs(norm - 1) > 0.01) {
    ++messages_rejected_;
    note_error(params_.robot_state_channel + ": orientation is not a unit quaternion (norm " +
               std::to_string(norm) + "): ignored");
    return;
  }
  const Eigen::Vector3d lin(msg->linear_acceleration[0], msg->linear_acceleration[1], msg->linear_acceleration[2]);
  const Eigen::Vector3d om(msg->angular_velocity[0], msg->angular_velocity[1], msg->angular_velocity[2]);
  const Eigen::Vector3d al(msg->angular_acceleration[0], msg->angular_acceleration[1], msg->angular_acceleration[2]);
  const bool acc = msg->has_accelerations && lin.allFinite() && om.allFinite() && al.allFinite();
  robot_motion_ = motion_from_flange(params_.mount, q, acc, lin, om, al);
  have_robot_state_ = true;
  robot_state_us_ = monotonic_us();
  const Eigen::Vector3d position(msg->position[0], msg->position[1], msg->position[2]);
  if (msg->has_position && position.allFinite() && position.norm() < 1e3) {
    base_T_flange_ = RigidTransform::from_quaternion(position, q.normalized());
    have_flange_pose_ = true;
  }
}

void FtDriver::publish_object_pose(int64_t utime, int64_t seq) {
  if (!have_flange_pose_) return;
  const RigidTransform base_T_object = base_T_flange_ * flange_T_object_;
  cfid::object_pose_t m;
  m.utime = utime;
  m.seq = seq;
  const Eigen::Quaterniond q(base_T_object.rotation);
  for (int i = 0; i < 3; ++i) m.position[i] = base_T_object.translation[i];
  m.orientation[0] = q.w();
  m.orientation[1] = q.x();
  m.orientation[2] = q.y();
  m.orientation[3] = q.z();
  const bool stale =
      monotonic_us() - robot_state_us_ > static_cast<int64_t>(params_.robot_state_timeout_s * 1e6);
  m.status = stale ? cfid::object_pose_t::STALE : 0;
  m.encode(pose_buffer_.data(), 0, static_cast<int>(pose_buffer_.size()));
  lcm_.publish(params_.channels.object_pose, pose_buffer_.data(), static_cast<unsigned>(pose_buffer_.size()));
}

DriverOutcome FtDriver::run(const std::atomic<bool>& stop, double max_seconds, int64_t max_samples) {
  const RunLimits limits{monotonic_us(), max_seconds, max_samples};
  publish_status();
  DriverOutcome out;
  out.end_reason = rdt_ ? run_streamed(stop, limits) : run_polled(stop, limits);
  if (out.end_reason.empty()) out.end_reason = "stopped";
  publish_status();
  out.samples = seq_;
  return out;
}

std::string FtDriver::limit_reached(const RunLimits& limits, int64_t now) const {
  if (limits.max_seconds > 0 && now - limits.t0 >= static_cast<int64_t>(limits.max_seconds * 1e6))
    return "duration reached";
  if (limits.max_samples > 0 && seq_ >= limits.max_samples) return "sample count reached";
  return "";
}

void FtDriver::publish_status_if_due(int64_t now, int64_t period_us, int64_t& next_us) {
  if (now < next_us) return;
  publish_status();
  next_us += period_us;
  if (next_us < now) next_us = now + period_us;  // fell behind: one status, not a burst
}

void FtDriver::handle_lcm_input(int lcm_fd) {
  if (wait_readable(lcm_fd, -1, 0) & 1) {
    for (int guard = 0; guard < 64 && lcm_.handleTimeout(0) > 0; ++guard) {
    }
  }
}

// RDT: the sensor streams, no polls; a stream silent for a second is asked for again.
std::string FtDriver::run_streamed(const std::atomic<bool>& stop, const RunLimits& limits) {
  const int64_t status_period_us = static_cast<int64_t>(std::llround(1e6 / params_.status_rate_hz));
  int64_t next_status = limits.t0, last_sample = limits.t0;
  const int lcm_fd = lcm_.getFileno();
  RawSample samples[32];
  while (!stop.load(std::memory_order_relaxed)) {
    const int64_t now = monotonic_us();
    if (std::string reason = limit_reached(limits, now); !reason.empty()) return reason;
    publish_status_if_due(now, status_period_us, next_status);
    if (now - last_sample > 1000000) {  // the sensor stopped (or never started): ask again
      rdt_->restart_stream();
      last_sample = now;
    }
    const int n = rdt_->receive(samples, 32, std::max<int64_t>(0, std::min<int64_t>(next_status - now, 100000)), lcm_fd);
    for (int i = 0; i < n; ++i) handle_sample(samples[i]);
    if (n > 0) last_sample = monotonic_us();
    handle_lcm_input(lcm_fd);
  }
  return "";
}

// CAN: a gauge poll every period (when polling), frames decoded as they come.
std::string FtDriver::run_polled(const std::atomic<bool>& stop, const RunLimits& limits) {
  const int64_t period_us = static_cast<int64_t>(std::llround(1e6 / params_.poll_rate_hz));
  const int64_t status_period_us = static_cast<int64_t>(std::llround(1e6 / params_.status_rate_hz));
  int64_t next_poll = limits.t0;
  int64_t next_status = limits.t0;
  const int lcm_fd = lcm_.getFileno();
  CanFrame frames[64];
  RawSample samples[2];
  const CanFrame request = decoder_.gauge_request();
  while (!stop.load(std::memory_order_relaxed)) {
    int64_t now = monotonic_us();
    if (std::string reason = limit_reached(limits, now); !reason.empty()) return reason;
    if (transport_->finished()) return "end of " + transport_->describe();
    if (transport_->counters().reconnects != last_reconnects_) {
      last_reconnects_ = transport_->counters().reconnects;
      decoder_.abandon_poll();  // the poll in flight died with the device
    }
    if (params_.poll && now >= next_poll) {
      if (transport_->connected()) {
        const int n = decoder_.on_poll(wall_utime(), samples);
        for (int i = 0; i < n; ++i) handle_sample(samples[i]);
        if (!transport_->send(request)) note_error(transport_->last_error());
      }
      next_poll += period_us;
      if (next_poll < now) next_poll = now + period_us;  // fell behind: do not burst
    }
    publish_status_if_due(now, status_period_us, next_status);
    now = monotonic_us();
    int64_t timeout = std::min(next_status - now, static_cast<int64_t>(100000));
    if (params_.poll) timeout = std::min(timeout, next_poll - now);
    const int n = transport_->receive(frames, 64, std::max<int64_t>(0, timeout), lcm_fd);
    for (int i = 0; i < n; ++i) {
      const int k = decoder_.on_frame(frames[i], samples);
      for (int j = 0; j < k; ++j) handle_sample(samples[j]);
    }
    handle_lcm_input(lcm_fd);
  }
  return "";
}

}  // namespace cfid::drivers
