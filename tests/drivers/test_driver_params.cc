// The driver's configuration: the shipped files load; errors name the file, line and key.
#include <catch2/catch.hpp>

#include <string>

#include "common/errors.h"
#include "drivers/process/driver_params.h"
#include "tests/support/test_paths.h"

using namespace cfid::drivers;

namespace {
std::string error_of(const std::string& yaml) {
  try {
    parse_driver_params(yaml, "cfg.yaml");
  } catch (const cfid::InputError& e) {
    return e.what();
  }
  return "";
}
const char* kMinimal = "transport: {url: 'slcan:/dev/ttyACM0'}\n";
}  // namespace

TEST_CASE("the shipped configurations load") {
  const std::string dir = cfid::test::source_dir() + "/config/";
  const DriverParams sim = load_driver_params(dir + "ft_driver.yaml");
  CHECK(sim.transport_kind == "sim");
  CHECK(sim.payload_enabled);
  CHECK(sim.object_given);
  CHECK(sim.tare_at_start);
  const DriverParams can = load_driver_params(dir + "ft_driver_can0.yaml");
  CHECK(can.transport_kind == "socketcan");
  CHECK(can.transport_target == "can0");
  CHECK(can.gravity_from_robot);
  CHECK(can.robot_state_channel == "ROBOT_STATE");
  CHECK(can.gripper.inertia(0, 0) == Approx(0.0012));
  CHECK(can.realtime.cpu == 1);
  CHECK(!can.realtime.enabled);  // only --realtime turns it on
}

TEST_CASE("defaults of a minimal configuration") {
  const DriverParams p = parse_driver_params(kMinimal, "cfg.yaml");
  CHECK(p.transport_kind == "slcan");
  CHECK(p.slcan.device == "/dev/ttyACM0");
  CHECK(p.slcan.bitrate == 1000000);
  CHECK(p.poll_rate_hz == 1000);
  CHECK(p.calibration_from_sensor);
  CHECK(!p.payload_enabled);
  CHECK(p.channels.wrench == "FT_WRENCH");
  CHECK(p.status_rate_hz == 10);
}

