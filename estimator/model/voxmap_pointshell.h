// Contact points by voxmap-pointshell (paper section IV, after Sagardia et al.): A as a voxel
// map (an octomap::OcTree), B as a point shell (surface points at about voxel spacing with
// inward normals, each tagged with the element of B it lies on).
//
// Voxel map. Built from A's exact geometry: the voxels that A's surface passes through and
// the two layers beneath it, within the region B can reach (pose_limits grown by B's size);
// a contact never goes deeper than the tolerance, so the interior is left out (a full
// interior at 1 mm would be millions of voxels). A task's `octomap: scene.bt` is loaded
// instead when given (its occupied voxels are used as they are).
//
// Contacts at a pose. A shell point touches when its voxel, or a voxel within the contact
// tolerance of it along an axis, is occupied. The touching points are grouped by principal
// contact (B's element tag in the closure of the contact's B element, and within a voxel
// plus tolerance of the contact's A element), and each group is reduced to its extreme points:
// the vertex; the two ends of an edge segment; the corners of a face patch's convex hull
// (collinear corners dropped); the centre of a point-like touch (A's vertex, crossing edges).
// The normal comes from the higher-dimensional side: A's face (dim 2: edge) normal, B's
// inward face normal, their average when both are faces, the common perpendicular for
// crossing edges. A group that no voxel caught (a coarse .bt map) falls back to B's shell
// point nearest to the A element, so every principal contact has at least one point.
#pragma once

#include <Eigen/Core>

#include <memory>
#include <string>
#include <vector>

#include "estimator/model/task_geometry.h"
#include "estimator/model/model.h"
#include "estimator/model/task.h"

namespace octomap {
class OcTree;
}

namespace cfid::model {

// B's bounding-box diagonal / 40, at least 0.5 mm.
double default_voxel_size(const Task& task);

struct ShellPoint {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();   // B's frame
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();  // inward, unit
  int element = -1;                                  // element id in TaskGeometry::b()
};

class VoxmapPointshell {
 public:
  // voxel_size 0: task.voxel_size, or default_voxel_size(task) when that is 0 too. With a
  // task `octomap:` file the map's own resolution is used. Throws InputError for an
  // unreadable .bt file.
  VoxmapPointshell(const Task& task, double voxel_size = 0);
  ~VoxmapPointshell();
  VoxmapPointshell(const VoxmapPointshell&) = delete;
  VoxmapPointshell& operator=(const VoxmapPointshell&) = delete;

  // Contact points of B at `pose` in B's frame, each tagged with the index of the principal
  // contact (in `principal_contacts`, sorted names) it belongs to. Normal: unit, the direction
  // of A's normal force on B, in B's frame. Throws InputError for a name that is no principal
  // contact of the task.
  std::vector<ContactPoint> contacts(const Pose& pose, const std::vector<std::string>& principal_contacts) const;

  const octomap::OcTree& voxel_map() const;
  double voxel_size() const { return voxel_; }
  size_t shell_points() const { return shell_.size(); }
  const std::vector<ShellPoint>& shell() const { return shell_; }
  const TaskGeometry& geometry() const { return *geometry_; }
  // Is the world point in an occupied voxel (inflated by the tolerance along the axes)?
  bool occupied(const Eigen::Vector3d& world_point) const;

 private:
  void build_map();
  std::unique_ptr<TaskGeometry> geometry_;
  std::unique_ptr<octomap::OcTree> tree_;
  double voxel_ = 0;
  std::vector<ShellPoint> shell_;
  std::vector<std::vector<int>> shell_of_element_;  // element id -> shell points on it
};

}  // namespace cfid::model
