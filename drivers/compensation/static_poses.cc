#include "drivers/compensation/static_poses.h"

#include <cfid/ft_raw_t.hpp>
#include <cfid/robot_state_t.hpp>
#include <lcm/lcm-cpp.hpp>

#include <cmath>
#include <cstdio>

#include "common/errors.h"
#include "drivers/sensor/wrench_flags.h"

namespace cfid::drivers {

StaticPoseLog read_static_poses(const std::string& path, const StaticPoseOptions& o) {
  {
    FILE* probe = std::fopen(path.c_str(), "rb");
    if (!probe) throw InputError(path + ": cannot open file");
    std::fclose(probe);
  }
  lcm::LogFile log(path, "r");
  if (!log.good()) throw InputError(path + ": not an LCM log");
  StaticPoseLog out;
  bool have_state = false;
  int64_t state_time = 0, first_time = -1;
  Eigen::Vector3d gravity = Eigen::Vector3d::Zero();

  // the stretch being collected
  Eigen::Vector3d ref_dir = Eigen::Vector3d::Zero();
  Wrench sum = Wrench::Zero();
  Eigen::Vector3d gsum = Eigen::Vector3d::Zero();
  int count = 0, seen = 0;
  int64_t stretch_start = 0;
  const double cos_still = std::cos(o.still_deg * M_PI / 180);
  auto close_stretch = [&]() {
    if (count >= o.min_samples) {
      StaticPose p;
      p.reading = sum / count;
      p.gravity = gsum / count;
      p.samples = count;
      out.poses.push_back(p);
      out.pose_start_s.push_back((stretch_start - first_time) * 1e-6);
      out.used_samples += count;
    }
    sum.setZero();
    gsum.setZero();
    count = 0;
    seen = 0;
  };

  for (const lcm::LogEvent* e = log.readNextEvent(); e; e = log.readNextEvent()) {
    if (first_time < 0) first_time = e->timestamp;
    if (e->channel == o.state_channel) {
      cfid::robot_state_t s;
      if (s.decode(e->data, 0, e->datalen) < 0) continue;
      const Eigen::Quaterniond q(s.orientation[0], s.orientation[1], s.orientation[2], s.orientation[3]);
      if (!(std::abs(q.norm() - 1) < 0.01)) continue;
      gravity = motion_from_flange(o.mount, q, false, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(),
                                   Eigen::Vector3d::Zero())
                    .gravity;
      have_state = true;
      state_time = e->timestamp;
      out.states++;
    } else if (e->channel == o.raw_channel) {
      cfid::ft_raw_t r;
      if (r.decode(e->data, 0, e->datalen) < 0) continue;
      out.raw_samples++;
      if (r.flags & (flags::kSaturated | flags::kStale | flags::kIncomplete)) {
        out.flagged_samples++;
        continue;
      }
      if (!have_state || (e->timestamp - state_time) > o.max_state_age_s * 1e6) {
        close_stretch();
        continue;
      }
      const Eigen::Vector3d dir = gravity.normalized();
      if (seen == 0 || dir.dot(ref_dir) < cos_still) {
        close_stretch();
        ref_dir = dir;
        stretch_start = e->timestamp;
      }
      ++seen;
      if (seen <= o.skip_samples) continue;
      Wrench w;
      w << r.force[0], r.force[1], r.force[2], r.torque[0], r.torque[1], r.torque[2];
      sum += w;
      gsum += gravity;
      ++count;
    }
  }
  close_stretch();
  if (out.raw_samples == 0) throw InputError(path + ": no " + o.raw_channel + " messages in the log");
  if (out.states == 0) throw InputError(path + ": no " + o.state_channel + " messages in the log (the robot's orientation is needed)");
  return out;
}

}  // namespace cfid::drivers
