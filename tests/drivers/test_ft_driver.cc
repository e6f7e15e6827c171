// The driver loop in-process on memq://: the simulated sensor playing a CSV with a known
// contact wrench, bias and payload; FT_WRENCH must give the CSV's wrench back, FT_RAW the
// raw reading, FT_STATUS the bias and identity; FT_COMMAND tare / payload / reset obeyed.
#include <catch2/catch.hpp>

#include <cfid/ft_command_t.hpp>
#include <cfid/ft_raw_t.hpp>
#include <cfid/ft_status_t.hpp>
#include <cfid/object_pose_t.hpp>
#include <cfid/robot_state_t.hpp>
#include <cfid/wrench_t.hpp>
#include <lcm/lcm-cpp.hpp>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <fstream>

#include "drivers/process/driver_params.h"
#include "drivers/process/ft_driver.h"

using namespace cfid::drivers;

namespace {
struct Collector {
  std::vector<cfid::wrench_t> wrenches;
  std::vector<cfid::ft_raw_t> raws;
  std::vector<cfid::ft_status_t> statuses;
  void on_wrench(const lcm::ReceiveBuffer*, const std::string&, const cfid::wrench_t* m) { wrenches.push_back(*m); }
  void on_raw(const lcm::ReceiveBuffer*, const std::string&, const cfid::ft_raw_t* m) { raws.push_back(*m); }
  void on_status(const lcm::ReceiveBuffer*, const std::string&, const cfid::ft_status_t* m) { statuses.push_back(*m); }
  void attach(lcm::LCM& l) {
    l.subscribe("FT_WRENCH", &Collector::on_wrench, this);
    l.subscribe("FT_RAW", &Collector::on_raw, this);
    l.subscribe("FT_STATUS", &Collector::on_status, this);
  }
};

// A CSV: `zeros` seconds of no contact, then `hold` seconds of the wrench w, at 1 kHz.
std::string write_csv(const char* tag, double zeros, double hold, const double w[6]) {
  const std::string path = "/tmp/cfid-test-ftdriver-" + std::to_string(::getpid()) + "-" + tag + ".csv";
  std::ofstream out(path);
  out << "t,fx,fy,fz,tx,ty,tz\n";
  const int n = static_cast<int>((zeros + hold) * 1000);
  for (int i = 0; i < n; ++i) {
    const double t = i * 0.001;
    out << t;
    for (int k = 0; k < 6; ++k) out << "," << (t < zeros ? 0.0 : w[k]);
    out << "\n";
  }
  return path;
}

const double kW[6] = {3.0, -2.0, 5.0, 0.1, 0.05, -0.02};
}  // namespace

