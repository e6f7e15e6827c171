// `cfid robot-state`: a simulated robot state publisher. It plays a motion file (B's pose in
// the base frame, `cfid simulate --motion-out`) as the flange state the robot stack would
// publish on ROBOT_STATE, through the driver config's frames (flange -> sensor -> gripper ->
// object, inverted), paced by the file's times; cfid-ft-driver with publish_object_pose turns
// it back into B's pose on OBJECT_POSE.
#include <lcm/lcm-cpp.hpp>

#include <cfid/robot_state_t.hpp>

#include <chrono>
#include <cstdio>
#include <thread>

#include "common/cli/args.h"
#include "common/cli/lcm_url.h"
#include "common/cli/process_main.h"
#include "common/cli/run_guarded.h"
#include "common/demo_csv.h"
#include "common/errors.h"
#include "drivers/process/driver_params.h"
#include "tools/command.h"

namespace cfid::tools {
namespace {

int run_robot_state(const Args& args) {
  return cli::run_guarded("cfid robot-state", [&]() -> int {
    cli::ArgParser p("cfid robot-state",
                     "cfid robot-state --motion D.motion.csv --driver-config ft_driver.yaml "
                     "[--lcm-url URL] [--channel ROBOT_STATE]");
    p.option("motion", "B's pose in the base frame per sample (t,px,py,pz,qw,qx,qy,qz)");
    p.option("driver-config", "the driver's config: its frames and gravity.flange_to_sensor");
    p.option("lcm-url", "LCM URL (default: $LCM_DEFAULT_URL, else udpm with ttl 0)", "");
    p.flag("allow-network", cli::kAllowNetworkHelp);
    p.option("channel", "channel (default: the driver config's gravity.robot_state_channel)");
    if (!p.parse(args)) return kExitOk;
    if (!p.has("motion")) throw InputError("cfid robot-state: --motion is required");
    if (!p.has("driver-config")) throw InputError("cfid robot-state: --driver-config is required");
    const drivers::DriverParams d = drivers::load_driver_params(p.get("driver-config"));
    const std::vector<MotionSample> motion = read_motion_csv(p.get("motion"));
    const std::string channel = p.has("channel") ? p.get("channel") : d.robot_state_channel;
    const drivers::RigidTransform object_T_flange = d.flange_T_object().inverse();
    cli::install_stop_signals();
    const std::string url = cli::resolve_lcm_url(p.get("lcm-url"));
    cli::require_local_lcm_url(url, p.has("allow-network"));
    lcm::LCM lcm(url);
    if (!lcm.good()) throw IoError("LCM: cannot initialise (check --lcm-url)");
    cfid::robot_state_t m{};
    m.has_accelerations = false;
    m.has_position = true;
    const auto start = std::chrono::steady_clock::now();
    const double t0 = motion.front().t;
    size_t sent = 0;
    for (const MotionSample& s : motion) {
      if (cli::stop_flag().load()) break;
      std::this_thread::sleep_until(start + std::chrono::duration<double>(s.t - t0));
      const drivers::RigidTransform base_T_flange =
          drivers::RigidTransform::from_quaternion(s.p, s.q) * object_T_flange;
      const Eigen::Quaterniond q(base_T_flange.rotation);
      m.utime = std::chrono::duration_cast<std::chrono::microseconds>(
                    std::chrono::system_clock::now().time_since_epoch())
                    .count();
      m.orientation[0] = q.w();
      m.orientation[1] = q.x();
      m.orientation[2] = q.y();
      m.orientation[3] = q.z();
      for (int i = 0; i < 3; ++i) m.position[i] = base_T_flange.translation[i];
      lcm.publish(channel, &m);
      ++sent;
    }
    std::printf("cfid robot-state: %zu robot states on %s\n", sent, channel.c_str());
    return kExitOk;
  });
}

}  // namespace

CFID_COMMAND("robot-state", "play a motion file as the robot's flange state on ROBOT_STATE",
             run_robot_state);

}  // namespace cfid::tools
