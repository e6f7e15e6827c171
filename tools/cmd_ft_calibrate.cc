// `cfid ft-calibrate LOG`: identifies the payload (mass, centre of mass) and the sensor's
// bias from a recording of static poses (FT_RAW plus the robot's flange orientation), with
// Ceres under a robust loss; prints the residuals per pose and writes the payload section.
//   cfid ft-calibrate poses.lcmlog --config config/ft_driver_can0.yaml --update-config
//   cfid ft-calibrate poses.lcmlog --out payload.yaml
#include <cstdio>
#include <sstream>
#include <string>

#include "common/atomic_file.h"
#include "common/cli/args.h"
#include "common/cli/run_guarded.h"
#include "common/errors.h"
#include "drivers/compensation/payload_identification.h"
#include "drivers/compensation/static_poses.h"
#include "drivers/process/driver_params.h"
#include "tools/command.h"

namespace cfid::tools {
namespace {

std::string payload_section(const drivers::PayloadEstimate& e, const std::string& log, size_t poses) {
  char buf[1024];
  std::snprintf(buf, sizeof buf,
                "payload:\n"
                "  # cfid ft-calibrate %s: %zu poses, rms residual %.4f N, %.5f N m\n"
                "  # bias at identification: [%.5f, %.5f, %.5f, %.6f, %.6f, %.6f]\n"
                "  enabled: true\n"
                "  gripper: {mass: %.6f, com: [%.6f, %.6f, %.6f]}\n",
                log.c_str(), poses, e.rms_force, e.rms_torque, e.bias[0], e.bias[1], e.bias[2],
                e.bias[3], e.bias[4], e.bias[5], e.mass, e.com.x(), e.com.y(), e.com.z());
  return buf;
}

// Replaces the top-level `payload:` block of a YAML text (up to the next top-level key),
// keeping everything else, comments included; appends it when there is none.
std::string replace_payload(const std::string& text, const std::string& section) {
  std::istringstream in(text);
  std::string line, out;
  bool skipping = false, replaced = false;
  while (std::getline(in, line)) {
    const bool top_level = !line.empty() && line[0] != ' ' && line[0] != '#' && line[0] != '\t';
    if (skipping && top_level) skipping = false;
    if (!skipping && top_level && line.rfind("payload:", 0) == 0) {
      out += section;
      skipping = true;
      replaced = true;
      continue;
    }
    if (!skipping) out += line + "\n";
  }
  if (!replaced) out += "\n" + section;
  return out;
}

int run(const Args& argv) {
  return cli::run_guarded("cfid ft-calibrate", [&]() -> int {
    cli::ArgParser args("cfid ft-calibrate",
                   "cfid ft-calibrate LOG [options]\n"
                   "Identifies payload mass, centre of mass and bias from an LCM log of static poses\n"
                   "(FT_RAW and the robot's flange state), robustly (Ceres, Cauchy loss).");
    args.positional("LOG", "LCM log (lcm-logger) with FT_RAW and the robot state");
    args.option("config", "driver configuration: flange_to_sensor, world gravity and channel names");
    args.option("raw-channel", "FT_RAW channel", "FT_RAW");
    args.option("state-channel", "robot state channel (default: the config's, else ROBOT_STATE)");
    args.option("still-deg", "a pose ends when the tool turns by more than this", "0.5");
    args.option("min-samples", "shortest pose kept (samples)", "50");
    args.option("out", "write the payload section to this file (atomically)");
    args.flag("update-config", "replace the payload section of --config in place (atomically)");
    if (!args.parse(argv)) return kExitOk;
    const std::string log = args.positionals().at(0);

    drivers::StaticPoseOptions o;
    o.raw_channel = args.get("raw-channel");
    if (args.has("config")) {
      const drivers::DriverParams p = drivers::load_driver_params(args.get("config"));
      o.mount = p.mount;
      o.state_channel = p.robot_state_channel;
      o.raw_channel = args.has("raw-channel") ? args.get("raw-channel") : p.channels.raw;
    }
    if (args.has("state-channel")) o.state_channel = args.get("state-channel");
    o.still_deg = args.get_double("still-deg");
    if (!(o.still_deg > 0 && o.still_deg < 30)) throw InputError("--still-deg must be in (0, 30)");
    o.min_samples = static_cast<int>(args.get_int("min-samples"));
    if (o.min_samples < 1) throw InputError("--min-samples must be >= 1");
    if (args.has("update-config") && !args.has("config")) throw InputError("--update-config needs --config FILE");

    const drivers::StaticPoseLog poses = drivers::read_static_poses(log, o);
    std::printf("%s: %ld FT_RAW samples (%ld flagged, skipped), %ld robot states, %zu static poses\n",
                log.c_str(), poses.raw_samples, poses.flagged_samples, poses.states, poses.poses.size());
    const drivers::PayloadEstimate e = drivers::identify_payload(poses.poses);

    std::printf("\n pose   t(s)  samples  |residual f| N  |residual t| N m   gravity in sensor frame\n");
    for (size_t i = 0; i < poses.poses.size(); ++i) {
      const auto& p = poses.poses[i];
      const auto& r = e.residuals[i];
      std::printf(" %4zu %7.2f %8d %15.4f %17.5f   [%6.2f %6.2f %6.2f]%s\n", i, poses.pose_start_s[i], p.samples,
                  r.head<3>().norm(), r.tail<3>().norm(), p.gravity.x(), p.gravity.y(), p.gravity.z(),
                  (r.head<3>().norm() > 3 * 1.5 * e.force_scale || r.tail<3>().norm() > 3 * 1.5 * e.torque_scale)
                      ? "  outlier"
                      : "");
    }
    std::printf("\nmass %.5f kg, centre of mass [%.5f %.5f %.5f] m (sensor frame)\n", e.mass, e.com.x(), e.com.y(), e.com.z());
    std::printf("bias [%.4f %.4f %.4f] N [%.5f %.5f %.5f] N m\n", e.bias[0], e.bias[1], e.bias[2], e.bias[3], e.bias[4], e.bias[5]);
    std::printf("rms residual %.4f N, %.5f N m; %d outlier pose(s); %s\n", e.rms_force, e.rms_torque, e.outliers,
                e.solver_summary.c_str());
    if (e.mass < 0) std::printf("warning: negative mass: check the sensor's sign convention (sensor.reading)\n");

    const std::string section = payload_section(e, log, poses.poses.size());
    if (args.has("out")) {
      write_file_atomically(args.get("out"), section);
      std::printf("wrote %s\n", args.get("out").c_str());
    }
    if (args.has("update-config")) {
      const std::string path = args.get("config");
      const std::string updated = replace_payload(read_file(path), section);
      drivers::parse_driver_params(updated, path);  // never write a config the driver refuses
      write_file_atomically(path, updated);
      std::printf("updated the payload section of %s\n", path.c_str());
    }
    if (!args.has("out") && !args.has("update-config")) std::printf("\n%s", section.c_str());
    return kExitOk;
  });
}

}  // namespace

CFID_COMMAND("ft-calibrate", "identify F/T payload mass, centre of mass and bias from static poses", run);

}  // namespace cfid::tools
