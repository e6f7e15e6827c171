#include "estimator/model/motion_cone.h"

#include <Eigen/Geometry>

#include <cmath>

#include "estimator/model/pose.h"
#include "common/demand.h"

namespace cfid::model {

Displacement displacement_between(const Pose& from, const Pose& to, int dim) {
  const Eigen::Isometry3d a = pose_transform(from, dim), b = pose_transform(to, dim);
  const Eigen::Isometry3d rel = a.inverse() * b;
  Displacement d;
  d.translation = rel.translation();
  const Eigen::AngleAxisd aa(rel.linear());
  d.rotation = aa.axis() * aa.angle();
  if (dim == 2) {
    d.translation.z() = 0;
    d.rotation = Eigen::Vector3d(0, 0, std::remainder(to[2] - from[2], 2 * M_PI));
  }
  return d;
}

ContactMotion classify_contact_motion(const ContactPoint& contact, const Displacement& d,
                                      double scale, double threshold, Eigen::Vector3d* slip) {
  const Eigen::Vector3d u = d.translation + d.rotation.cross(contact.point);
  const double along = u.dot(contact.normal);  // the normal points from A into B
  Eigen::Vector3d tangential = u - along * contact.normal;
  if (slip) *slip = tangential;
  if (along > threshold * scale) return ContactMotion::kSeparating;
  if (tangential.norm() > threshold * scale) return ContactMotion::kSlipping;
  return ContactMotion::kSticking;
}

int motion_generators(const std::vector<ContactPoint>& contacts, const Task& task,
                      const Displacement& d, double threshold, int sides, Eigen::MatrixXd& out) {
  const int dim = task.dim;
  CFID_DEMAND(out.rows() == wrench_dim(task) &&
              out.cols() >= static_cast<Eigen::Index>(contacts.size()) * motion_edges(task, sides));
  double scale = 0;
  for (const auto& c : contacts)
    scale = std::max(scale, (d.translation + d.rotation.cross(c.point)).norm());
  // Friction forces on the circle of radius mu (dim 3: a polygon inscribed in it), so that the
  // motion cone lies inside the friction cones and so inside the pose's cone and its facet
  // form (drawn around the circle, wrench_space.h).
  const double mu = task.friction;
  int count = 0;
  auto add = [&](const Eigen::Vector3d& p, const Eigen::Vector3d& f) {
    if (dim == 2) {
      out(0, count) = f.x();
      out(1, count) = f.y();
      out(2, count) = p.x() * f.y() - p.y() * f.x();
    } else {
      out.col(count).head<3>() = f;
      out.col(count).tail<3>() = p.cross(f);
    }
    ++count;
  };
  for (const auto& c : contacts) {
    Eigen::Vector3d p = c.point, slip;
    if (dim == 2) p.z() = 0;
    switch (classify_contact_motion(c, d, scale, threshold, &slip)) {
      case ContactMotion::kSeparating:
        break;
      case ContactMotion::kSlipping:
        add(p, c.normal - mu * slip.normalized());
        break;
      case ContactMotion::kSticking: {
        if (dim == 2) {
          const Eigen::Vector3d t(-c.normal.y(), c.normal.x(), 0);
          add(p, c.normal + mu * t);
          add(p, c.normal - mu * t);
          break;
        }
        // A tangent basis of the normal, then the polygon's corners.
        const Eigen::Vector3d helper =
            std::abs(c.normal.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
        const Eigen::Vector3d t1 = c.normal.cross(helper).normalized(), t2 = c.normal.cross(t1);
        for (int k = 0; k < sides; ++k) {
          const double a = 2 * M_PI * k / sides;
          add(p, c.normal + mu * (std::cos(a) * t1 + std::sin(a) * t2));
        }
        break;
      }
    }
  }
  return count;
}

}  // namespace cfid::model
