// A sample of the robot's motion: B's pose (its frame, origin at its centre of mass) in the
// robot's base frame, from the arm's kinematics and the grip, on the wrench's clock.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace cfid {

struct MotionSample {
  double t = 0;                                          // s
  Eigen::Vector3d p = Eigen::Vector3d::Zero();           // m, base frame
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity(); // B's orientation in the base frame
};

}  // namespace cfid