TEST_CASE("the sim sensor's CSV wrench comes back through protocol and compensation") {
  const std::string csv = write_csv("a", 0.3, 0.5, kW);
  const DriverParams p = parse_driver_params(
      "transport: {url: 'sim:" + csv + "'}\n"
      "sensor: {poll_rate_hz: 1000}\n"
      "sim: {lead_in_s: 0.1, bias: [0.8, -0.5, 1.2, 0.02, -0.015, 0.01], gravity: [0, -9.81, 0], serial: FTSIM7}\n"
      "bias: {tare_at_start: true, tare_samples: 100}\n"
      "payload: {gripper: {mass: 0.6, com: [0, 0, 0.045]}, object: {mass: 0.2, com: [0.01, 0, 0.12]}}\n"
      "gravity: {source: fixed, fixed: [0, -9.81, 0]}\n"
      "frames:\n"
      "  sensor_to_gripper: {translation: [0, 0, 0.03], rpy: [0, 0, 1.5707963267948966]}\n"
      "  gripper_to_object: {translation: [0.02, 0, 0.09], rpy: [0.3, 0, 0]}\n",
      "inline.yaml");
  lcm::LCM lcm("memq://");
  REQUIRE(lcm.good());
  Collector c;
  c.attach(lcm);
  FtDriver d(p, lcm, make_transport(p));
  d.start();
  CHECK(d.sensor_description().find("serial FTSIM7") != std::string::npos);
  std::atomic<bool> stop{false};
  const DriverOutcome out = d.run(stop, 5.0);
  CHECK(out.end_reason.find("end of sim:") == 0);
  while (lcm.handleTimeout(0) > 0) {
  }
  REQUIRE(c.wrenches.size() > 300);  // ~900 at 1 kHz; fewer on a loaded machine
  // No FT_WRENCH until the start tare has its bias (100 samples; the 100th is published).
  REQUIRE(c.raws.size() == c.wrenches.size() + 99);
  CHECK(c.wrenches.front().seq == c.raws[99].seq);
  // seq counts up by one, utime never goes back
  for (size_t i = 1; i < c.wrenches.size(); ++i) {
    CHECK(c.wrenches[i].seq == c.wrenches[i - 1].seq + 1);
    CHECK(c.wrenches[i].utime >= c.wrenches[i - 1].utime);
  }
  // By the clock: 0.1 s lead-in and 0.3 s of zeros, then the contact until 0.9 s. Inside
  // the contact the CSV's wrench comes back within the gauges' resolution (0.01 N,
  // 0.0005 N m per count, a few counts through cross coupling).
  const int64_t t0 = c.raws.front().utime;
  const size_t n = c.wrenches.size();
  size_t in_contact = 0, in_zero = 0;
  for (size_t i = 0; i < n; ++i) {
    const auto& w = c.wrenches[i];
    const double t = (w.utime - t0) * 1e-6;
    if (t > 0.45 && t < 0.85) {
      ++in_contact;
      for (int k = 0; k < 3; ++k) CHECK(std::abs(w.force[k] - kW[k]) < 0.03);
      for (int k = 0; k < 3; ++k) CHECK(std::abs(w.torque[k] - kW[k + 3]) < 0.002);
      CHECK(w.status == (cfid::wrench_t::BIASED | cfid::wrench_t::COMPENSATED));
    } else if (t < 0.35 && i >= 10) {  // after the tare (100 samples), before the contact
      ++in_zero;
      for (int k = 0; k < 3; ++k) CHECK(std::abs(w.force[k]) < 0.03);
    }
  }
  CHECK(in_contact > 100);
  CHECK(in_zero > 20);
  // Every FT_WRENCH has its bias subtracted.
  for (const auto& w : c.wrenches) CHECK((w.status & cfid::wrench_t::BIASED));
  // FT_RAW carries the uncompensated reading: in the lead-in, bias + payload weight.
  const auto& r = c.raws[105];
  CHECK(r.force[1] == Approx(-0.5 - 0.8 * 9.81).margin(0.03));
  REQUIRE(!c.statuses.empty());
  const auto& st = c.statuses.back();
  CHECK(st.biased);
  CHECK(st.bias[0] == Approx(0.8).margin(0.02));
  CHECK(st.bias[2] == Approx(1.2).margin(0.02));
  CHECK(st.sensor.find("FTSIM7") != std::string::npos);
  CHECK(st.transport == "sim:" + csv);
  CHECK(st.frames_malformed == 0);
  CHECK(st.samples == static_cast<int64_t>(c.raws.size()));
  std::remove(csv.c_str());
}

TEST_CASE("FT_COMMAND: tare, set payload and reset counters are obeyed") {
  const std::string csv = write_csv("b", 0.0, 3.0, kW);
  const DriverParams p = parse_driver_params(
      "transport: {url: 'sim:" + csv + "'}\n"
      "sim: {lead_in_s: 0, bias: [0.5, 0, 0, 0, 0, 0]}\n"
      "bias: {tare_at_start: false}\n",
      "inline.yaml");
  lcm::LCM lcm("memq://");
  Collector c;
  c.attach(lcm);
  FtDriver d(p, lcm, make_transport(p));
  d.start();
  std::atomic<bool> stop{false};
  d.run(stop, 0, 100);
  // No tare yet: the sim's 0.5 N offset is in the wrench and BIASED is clear.
  REQUIRE(!c.wrenches.empty());
  CHECK(c.wrenches.back().force[0] == Approx(kW[0] + 0.5).margin(0.03));
  CHECK(!(c.wrenches.back().status & cfid::wrench_t::BIASED));

  cfid::ft_command_t cmd{};
  cmd.command = cfid::ft_command_t::TARE;
  cmd.tare_samples = 50;
  lcm.publish("FT_COMMAND", &cmd);
  d.run(stop, 0, 400);
  // The tare took the contact in too (as a tare must): now the wrench is zero, and biased.
  CHECK(std::abs(c.wrenches.back().force[0]) < 0.03);
  CHECK((c.wrenches.back().status & cfid::wrench_t::BIASED));
  CHECK(d.compensator().bias()[0] == Approx(kW[0] + 0.5).margin(0.03));

  cmd.command = cfid::ft_command_t::SET_PAYLOAD;
  cmd.mass = 0.1;
  cmd.com[0] = 0;
  cmd.com[1] = 0;
  cmd.com[2] = 0.05;
  lcm.publish("FT_COMMAND", &cmd);
  d.run(stop, 0, 500);
  // A 0.1 kg payload under the default gravity (0, 0, -9.81): +0.981 N along z compensated.
  CHECK(c.wrenches.back().force[2] == Approx(0.981).margin(0.03));
  CHECK((c.wrenches.back().status & cfid::wrench_t::COMPENSATED));

  cmd.command = cfid::ft_command_t::RESET_COUNTERS;
  lcm.publish("FT_COMMAND", &cmd);
  d.run(stop, 0, 520);
  d.publish_status();
  lcm.handleTimeout(0);
  REQUIRE(!c.statuses.empty());
  CHECK(c.statuses.back().samples < 30);
  std::remove(csv.c_str());
}

