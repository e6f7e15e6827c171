#include "drivers/compensation/frames.h"

namespace cfid::drivers {

RigidTransform RigidTransform::operator*(const RigidTransform& o) const {
  RigidTransform r;
  r.rotation = rotation * o.rotation;
  r.translation = rotation * o.translation + translation;
  return r;
}

RigidTransform RigidTransform::inverse() const {
  RigidTransform r;
  r.rotation = rotation.transpose();
  r.translation = -(r.rotation * translation);
  return r;
}

Eigen::Matrix3d rotation_from_rpy(const Eigen::Vector3d& rpy) {
  return (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

RigidTransform RigidTransform::from_rpy(const Eigen::Vector3d& t, const Eigen::Vector3d& rpy) {
  RigidTransform r;
  r.rotation = rotation_from_rpy(rpy);
  r.translation = t;
  return r;
}

RigidTransform RigidTransform::from_quaternion(const Eigen::Vector3d& t, const Eigen::Quaterniond& q) {
  RigidTransform r;
  r.rotation = q.normalized().toRotationMatrix();
  r.translation = t;
  return r;
}

Wrench wrench_to_child(const RigidTransform& T, const Wrench& w) {
  const Eigen::Vector3d f = w.head<3>();
  const Eigen::Vector3d tau = w.tail<3>();
  Wrench out;
  out.head<3>() = T.rotation.transpose() * f;
  out.tail<3>() = T.rotation.transpose() * (tau - T.translation.cross(f));
  return out;
}

Wrench wrench_to_parent(const RigidTransform& T, const Wrench& w) {
  const Eigen::Vector3d f = T.rotation * w.head<3>();
  const Eigen::Vector3d tau = T.rotation * w.tail<3>();
  Wrench out;
  out.head<3>() = f;
  out.tail<3>() = tau + T.translation.cross(f);
  return out;
}

Eigen::Matrix<double, 6, 6> wrench_transform_matrix(const RigidTransform& T) {
  Eigen::Matrix3d px;
  const Eigen::Vector3d& p = T.translation;
  px << 0, -p.z(), p.y(), p.z(), 0, -p.x(), -p.y(), p.x(), 0;
  const Eigen::Matrix3d Rt = T.rotation.transpose();
  Eigen::Matrix<double, 6, 6> m = Eigen::Matrix<double, 6, 6>::Zero();
  m.topLeftCorner<3, 3>() = Rt;
  m.bottomRightCorner<3, 3>() = Rt;
  m.bottomLeftCorner<3, 3>() = -Rt * px;
  return m;
}

}  // namespace cfid::drivers
