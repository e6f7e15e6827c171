// The driver loop: transport -> ATI protocol -> compensation -> LCM (FT_RAW, FT_WRENCH at
// the sensor rate, FT_STATUS at 10 Hz), obeying FT_COMMAND and reading the robot's flange
// state for gravity. One thread; the hot path (frame to published wrench) does not allocate:
// messages are encoded into buffers sized at start and published as raw bytes.
#pragma once

#include <lcm/lcm-cpp.hpp>

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "drivers/compensation/compensator.h"
#include "drivers/process/driver_params.h"
#include "drivers/sensor/ati_netcan.h"
#include "drivers/sensor/ati_rdt.h"
#include "drivers/transport/transport.h"

namespace cfid { class ft_command_t; class robot_state_t; }

namespace cfid::drivers {

// Builds the transport a configuration names (the sim loads its CSV here); nullptr for
// rdt:, which is no CAN transport (FtDriver opens its UDP stream itself).
std::unique_ptr<CanTransport> make_transport(const DriverParams& params);

struct DriverOutcome {
  int64_t samples = 0;
  std::string end_reason;  // "stopped", "end of recording", "duration reached"
};

class FtDriver {
 public:
  FtDriver(const DriverParams& params, lcm::LCM& lcm, std::unique_ptr<CanTransport> transport);
  ~FtDriver();

  // Opens the transport, reads the sensor's identity and calibration (or takes them from
  // the config). Throws IoError / InputError with what failed.
  void start();
  // Runs until `stop` is set, the transport finishes (recording or sim at its end),
  // `max_seconds` pass (> 0) or `max_samples` are published (> 0).
  DriverOutcome run(const std::atomic<bool>& stop, double max_seconds = 0, int64_t max_samples = 0);
  std::string transport_description() const;

  // One loop iteration's pieces, public for tests and benchmarks.
  void handle_sample(const RawSample& raw);
  void publish_status();
  const std::string& sensor_description() const { return sensor_description_; }
  const Compensator& compensator() const { return compensator_; }
  int64_t samples() const { return seq_; }
  // FT_COMMAND and robot-state messages refused: malformed on the wire, or a command whose
  // values are out of bounds (payload, tare_samples) or that may not run now (TARE in contact).
  int64_t messages_rejected() const { return messages_rejected_; }
  int64_t commands_refused() const { return commands_refused_; }

 private:
  // The two loops of run(): the same limits, the same ending.
  struct RunLimits {
    int64_t t0 = 0;  // monotonic us at the start
    double max_seconds = 0;
    int64_t max_samples = 0;
  };
  // Publishes FT_STATUS when `now` has reached next_us, and schedules the next one period later
  // (from now when the loop fell behind), for both loops.
  void publish_status_if_due(int64_t now, int64_t period_us, int64_t& next_us);
  std::string run_streamed(const std::atomic<bool>& stop, const RunLimits& limits);
  std::string run_polled(const std::atomic<bool>& stop, const RunLimits& limits);
  // Why the run ends now ("duration reached", ...), "" to go on.
  std::string limit_reached(const RunLimits& limits, int64_t now) const;
  // Handles the LCM messages waiting (FT_COMMAND, the robot state), a bounded number.
  void handle_lcm_input(int lcm_fd);
  void start_tare_at_start();
  // Raw handlers: each message is checked (lcmtypes/wire_check.h) before it is decoded; a
  // malformed one is counted (messages_rejected) and reported in FT_STATUS.last_error.
  void on_command_message(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void on_robot_state_message(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void on_command(const cfid::ft_command_t& msg);
  void on_robot_state(const cfid::robot_state_t& msg);
  void note_error(const std::string& what);
  void log(const std::string& line);
  const MotionState* current_motion(bool* fresh);
  void reset_counters();

  DriverParams params_;
  lcm::LCM& lcm_;
  std::unique_ptr<CanTransport> transport_;  // null for rdt:
  std::unique_ptr<RdtStream> rdt_;
  AtiNetCanDecoder decoder_;
  Compensator compensator_;
  std::string sensor_description_;

  // gravity
  MotionState fixed_motion_;
  MotionState robot_motion_;
  bool have_robot_state_ = false;
  bool awaiting_first_bias_ = false;  // tare_at_start: no FT_WRENCH before the first bias
  int64_t robot_state_us_ = 0;  // monotonic receipt time

  // publishing (buffers sized once)
  std::vector<uint8_t> raw_buffer_, wrench_buffer_, pose_buffer_;
  // The flange's pose from the last robot state that had a position (OBJECT_POSE).
  RigidTransform base_T_flange_;
  RigidTransform flange_T_object_;  // params_.flange_T_object(), once
  bool have_flange_pose_ = false;
  // B's pose in the base frame for the sample `seq`, on OBJECT_POSE, before its wrench.
  void publish_object_pose(int64_t utime, int64_t seq);
  int64_t seq_ = 0;
  int64_t published_since_reset_ = 0;
  int64_t saturation_count_ = 0;
  int64_t sensor_errors_ = 0;
  int64_t stale_robot_state_ = 0;
  int64_t messages_rejected_ = 0, commands_refused_ = 0;
  double last_contact_force_ = 0;  // |f| of the last FT_WRENCH (N)
  int64_t last_reconnects_ = 0;
  std::string last_error_;
  std::string last_logged_error_;
  int64_t last_error_log_us_ = 0;

  // sample rate over about one second
  int64_t rate_window_start_us_ = 0;
  int64_t rate_window_samples_ = 0;
  double sample_rate_hz_ = 0;
  lcm::Subscription* command_sub_ = nullptr;
  lcm::Subscription* state_sub_ = nullptr;
};

}  // namespace cfid::drivers