TEST_CASE("FT_COMMAND: payloads out of bounds, tare_samples out of bounds and a TARE in contact are refused") {
  // 0.3 s free, then in contact (|f| about 6 N); tared at start on the free samples.
  const std::string csv = write_csv("refuse", 0.3, 3.0, kW);
  const DriverParams p = parse_driver_params(
      "transport: {url: 'sim:" + csv + "'}\n"
      "sim: {lead_in_s: 0}\n"
      "bias: {tare_at_start: true, tare_samples: 50}\n",
      "inline.yaml");
  lcm::LCM lcm("memq://");
  Collector c;
  c.attach(lcm);
  FtDriver d(p, lcm, make_transport(p));
  d.start();
  std::atomic<bool> stop{false};
  d.run(stop, 0, 500);  // in contact now
  REQUIRE(!c.wrenches.empty());
  REQUIRE(std::abs(c.wrenches.back().force[0] - kW[0]) < 0.05);
  const double bias0 = d.compensator().bias()[0];
  auto send = [&](const cfid::ft_command_t& cmd, int64_t until) {
    lcm.publish("FT_COMMAND", &cmd);
    d.run(stop, 0, until);
  };
  int64_t until = 500;
  for (double mass : {double(INFINITY), -double(INFINITY), std::nan(""), 1e308, 1e6, -1.0}) {
    cfid::ft_command_t cmd{};
    cmd.command = cfid::ft_command_t::SET_PAYLOAD;
    cmd.mass = mass;
    send(cmd, until += 10);
  }
  for (double com : {double(INFINITY), std::nan(""), 10.0}) {
    cfid::ft_command_t cmd{};
    cmd.command = cfid::ft_command_t::SET_PAYLOAD;
    cmd.mass = 0.1;
    cmd.com[1] = com;
    send(cmd, until += 10);
  }
  CHECK(d.commands_refused() == 9);
  // Every FT_WRENCH after them is still the finite contact wrench, uncompensated.
  for (size_t i = c.wrenches.size() - 50; i < c.wrenches.size(); ++i) {
    CHECK(std::abs(c.wrenches[i].force[0] - kW[0]) < 0.05);
    CHECK(!(c.wrenches[i].status & cfid::wrench_t::COMPENSATED));
  }
  for (int32_t n : {-1, 1000001, INT32_MAX}) {
    cfid::ft_command_t cmd{};
    cmd.command = cfid::ft_command_t::TARE_FORCED;
    cmd.tare_samples = n;
    send(cmd, until += 10);
  }
  CHECK(d.commands_refused() == 12);
  CHECK_FALSE(d.compensator().tare_active());
  // A TARE in contact is refused; TARE_FORCED tares anyway.
  cfid::ft_command_t tare{};
  tare.command = cfid::ft_command_t::TARE;
  tare.tare_samples = 20;
  send(tare, until += 100);
  CHECK(d.commands_refused() == 13);
  CHECK(d.compensator().bias()[0] == Approx(bias0).margin(1e-9));
  tare.command = cfid::ft_command_t::TARE_FORCED;
  send(tare, until += 100);
  CHECK(d.commands_refused() == 13);
  CHECK(d.compensator().bias()[0] == Approx(bias0 + kW[0]).margin(0.05));
  // Malformed FT_COMMAND bytes: counted, ignored.
  const uint8_t junk[5] = {1, 2, 3, 4, 5};
  lcm.publish("FT_COMMAND", junk, sizeof junk);
  std::vector<uint8_t> longer(static_cast<size_t>(tare.getEncodedSize()) + 3);
  tare.encode(longer.data(), 0, static_cast<int>(longer.size()));
  lcm.publish("FT_COMMAND", longer.data(), static_cast<unsigned>(longer.size()));
  d.run(stop, 0, until += 20);
  CHECK(d.messages_rejected() == 2);
  std::remove(csv.c_str());
}

