// Closest points between points and segments, the primitives of element distances.
#pragma once

#include <Eigen/Core>

namespace cfid::model {

// The point of segment a-b closest to p (a when the segment has no length).
Eigen::Vector3d closest_on_segment(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& p);
// Distance from p to segment a-b in the plane.
double dist_point_segment2(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& p);
// Closest points c1 on segment p1-q1 and c2 on p2-q2 (Ericson, Real-Time Collision Detection
// 5.1.9).
void closest_segments(const Eigen::Vector3d& p1, const Eigen::Vector3d& q1, const Eigen::Vector3d& p2,
                      const Eigen::Vector3d& q2, Eigen::Vector3d& c1, Eigen::Vector3d& c2);

}  // namespace cfid::model
