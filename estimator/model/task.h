// Task files (`cfid-task/1`, docs/formats.md "Task files"): geometry of A and B, contact
// physics, and the region of poses a demonstration may visit.
#pragma once

#include <Eigen/Core>

#include <string>
#include <vector>

namespace cfid::model {

struct Range {
  double lo = 0;
  double hi = 0;
};

struct Polyhedron {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::vector<int>> faces;  // planar loops, counter-clockwise seen from outside
};

struct Body {
  std::string name;
  std::vector<Eigen::Vector2d> polygon;  // dim 2: simple, counter-clockwise
  Polyhedron polyhedron;                 // dim 3: given, or merged from `mesh:`
  std::string mesh_path;                 // dim 3, `mesh:` resolved against the task file ("" if none)
  std::string octomap_path;              // dim 3, A only: `octomap:` resolved ("" if none)
};

// B's pose in A's frame. dim 2: [x, y, theta, 0, 0, 0, 0]; dim 3: [x, y, z, qw, qx, qy, qz].
using Pose = Eigen::Matrix<double, 7, 1>;

struct Task {
  std::string path;   // the file it came from ("" when parsed from a string)
  std::string name;
  int dim = 2;
  Body a;             // `static`: A, the world frame is A's frame
  Body b;             // `moving`: B, its frame origin is its centre of mass
  double friction = 0;                                        // mu
  int cone_sides = 60;                                        // n_fc (dim 3)
  Eigen::Vector3d contact_uncertainty = Eigen::Vector3d::Zero();  // eta
  double contact_tolerance = 0;
  double force_threshold = 1.0;
  // pose_limits: dim 2 uses x, y, theta; dim 3 x, y, z, roll, pitch, yaw.
  Range x, y, z, theta, roll, pitch, yaw;
  std::string goal;   // canonical CF name, "" when not given
  // cfid extension (optional key `voxel_size`): edge of A's voxels in m; 0 picks a default
  // from the geometry's scale (see default_voxel_size()).
  double voxel_size = 0;
};

// Throws cfid::InputError naming the file, the key or line, and what is wrong.
Task load_task(const std::string& path);
// `path` is used in messages and to resolve mesh/octomap files relative to it.
Task parse_task(const std::string& yaml_text, const std::string& path);

// Radius of B about its origin (its farthest vertex; 1 when B has none): weighs rotation
// against translation in pose distances.
double body_radius(const Task& task);
// Distance between two poses of B: hypot(|translation difference|, radius * rotation angle).
double pose_distance(const Task& task, double radius, const Pose& a, const Pose& b);

// Wrench dimension of a task: 3 (fx, fy, tz) in dim 2, 6 in dim 3.
inline int wrench_dim(const Task& task) { return task.dim == 2 ? 3 : 6; }

}  // namespace cfid::model
