#include "drivers/process/driver_params.h"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include <cmath>
#include <cstdlib>

#include "common/atomic_file.h"
#include "common/errors.h"
#include "common/yaml_params.h"

namespace cfid::drivers {

namespace y = cfid::yaml;

std::string mass_problem(double mass) {
  if (!std::isfinite(mass)) return "is not a finite number";
  if (mass < 0) return "must be >= 0";
  if (mass > kMaxPayloadMass) return "is over 1000 kg: kilograms expected";
  return "";
}

std::string com_problem(const Eigen::Vector3d& com) {
  if (!com.allFinite()) return "is not finite";
  if (com.norm() > kMaxPayloadCom) return "is more than 5 m from the sensor: metres expected";
  return "";
}

std::string payload_problem(double mass, const Eigen::Vector3d& com) {
  if (std::string p = mass_problem(mass); !p.empty()) return "mass " + std::to_string(mass) + " kg " + p;
  if (std::string p = com_problem(com); !p.empty()) return "centre of mass " + p;
  return "";
}

namespace {

std::string dir_of(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? std::string(".") : path.substr(0, slash);
}

std::string resolve(const std::string& base_dir, const std::string& p) {
  if (p.empty() || p[0] == '/') return p;
  return base_dir + "/" + p;
}

Eigen::Vector3d vec3(const YAML::Node& m, const char* key, const std::string& file,
                     const std::string& ctx) {
  const auto v = y::get_doubles(m, key, file, ctx, 3);
  return Eigen::Vector3d(v[0], v[1], v[2]);
}

Wrench vec6(const YAML::Node& m, const char* key, const std::string& file, const std::string& ctx) {
  const auto v = y::get_doubles(m, key, file, ctx, 6);
  Wrench w;
  for (int i = 0; i < 6; ++i) w[i] = v[i];
  return w;
}

[[noreturn]] void bad(const std::string& file, const YAML::Node& node, const std::string& key,
                      const std::string& what) {
  throw InputError(y::where(file, node) + ": key '" + key + "': " + what);
}

RigidTransform transform(const YAML::Node& n, const std::string& file, const std::string& ctx) {
  y::check_keys(n, file, ctx, {"translation", "rpy", "quaternion"});
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  if (n["translation"]) t = vec3(n, "translation", file, ctx);
  if (n["rpy"] && n["quaternion"]) bad(file, n, ctx, "give either rpy or quaternion, not both");
  if (n["quaternion"]) {
    const auto q = y::get_doubles(n, "quaternion", file, ctx, 4);
    const double norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    if (std::abs(norm - 1) > 1e-3) {
      bad(file, n["quaternion"], ctx + ".quaternion", "must be a unit quaternion [w, x, y, z], norm is " + std::to_string(norm));
    }
    return RigidTransform::from_quaternion(t, Eigen::Quaterniond(q[0], q[1], q[2], q[3]));
  }
  Eigen::Vector3d rpy = Eigen::Vector3d::Zero();
  if (n["rpy"]) rpy = vec3(n, "rpy", file, ctx);
  return RigidTransform::from_rpy(t, rpy);
}

PayloadBody body(const YAML::Node& n, const std::string& file, const std::string& ctx) {
  y::check_keys(n, file, ctx, {"mass", "com", "inertia"});
  PayloadBody b;
  b.mass = y::get_double(n, "mass", file, ctx);
  if (std::string p = mass_problem(b.mass); !p.empty()) bad(file, n["mass"], ctx + ".mass", p);
  b.com = vec3(n, "com", file, ctx);
  if (std::string p = com_problem(b.com); !p.empty()) bad(file, n["com"], ctx + ".com", p);
  if (n["inertia"]) {
    // [ixx, iyy, izz, ixy, ixz, iyz] about the centre of mass, sensor axes
    const auto v = y::get_doubles(n, "inertia", file, ctx, 6);
    b.inertia << v[0], v[3], v[4], v[3], v[1], v[5], v[4], v[5], v[2];
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(b.inertia);
    if (es.eigenvalues().minCoeff() < -1e-12) {
      bad(file, n["inertia"], ctx + ".inertia", "is not positive semi-definite");
    }
  }
  return b;
}

AtiCalibration calibration(const YAML::Node& n, const std::string& file, const std::string& ctx) {
  y::check_keys(n, file, ctx, {"matrix", "counts_per_force", "counts_per_torque", "force_unit", "torque_unit"});
  AtiCalibration c;
  const YAML::Node m = n["matrix"];
  if (!m || !m.IsSequence() || m.size() != 6) bad(file, m ? m : n, ctx + ".matrix", "expected 6 rows of 6 numbers");
  for (int r = 0; r < 6; ++r) {
    const YAML::Node row = m[r];
    if (!row.IsSequence() || row.size() != 6) bad(file, row, ctx + ".matrix", "row " + std::to_string(r) + ": expected 6 numbers");
    for (int k = 0; k < 6; ++k) c.matrix(r, k) = y::as_double(row[k], file, ctx + ".matrix");
  }
  if (std::abs(c.matrix.determinant()) < 1e-12) bad(file, m, ctx + ".matrix", "is singular");
  c.counts_per_force = y::get_double(n, "counts_per_force", file, ctx);
  c.counts_per_torque = y::get_double(n, "counts_per_torque", file, ctx);
  if (c.counts_per_force <= 0) bad(file, n["counts_per_force"], ctx + ".counts_per_force", "must be > 0");
  if (c.counts_per_torque <= 0) bad(file, n["counts_per_torque"], ctx + ".counts_per_torque", "must be > 0");
  if (n["force_unit"]) {
    const std::string u = y::get_string(n, "force_unit", file, ctx);
    if (u == "N") c.force_unit = 1;
    else if (u == "lbf") c.force_unit = ati::force_unit_to_newton(1);
    else if (u == "kN") c.force_unit = 1000;
    else bad(file, n["force_unit"], ctx + ".force_unit", "expected N, kN or lbf, got '" + u + "'");
  }
  if (n["torque_unit"]) {
    const std::string u = y::get_string(n, "torque_unit", file, ctx);
    if (u == "Nm") c.torque_unit = 1;
    else if (u == "Nmm") c.torque_unit = 0.001;
    else if (u == "lbf-in") c.torque_unit = ati::torque_unit_to_newton_metre(1);
    else bad(file, n["torque_unit"], ctx + ".torque_unit", "expected Nm, Nmm or lbf-in, got '" + u + "'");
  }
  return c;
}

void positive(const std::string& file, const YAML::Node& parent, const char* key,
              const std::string& ctx, double v, double lo, double hi) {
  if (!(v >= lo && v <= hi)) {
    bad(file, parent[key], ctx.empty() ? std::string(key) : ctx + "." + key, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + std::to_string(v));
  }
}

// transport: the URL and the settings of each kind.
void parse_transport(const YAML::Node& root, const std::string& file, DriverParams& p) {
  const YAML::Node t = root["transport"];
  if (!t) throw InputError(file + ": missing key 'transport'");
  y::check_keys(t, file, "transport", {"url", "slcan", "reconnect", "candump", "rdt"});
  set_transport_url(p, y::get_string(t, "url", file, "transport"), y::where(file, t["url"]) + ": key 'transport.url'", dir_of(file));
  if (const YAML::Node s = t["slcan"]) {
    y::check_keys(s, file, "transport.slcan", {"bitrate", "tty_baudrate", "timestamps", "reply_timeout_ms"});
    y::read(s, "bitrate", p.slcan.bitrate, file, "transport.slcan");
    if (slcan_bitrate_command(p.slcan.bitrate).empty()) {
      bad(file, s["bitrate"], "transport.slcan.bitrate", "must be one of 10000 20000 50000 100000 125000 250000 500000 800000 1000000");
    }
    y::read(s, "tty_baudrate", p.slcan.tty_baudrate, file, "transport.slcan");
    y::read(s, "timestamps", p.slcan.timestamps, file, "transport.slcan");
    y::read(s, "reply_timeout_ms", p.slcan.reply_timeout_ms, file, "transport.slcan");
    positive(file, s, "reply_timeout_ms", "transport.slcan", p.slcan.reply_timeout_ms, 1, 60000);
  }
  if (const YAML::Node r = t["reconnect"]) {
    y::check_keys(r, file, "transport.reconnect", {"min_ms", "max_ms"});
    y::read(r, "min_ms", p.slcan.reconnect_min_ms, file, "transport.reconnect");
    y::read(r, "max_ms", p.slcan.reconnect_max_ms, file, "transport.reconnect");
    positive(file, r, "min_ms", "transport.reconnect", p.slcan.reconnect_min_ms, 1, 600000);
    positive(file, r, "max_ms", "transport.reconnect", p.slcan.reconnect_max_ms, p.slcan.reconnect_min_ms, 600000);
  }
  if (const YAML::Node r = t["rdt"]) {
    y::check_keys(r, file, "transport.rdt", {"counts_per_force", "counts_per_torque"});
    y::read(r, "counts_per_force", p.rdt.counts_per_force, file, "transport.rdt");
    y::read(r, "counts_per_torque", p.rdt.counts_per_torque, file, "transport.rdt");
    positive(file, r, "counts_per_force", "transport.rdt", p.rdt.counts_per_force, 1e-9, 1e12);
    positive(file, r, "counts_per_torque", "transport.rdt", p.rdt.counts_per_torque, 1e-9, 1e12);
  }
  if (const YAML::Node c = t["candump"]) {
    y::check_keys(c, file, "transport.candump", {"speed"});
    y::read(c, "speed", p.candump.speed, file, "transport.candump");
    positive(file, c, "speed", "transport.candump", p.candump.speed, 0, 1000);
  }
}

// sensor: protocol, polling, start-up reads, calibration, the sign of the reading.
void parse_sensor(const YAML::Node& root, const std::string& file, DriverParams& p) {
  if (const YAML::Node s = root["sensor"]) {
    y::check_keys(s, file, "sensor", {"protocol", "base_id", "poll_rate_hz", "poll", "info_timeout_ms", "info_retries", "active_calibration", "calibration", "reading"});
    if (s["protocol"]) {
      const std::string proto = y::get_string(s, "protocol", file, "sensor");
      if (proto != "ati_netcan") bad(file, s["protocol"], "sensor.protocol", "only 'ati_netcan' is supported, got '" + proto + "'");
    }
    y::read(s, "base_id", p.base_id, file, "sensor");
    positive(file, s, "base_id", "sensor", p.base_id, 0, 127);
    y::read(s, "poll_rate_hz", p.poll_rate_hz, file, "sensor");
    positive(file, s, "poll_rate_hz", "sensor", p.poll_rate_hz, 1, 20000);
    y::read(s, "poll", p.poll, file, "sensor");
    y::read(s, "info_timeout_ms", p.info_timeout_ms, file, "sensor");
    positive(file, s, "info_timeout_ms", "sensor", p.info_timeout_ms, 1, 60000);
    y::read(s, "info_retries", p.info_retries, file, "sensor");
    positive(file, s, "info_retries", "sensor", p.info_retries, 1, 100);
    y::read(s, "active_calibration", p.active_calibration, file, "sensor");
    positive(file, s, "active_calibration", "sensor", p.active_calibration, -1, 15);
    if (const YAML::Node c = s["calibration"]) {
      if (c.IsScalar()) {
        if (c.Scalar() != "from_sensor") bad(file, c, "sensor.calibration", "expected 'from_sensor' or a mapping with matrix and counts");
      } else {
        p.calibration = calibration(c, file, "sensor.calibration");
        p.calibration_from_sensor = false;
      }
    }
    if (s["reading"]) {
      const std::string r = y::get_string(s, "reading", file, "sensor");
      if (r == "load_on_sensor") p.reading_is_sensor_on_tool = false;
      else if (r == "sensor_on_tool") p.reading_is_sensor_on_tool = true;
      else bad(file, s["reading"], "sensor.reading", "expected load_on_sensor or sensor_on_tool, got '" + r + "'");
    }
  }
  if (p.transport_kind == "candump" && p.calibration_from_sensor) {
    throw InputError(file + ": key 'sensor.calibration': a candump recording cannot answer calibration reads: give the matrix and counts in the config");
  }
}

// sim: the emulated board (the sensor's calibration unless it has its own). True when it
// names its own gravity.
bool parse_sim(const YAML::Node& root, const std::string& file, DriverParams& p) {
  bool sim_gravity_given = false;
  if (const YAML::Node s = root["sim"]) {
    y::check_keys(s, file, "sim", {"loop", "lead_in_s", "speed", "noise_force", "noise_torque", "seed", "gravity", "bias", "serial", "calibration"});
    y::read(s, "loop", p.sim.loop, file, "sim");
    y::read(s, "lead_in_s", p.sim.lead_in_s, file, "sim");
    positive(file, s, "lead_in_s", "sim", p.sim.lead_in_s, 0, 3600);
    y::read(s, "speed", p.sim.speed, file, "sim");
    positive(file, s, "speed", "sim", p.sim.speed, 1e-3, 1000);
    y::read(s, "noise_force", p.sim.noise_force, file, "sim");
    positive(file, s, "noise_force", "sim", p.sim.noise_force, 0, 100);
    y::read(s, "noise_torque", p.sim.noise_torque, file, "sim");
    positive(file, s, "noise_torque", "sim", p.sim.noise_torque, 0, 10);
    int seed = 1;
    y::read(s, "seed", seed, file, "sim");
    p.sim.seed = static_cast<uint32_t>(seed);
    if (s["gravity"]) {
      p.sim_gravity = vec3(s, "gravity", file, "sim");
      sim_gravity_given = true;
    }
    if (s["bias"]) p.sim_bias = vec6(s, "bias", file, "sim");
    y::read(s, "serial", p.sim.identity.serial, file, "sim");
    if (p.sim.identity.serial.size() > 8) bad(file, s["serial"], "sim.serial", "at most 8 characters");
    if (s["calibration"]) p.sim.calibration = calibration(s["calibration"], file, "sim.calibration");
  }
  if (!p.calibration_from_sensor && !(root["sim"] && root["sim"]["calibration"])) {
    p.sim.calibration = p.calibration;  // the simulated sensor carries the configured calibration
  }
  p.sim.identity.base_id = p.base_id;
  return sim_gravity_given;
}

// bias: tare at start, initial bias.
void parse_bias(const YAML::Node& root, const std::string& file, DriverParams& p) {
  if (const YAML::Node b = root["bias"]) {
    y::check_keys(b, file, "bias", {"tare_at_start", "tare_samples", "tare_max_force", "initial"});
    y::read(b, "tare_at_start", p.tare_at_start, file, "bias");
    y::read(b, "tare_samples", p.tare_samples, file, "bias");
    positive(file, b, "tare_samples", "bias", p.tare_samples, 1, kMaxTareSamples);
    y::read(b, "tare_max_force", p.tare_max_force, file, "bias");
    positive(file, b, "tare_max_force", "bias", p.tare_max_force, 0, 1e4);
    if (b["initial"]) {
      p.initial_bias = vec6(b, "initial", file, "bias");
      p.initial_bias_given = true;
    }
  }
}

// payload: gripper and object.
void parse_payload(const YAML::Node& root, const std::string& file, DriverParams& p) {
  if (const YAML::Node pl = root["payload"]) {
    y::check_keys(pl, file, "payload", {"enabled", "gripper", "object"});
    p.payload_enabled = true;
    y::read(pl, "enabled", p.payload_enabled, file, "payload");
    if (!pl["gripper"]) throw InputError(y::where(file, pl) + ": missing key 'payload.gripper'");
    p.gripper = body(pl["gripper"], file, "payload.gripper");
    if (pl["object"]) {
      p.object = body(pl["object"], file, "payload.object");
      p.object_given = true;
    }
  }
}

// gravity: fixed or from the robot state, the mount, inertia; the sim's gravity follows the
// fixed one unless the sim named its own.
void parse_gravity(const YAML::Node& root, const std::string& file, bool sim_gravity_given,
                   DriverParams& p) {
  if (const YAML::Node g = root["gravity"]) {
    y::check_keys(g, file, "gravity", {"source", "fixed", "robot_state_channel", "world", "flange_to_sensor", "timeout_ms", "inertia"});
    const std::string src = g["source"] ? y::get_string(g, "source", file, "gravity") : "fixed";
    if (src == "fixed") p.gravity_from_robot = false;
    else if (src == "robot_state") p.gravity_from_robot = true;
    else bad(file, g["source"], "gravity.source", "expected fixed or robot_state, got '" + src + "'");
    if (g["fixed"]) {
      p.fixed_gravity = vec3(g, "fixed", file, "gravity");
      const double norm = p.fixed_gravity.norm();
      if (norm < 9.0 || norm > 10.5) bad(file, g["fixed"], "gravity.fixed", "|g| is " + std::to_string(norm) + " m/s^2: expected about 9.81");
      if (!sim_gravity_given) p.sim_gravity = p.fixed_gravity;
    }
    y::read(g, "robot_state_channel", p.robot_state_channel, file, "gravity");
    if (p.robot_state_channel.empty()) bad(file, g["robot_state_channel"], "gravity.robot_state_channel", "must not be empty");
    if (g["world"]) {
      p.mount.world_gravity = vec3(g, "world", file, "gravity");
      const double norm = p.mount.world_gravity.norm();
      if (norm < 9.0 || norm > 10.5) bad(file, g["world"], "gravity.world", "|g| is " + std::to_string(norm) + " m/s^2: expected about 9.81");
    }
    if (g["flange_to_sensor"]) p.mount.flange_T_sensor = transform(g["flange_to_sensor"], file, "gravity.flange_to_sensor");
    double timeout_ms = p.robot_state_timeout_s * 1000;
    y::read(g, "timeout_ms", timeout_ms, file, "gravity");
    positive(file, g, "timeout_ms", "gravity", timeout_ms, 1, 60000);
    p.robot_state_timeout_s = timeout_ms / 1000;
    y::read(g, "inertia", p.inertia, file, "gravity");
  }
}

// frames: sensor -> gripper -> object.
void parse_frames(const YAML::Node& root, const std::string& file, DriverParams& p) {
  if (const YAML::Node f = root["frames"]) {
    y::check_keys(f, file, "frames", {"sensor_to_gripper", "gripper_to_object"});
    if (f["sensor_to_gripper"]) p.sensor_T_gripper = transform(f["sensor_to_gripper"], file, "frames.sensor_to_gripper");
    if (f["gripper_to_object"]) p.gripper_T_object = transform(f["gripper_to_object"], file, "frames.gripper_to_object");
  }
}

// lcm: URL and channel names; the status rate.
void parse_lcm(const YAML::Node& root, const std::string& file, DriverParams& p) {
  if (const YAML::Node l = root["lcm"]) {
    y::check_keys(l, file, "lcm", {"url", "channels"});
    y::read(l, "url", p.lcm_url, file, "lcm");
    if (const YAML::Node c = l["channels"]) {
      y::check_keys(c, file, "lcm.channels", {"raw", "wrench", "status", "command", "object_pose"});
      y::read(c, "raw", p.channels.raw, file, "lcm.channels");
      y::read(c, "wrench", p.channels.wrench, file, "lcm.channels");
      y::read(c, "status", p.channels.status, file, "lcm.channels");
      y::read(c, "command", p.channels.command, file, "lcm.channels");
      y::read(c, "object_pose", p.channels.object_pose, file, "lcm.channels");
      for (const std::string* ch : {&p.channels.raw, &p.channels.wrench, &p.channels.status,
                                    &p.channels.command, &p.channels.object_pose}) {
        if (ch->empty()) bad(file, c, "lcm.channels", "channel names must not be empty");
      }
    }
  }
  y::read(root, "publish_object_pose", p.publish_object_pose, file, "");
  y::read(root, "status_rate_hz", p.status_rate_hz, file, "");
  positive(file, root, "status_rate_hz", "", p.status_rate_hz, 0.1, 1000);
}

// realtime: priority, CPU, memory lock (applied with --realtime only).
void parse_realtime(const YAML::Node& root, const std::string& file, DriverParams& p) {
  if (const YAML::Node r = root["realtime"]) {
    y::check_keys(r, file, "realtime", {"priority", "cpu", "lock_memory"});
    y::read(r, "priority", p.realtime.priority, file, "realtime");
    positive(file, r, "priority", "realtime", p.realtime.priority, 1, 99);
    y::read(r, "cpu", p.realtime.cpu, file, "realtime");
    positive(file, r, "cpu", "realtime", p.realtime.cpu, -1, 1023);
    y::read(r, "lock_memory", p.realtime.lock_memory, file, "realtime");
  }
}

}  // namespace

void set_transport_url(DriverParams& p, const std::string& url, const std::string& where,
                       const std::string& base_dir) {
  const size_t colon = url.find(':');
  if (colon == std::string::npos) {
    throw InputError(where + ": transport '" + url +
                     "': expected slcan:DEVICE, socketcan:IFACE, sim:CSV, candump:LOG or rdt:HOST[:PORT]");
  }
  p.transport_url = url;
  p.transport_kind = url.substr(0, colon);
  p.transport_target = url.substr(colon + 1);
  if (p.transport_kind != "slcan" && p.transport_kind != "socketcan" && p.transport_kind != "sim" &&
      p.transport_kind != "candump" && p.transport_kind != "rdt") {
    throw InputError(where + ": transport '" + url + "': unknown kind '" + p.transport_kind +
                     "' (slcan, socketcan, sim, candump, rdt)");
  }
  if (p.transport_target.empty()) {
    throw InputError(where + ": transport '" + url + "': nothing after '" + p.transport_kind + ":'");
  }
  if (p.transport_kind == "sim" || p.transport_kind == "candump") {
    p.transport_target = resolve(base_dir, p.transport_target);
  }
  p.slcan.device = p.transport_target;
  p.socketcan.interface = p.transport_target;
  p.candump.path = p.transport_target;
  p.sim.csv_path = p.transport_target;
  if (p.transport_kind == "rdt") {
    const size_t c = p.transport_target.rfind(':');
    p.rdt.host = p.transport_target.substr(0, c);
    if (c != std::string::npos) {
      const std::string port = p.transport_target.substr(c + 1);
      char* end = nullptr;
      const long v = std::strtol(port.c_str(), &end, 10);
      if (port.empty() || *end != '\0' || v < 1 || v > 65535) {
        throw InputError(where + ": transport '" + url + "': port '" + port + "' must be 1..65535");
      }
      p.rdt.port = static_cast<int>(v);
    }
    if (p.rdt.host.empty()) throw InputError(where + ": transport '" + url + "': no host");
  }
  if (p.transport_kind == "socketcan" && p.transport_target.size() >= 16) {
    throw InputError(where + ": transport '" + url + "': interface name longer than 15 characters");
  }
}

CompensatorParams DriverParams::compensator() const {
  CompensatorParams c;
  c.bias = initial_bias;
  c.bias_given = initial_bias_given;
  c.payload = payload_enabled;
  c.body = object_given ? combine(gripper, object) : gripper;
  c.inertia = inertia;
  c.sensor_T_object = sensor_T_gripper * gripper_T_object;
  c.reading_is_sensor_on_tool = reading_is_sensor_on_tool;
  return c;
}

DriverParams parse_driver_params(const std::string& text, const std::string& file) {
  const YAML::Node root = y::load_string(text, file);
  if (!root || root.IsNull()) throw InputError(file + ": empty configuration");
  y::check_keys(root, file, "", {"transport", "sensor", "sim", "bias", "payload", "gravity", "frames", "lcm", "publish_object_pose", "status_rate_hz", "realtime"});
  DriverParams p;
  p.config_path = file;
  parse_transport(root, file, p);
  parse_sensor(root, file, p);
  p.sim_gravity = p.fixed_gravity;
  const bool sim_gravity_given = parse_sim(root, file, p);
  parse_bias(root, file, p);
  parse_payload(root, file, p);
  parse_gravity(root, file, sim_gravity_given, p);
  parse_frames(root, file, p);
  parse_lcm(root, file, p);
  parse_realtime(root, file, p);
  if (!p.poll && p.transport_kind == "sim") {
    throw InputError(file + ": key 'sensor.poll': the simulated sensor answers polls only: poll must be true");
  }
  return p;
}

DriverParams load_driver_params(const std::string& path) {
  return parse_driver_params(read_file(path), path);
}

}  // namespace cfid::drivers
