// Demonstration CSV files (docs/formats.md): t,fx,fy,fz,tx,ty,tz; their motion files,
// t,px,py,pz,qw,qx,qy,qz; and their labels, t,cf.
#pragma once

#include <string>
#include <vector>

#include "common/motion.h"
#include "common/wrench.h"

namespace cfid {

// Reads a demonstration. Throws cfid::InputError "PATH:LINE: what is wrong" on a missing
// column, a non-numeric cell, NaN or infinity, a time that does not increase, an empty file.
std::vector<WrenchSample> read_demo_csv(const std::string& path);
std::vector<WrenchSample> parse_demo_csv(const std::string& text, const std::string& name);

// Formats samples as demo CSV (header, one row per sample, %.6g-class precision).
std::string format_demo_csv(const std::vector<WrenchSample>& samples,
                            const std::string& comment = "");

// Motion files: B's pose in the robot's base frame per sample, on the wrench's clock. Throws
// cfid::InputError "PATH:LINE: ..." as read_demo_csv does, and for a quaternion whose norm is
// not 1 (within 1e-3; it is normalised).
std::vector<MotionSample> read_motion_csv(const std::string& path);
std::vector<MotionSample> parse_motion_csv(const std::string& text, const std::string& name);
std::string format_motion_csv(const std::vector<MotionSample>& samples);

// Labels files: "t,cf" rows.
struct LabelSample {
  double t = 0;
  std::string cf;  // canonical CF name or "none"
};
std::vector<LabelSample> read_labels_csv(const std::string& path);
std::string format_labels_csv(const std::vector<LabelSample>& labels);

}  // namespace cfid
