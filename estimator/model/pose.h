// B's pose (task.h's Pose) as a rigid transform and back, and roll-pitch-yaw angles.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "estimator/model/task.h"

namespace cfid::model {

// R and t of a pose (task.h conventions); dim 2 rotates about z.
Eigen::Isometry3d pose_transform(const Pose& pose, int dim);
Pose make_pose(const Eigen::Isometry3d& transform, int dim);
Pose make_pose_2d(double x, double y, double theta);
// R = Rz(yaw) Ry(pitch) Rx(roll) and back (pitch in [-pi/2, pi/2]).
Eigen::Matrix3d rotation_from_rpy(double roll, double pitch, double yaw);
Eigen::Vector3d rpy_from_rotation(const Eigen::Matrix3d& rotation);

}  // namespace cfid::model