TEST_CASE("OBJECT_POSE: B's pose from the flange pose through the mount and the frames, per wrench seq") {
  const std::string csv = write_csv("pose", 0.1, 0.3, kW);
  const DriverParams p = parse_driver_params(
      "transport: {url: 'sim:" + csv + "'}\n"
      "sensor: {poll_rate_hz: 1000}\n"
      "sim: {lead_in_s: 0.05}\n"
      "bias: {tare_at_start: true, tare_samples: 20}\n"
      "gravity: {source: fixed, fixed: [0, 0, -9.81], flange_to_sensor: {translation: [0, 0, 0.01], rpy: [0, 0, 0.5]}}\n"
      "frames:\n"
      "  sensor_to_gripper: {translation: [0, 0, 0.03], rpy: [0, 0, 1.5707963267948966]}\n"
      "  gripper_to_object: {translation: [0.02, 0, 0.09], rpy: [0.3, 0, 0]}\n"
      "publish_object_pose: true\n",
      "inline.yaml");
  lcm::LCM lcm("memq://");
  REQUIRE(lcm.good());
  struct Poses {
    std::vector<cfid::object_pose_t> poses;
    std::vector<cfid::wrench_t> wrenches;
    std::vector<std::string> order;  // channel of each message, as received
    void on_pose(const lcm::ReceiveBuffer*, const std::string&, const cfid::object_pose_t* m) {
      poses.push_back(*m);
      order.push_back("pose");
    }
    void on_wrench(const lcm::ReceiveBuffer*, const std::string&, const cfid::wrench_t* m) {
      wrenches.push_back(*m);
      order.push_back("wrench");
    }
  } c;
  lcm.subscribe("OBJECT_POSE", &Poses::on_pose, &c);
  lcm.subscribe("FT_WRENCH", &Poses::on_wrench, &c);
  FtDriver d(p, lcm, make_transport(p));
  d.start();
  // The robot state: the flange at (0.4, -0.1, 0.6), turned 0.8 rad about z and 0.2 about x.
  const Eigen::Quaterniond qf = Eigen::AngleAxisd(0.8, Eigen::Vector3d::UnitZ()) *
                                Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitX());
  cfid::robot_state_t rs{};
  rs.utime = 1;
  rs.orientation[0] = qf.w();
  rs.orientation[1] = qf.x();
  rs.orientation[2] = qf.y();
  rs.orientation[3] = qf.z();
  rs.has_position = true;
  rs.position[0] = 0.4;
  rs.position[1] = -0.1;
  rs.position[2] = 0.6;
  lcm.publish("ROBOT_STATE", &rs);
  std::atomic<bool> stop{false};
  d.run(stop, 5.0);
  while (lcm.handleTimeout(0) > 0) {
  }
  REQUIRE(c.wrenches.size() > 100);
  REQUIRE(c.poses.size() >= c.wrenches.size() - 5);
  // Each pose comes before the wrench of its seq.
  size_t paired = 0;
  for (size_t i = 0; i + 1 < c.order.size(); ++i)
    if (c.order[i] == "pose" && c.order[i + 1] == "wrench") ++paired;
  CHECK(paired >= c.wrenches.size() - 5);
  // The independent composition: base_T_object = base_T_flange flange_T_sensor sensor_T_gripper
  // gripper_T_object, written out with Eigen's transforms.
  Eigen::Isometry3d f = Eigen::Isometry3d::Identity();
  f.linear() = qf.toRotationMatrix();
  f.translation() = Eigen::Vector3d(0.4, -0.1, 0.6);
  Eigen::Isometry3d m = Eigen::Isometry3d::Identity();
  m.linear() = Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  m.translation() = Eigen::Vector3d(0, 0, 0.01);
  Eigen::Isometry3d g = Eigen::Isometry3d::Identity();
  g.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  g.translation() = Eigen::Vector3d(0, 0, 0.03);
  Eigen::Isometry3d o = Eigen::Isometry3d::Identity();
  o.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()).toRotationMatrix();
  o.translation() = Eigen::Vector3d(0.02, 0, 0.09);
  const Eigen::Isometry3d b = f * m * g * o;
  const auto& last = c.poses.back();
  CHECK(Eigen::Vector3d(last.position[0], last.position[1], last.position[2]).isApprox(b.translation(), 1e-9));
  const Eigen::Quaterniond qb(last.orientation[0], last.orientation[1], last.orientation[2], last.orientation[3]);
  CHECK(qb.angularDistance(Eigen::Quaterniond(b.linear())) < 1e-9);
  // The robot state is older than the timeout (0.1 s) by the end: the late poses say so.
  CHECK((last.status & cfid::object_pose_t::STALE));
  std::remove(csv.c_str());
}