TEST_CASE("configuration errors name the key and the place") {
  struct Case {
    std::string yaml;
    std::string expect;
  };
  const std::string m = kMinimal;
  const Case cases[] = {
      {"sensor: {}\n", "missing key 'transport'"},
      {"transport: {url: 'usb:/dev/x'}\n", "unknown kind 'usb'"},
      {"transport: {url: 'slcan:'}\n", "nothing after 'slcan:'"},
      {"transport: {url: 'slcan:/dev/x', speed: 3}\n", "unknown key 'transport.speed'"},
      {m + "sensor: {poll_rate_hz: 0}\n", "cfg.yaml:2:24: key 'sensor.poll_rate_hz': must be in [1"},
      {m + "sensor: {base_id: 200}\n", "key 'sensor.base_id'"},
      {m + "sensor: {protocol: jr3}\n", "key 'sensor.protocol': only 'ati_netcan'"},
      {m + "sensor: {calibration: nonsense}\n", "key 'sensor.calibration'"},
      {m + "sensor: {calibration: {matrix: [[1,0],[0,1]], counts_per_force: 1, counts_per_torque: 1}}\n",
       "key 'sensor.calibration.matrix'"},
      {m + "sensor: {reading: upside_down}\n", "key 'sensor.reading'"},
      {"transport: {url: 'slcan:/dev/x', slcan: {bitrate: 12345}}\n", "key 'transport.slcan.bitrate'"},
      {m + "payload: {gripper: {mass: -1, com: [0, 0, 0]}}\n", "key 'payload.gripper.mass': must be >= 0"},
      {m + "payload: {gripper: {mass: 1, com: [0, 0]}}\n", "'payload.gripper.com': expected 3 numbers"},
      {m + "payload: {gripper: {mass: 1, com: [0, 0, 50]}}\n", "metres expected"},
      {m + "payload: {gripper: {mass: 1.0, com: [0, 0, 0.1], inertia: [-1, 1, 1, 0, 0, 0]}}\n", "positive semi-definite"},
      {m + "payload: {object: {mass: 1, com: [0, 0, 0]}}\n", "missing key 'payload.gripper'"},
      {m + "gravity: {source: magic}\n", "key 'gravity.source'"},
      {m + "gravity: {fixed: [0, 0, -1]}\n", "key 'gravity.fixed': |g| is"},
      {m + "gravity: {flange_to_sensor: {quaternion: [1, 1, 0, 0]}}\n", "unit quaternion"},
      {m + "gravity: {flange_to_sensor: {rpy: [0, 0, 0], quaternion: [1, 0, 0, 0]}}\n", "either rpy or quaternion"},
      {m + "frames: {sensor_to_gripper: {translation: [0, 0, nan]}}\n", "'frames.sensor_to_gripper.translation'"},
      {m + "frames: {sensor_to_tool: {}}\n", "unknown key 'frames.sensor_to_tool'"},
      {m + "bias: {tare_samples: 0}\n", "key 'bias.tare_samples'"},
      {m + "bias: {initial: [1, 2, 3]}\n", "'bias.initial': expected 6 numbers"},
      {m + "lcm: {channels: {wrench: ''}}\n", "channel names must not be empty"},
      {m + "status_rate_hz: -1\n", "key 'status_rate_hz'"},
      {m + "realtime: {priority: 120}\n", "key 'realtime.priority'"},
      {m + "sim: {lead_in_s: -1}\n", "key 'sim.lead_in_s'"},
      {"transport: {url: 'candump:x.log'}\n", "a candump recording cannot answer calibration reads"},
      {m + "extra: 1\n", "cfg.yaml:2:1: unknown key 'extra'"},
      {"transport: [1, 2\n", "YAML syntax error"},
      {"", "empty configuration"},
      {"transport: {url: 'rdt:10.0.0.5:99999'}\n", "port '99999' must be 1..65535"},
      {"transport: {url: 'rdt:10.0.0.5', rdt: {counts_per_force: 0}}\n", "key 'transport.rdt.counts_per_force'"},
  };
  for (const Case& c : cases) {
    INFO(c.yaml);
    const std::string e = error_of(c.yaml);
    INFO("error: " << e);
    CHECK(e.find(c.expect) != std::string::npos);
  }
}

TEST_CASE("rdt: host, port and counts") {
  const DriverParams p = parse_driver_params(
      "transport: {url: 'rdt:192.168.1.1:49153', rdt: {counts_per_force: 1000000, counts_per_torque: 1000}}\n", "r.yaml");
  CHECK(p.transport_kind == "rdt");
  CHECK(p.rdt.host == "192.168.1.1");
  CHECK(p.rdt.port == 49153);
  CHECK(p.rdt.counts_per_torque == 1000);
  CHECK(parse_driver_params("transport: {url: 'rdt:netft'}\n", "r.yaml").rdt.port == 49152);
}

TEST_CASE("a configured calibration and relative sim paths") {
  const DriverParams p = parse_driver_params(
      "transport: {url: 'sim:demo.csv'}\n"
      "sensor:\n"
      "  calibration:\n"
      "    matrix: [[2,0,0,0,0,0],[0,2,0,0,0,0],[0,0,2,0,0,0],[0,0,0,3,0,0],[0,0,0,0,3,0],[0,0,0,0,0,3]]\n"
      "    counts_per_force: 200\n"
      "    counts_per_torque: 3000\n"
      "    torque_unit: Nmm\n",
      "/etc/cfid/ft.yaml");
  CHECK(p.transport_target == "/etc/cfid/demo.csv");
  CHECK(!p.calibration_from_sensor);
  CHECK(p.calibration.gauges_to_wrench()(0, 0) == Approx(0.01));
  CHECK(p.calibration.gauges_to_wrench()(3, 3) == Approx(1e-6));
  CHECK(p.sim.calibration.matrix(3, 3) == 3);  // the sim carries the configured calibration
}
