// The configuration of cfid-ft-driver (config/ft_driver*.yaml), loaded and validated in
// full before anything opens: every error names the file, line, column and key.
#pragma once

#include <Eigen/Core>

#include <string>

#include "common/realtime.h"
#include "common/wrench.h"
#include "drivers/compensation/compensator.h"
#include "drivers/compensation/frames.h"
#include "drivers/sensor/ati_netcan.h"
#include "drivers/sensor/ati_rdt.h"
#include "drivers/sensor/sim_sensor.h"
#include "drivers/transport/candump.h"
#include "drivers/transport/slcan.h"
#include "drivers/transport/socketcan.h"

namespace cfid::drivers {

struct LcmChannels {
  std::string raw = "FT_RAW";
  std::string wrench = "FT_WRENCH";
  std::string status = "FT_STATUS";
  std::string command = "FT_COMMAND";
  std::string object_pose = "OBJECT_POSE";
};

// Bounds a payload and a tare must keep, in the config and in FT_COMMAND alike.
constexpr double kMaxPayloadMass = 1000;   // kg
constexpr double kMaxPayloadCom = 5;       // m from the sensor's origin
constexpr int kMaxTareSamples = 1000000;
// "" when the value is finite and within the bounds above, else what is wrong ("must be >= 0").
std::string mass_problem(double mass);
std::string com_problem(const Eigen::Vector3d& com);
// Both, naming the value ("mass 1e+308 kg is over 1000 kg: kilograms expected").
std::string payload_problem(double mass, const Eigen::Vector3d& com);

struct DriverParams {
  std::string config_path;  // "" when parsed from a string

  // transport.url: "slcan:/dev/ttyACM0", "socketcan:can0", "sim:demo.csv", "candump:log",
  // "rdt:192.168.1.1[:49152]" (ATI RDT over UDP: its own sensor layer, no CAN)
  std::string transport_url;
  std::string transport_kind;    // slcan, socketcan, sim, candump, rdt
  std::string transport_target;  // device, interface, file (resolved against the config)
  SlcanParams slcan;
  SocketCanParams socketcan;
  CandumpParams candump;
  RdtParams rdt;
  SimSensorParams sim;
  Eigen::Vector3d sim_gravity = Eigen::Vector3d(0, 0, -9.81);  // sensor frame, for the sim's payload
  Wrench sim_bias = Wrench::Zero();                              // the sim sensor's own offset

  // sensor
  int base_id = 0;
  double poll_rate_hz = 1000;
  bool poll = true;              // false: listen only (another host polls, or a recording)
  int info_timeout_ms = 100;
  int info_retries = 3;
  int active_calibration = -1;
  bool calibration_from_sensor = true;
  AtiCalibration calibration;    // when given in the config
  bool reading_is_sensor_on_tool = false;

  // bias
  bool tare_at_start = true;
  int tare_samples = 500;
  // FT_COMMAND TARE is refused (TARE_FORCED is not) while the biased contact force is above
  // this: a tare in contact would take the contact for the bias.
  double tare_max_force = 1.0;  // N
  Wrench initial_bias = Wrench::Zero();
  bool initial_bias_given = false;

  // payload
  bool payload_enabled = false;
  PayloadBody gripper;
  PayloadBody object;
  bool object_given = false;

  // gravity
  bool gravity_from_robot = false;
  Eigen::Vector3d fixed_gravity = Eigen::Vector3d(0, 0, -9.81);  // sensor frame
  std::string robot_state_channel = "ROBOT_STATE";
  FlangeMount mount;
  double robot_state_timeout_s = 0.1;
  bool inertia = true;

  // frames
  RigidTransform sensor_T_gripper;
  RigidTransform gripper_T_object;
  // B's pose in the base frame on OBJECT_POSE, one per wrench sample, from the robot state's
  // flange pose (gravity.robot_state_channel, gravity.flange_to_sensor) and the frames.
  bool publish_object_pose = false;

  // process
  std::string lcm_url;  // "" : LCM_DEFAULT_URL or LCM's default
  LcmChannels channels;
  double status_rate_hz = 10;
  RealtimeParams realtime;  // enabled only by --realtime

  // The compensator these parameters describe.
  CompensatorParams compensator() const;
  // B's frame in the flange's: mount, then frames (OBJECT_POSE, cfid robot-state).
  RigidTransform flange_T_object() const {
    return mount.flange_T_sensor * sensor_T_gripper * gripper_T_object;
  }
};

DriverParams load_driver_params(const std::string& path);
DriverParams parse_driver_params(const std::string& yaml_text, const std::string& name);
// Splits and checks a transport URL ("slcan:/dev/ttyACM0"); relative files are resolved
// against `base_dir`. Throws InputError naming `where`.
void set_transport_url(DriverParams& p, const std::string& url, const std::string& where,
                       const std::string& base_dir);

}  // namespace cfid::drivers
