#include "estimator/model/pose.h"

#include <algorithm>
#include <cmath>

namespace cfid::model {

Eigen::Matrix3d rotation_from_rpy(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

Eigen::Vector3d rpy_from_rotation(const Eigen::Matrix3d& r) {
  const double pitch = std::asin(std::clamp(-r(2, 0), -1.0, 1.0));
  const double roll = std::atan2(r(2, 1), r(2, 2));
  const double yaw = std::atan2(r(1, 0), r(0, 0));
  return Eigen::Vector3d(roll, pitch, yaw);
}

Eigen::Isometry3d pose_transform(const Pose& pose, int dim) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  if (dim == 2) {
    t.linear() = Eigen::AngleAxisd(pose[2], Eigen::Vector3d::UnitZ()).toRotationMatrix();
    t.translation() = Eigen::Vector3d(pose[0], pose[1], 0);
  } else {
    Eigen::Quaterniond q(pose[3], pose[4], pose[5], pose[6]);
    const double n = q.norm();
    if (n > 0) q.coeffs() /= n;
    t.linear() = q.toRotationMatrix();
    t.translation() = pose.head<3>();
  }
  return t;
}

Pose make_pose(const Eigen::Isometry3d& transform, int dim) {
  Pose p = Pose::Zero();
  if (dim == 2) {
    p[0] = transform.translation().x();
    p[1] = transform.translation().y();
    p[2] = std::atan2(transform.linear()(1, 0), transform.linear()(0, 0));
  } else {
    p.head<3>() = transform.translation();
    Eigen::Quaterniond q(transform.linear());
    q.normalize();
    if (q.w() < 0) q.coeffs() = -q.coeffs();  // one representative of +-q
    p[3] = q.w();
    p[4] = q.x();
    p[5] = q.y();
    p[6] = q.z();
  }
  return p;
}

Pose make_pose_2d(double x, double y, double theta) {
  Pose p = Pose::Zero();
  p[0] = x;
  p[1] = y;
  p[2] = theta;
  return p;
}

}  // namespace cfid::model
