// Static poses from a recording (for `cfid ft-calibrate`): an LCM log with FT_RAW and the
// robot's flange state (cfid.robot_state_t) is cut into stretches where the flange's
// orientation holds still; each long enough stretch becomes one StaticPose (mean reading,
// mean gravity in the sensor frame).
#pragma once

#include <string>
#include <vector>

#include "drivers/compensation/compensator.h"
#include "drivers/compensation/payload_identification.h"

namespace cfid::drivers {

struct StaticPoseOptions {
  std::string raw_channel = "FT_RAW";
  std::string state_channel = "ROBOT_STATE";
  FlangeMount mount;             // flange -> sensor and gravity in the base frame
  double still_deg = 0.5;        // a pose ends when gravity turns by more than this
  int min_samples = 50;          // shorter stretches (moving, settling) are dropped
  int skip_samples = 10;         // samples dropped at the start of each stretch (settling)
  double max_state_age_s = 0.05; // an FT_RAW sample needs a robot state this recent
};

struct StaticPoseLog {
  std::vector<StaticPose> poses;
  std::vector<double> pose_start_s;  // log time of each pose (s from the log's start)
  long raw_samples = 0;              // FT_RAW messages in the log
  long used_samples = 0;             // of them, in a kept pose
  long flagged_samples = 0;          // skipped: saturated, stale, incomplete
  long states = 0;                   // robot state messages
};

// Throws InputError for an unreadable log or one without the channels.
StaticPoseLog read_static_poses(const std::string& log_path, const StaticPoseOptions& options);

}  // namespace cfid::drivers
