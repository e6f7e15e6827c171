// Rigid transforms and the wrench adjoint: moving a wrench between frames.
//
// Convention: parent_T_child is the pose of the child frame in the parent frame, so a point
// maps as x_parent = R x_child + p. A wrench (f, tau) given in the parent frame about the
// parent's origin is, in the child frame about the child's origin:
//   f_child   = R^T f
//   tau_child = R^T (tau - p x f)
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "common/wrench.h"

namespace cfid::drivers {

struct RigidTransform {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();

  RigidTransform operator*(const RigidTransform& other) const;  // composition
  RigidTransform inverse() const;
  static RigidTransform from_rpy(const Eigen::Vector3d& translation, const Eigen::Vector3d& rpy);
  static RigidTransform from_quaternion(const Eigen::Vector3d& translation,
                                        const Eigen::Quaterniond& q);
};

// Roll-pitch-yaw (fixed axes x, then y, then z: R = Rz(yaw) Ry(pitch) Rx(roll)).
Eigen::Matrix3d rotation_from_rpy(const Eigen::Vector3d& rpy);

// The wrench in the parent frame (about its origin) expressed in the child frame (about
// the child's origin).
Wrench wrench_to_child(const RigidTransform& parent_T_child, const Wrench& w_parent);
// The inverse move: child frame wrench to the parent frame.
Wrench wrench_to_parent(const RigidTransform& parent_T_child, const Wrench& w_child);

// The 6x6 matrix of wrench_to_child (the transposed adjoint of child_T_parent).
Eigen::Matrix<double, 6, 6> wrench_transform_matrix(const RigidTransform& parent_T_child);

}  // namespace cfid::drivers
