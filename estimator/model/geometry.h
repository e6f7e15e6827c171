// Geometry of a task: the elements of A and B with their names (task-format.md), convex /
// concave classification, FCL objects for collision and distance, and the classification of
// a pose into principal contacts.
//
// Naming rules implemented by TaskGeometry::classify (task-format.md, "Which name a touch gets"):
// - touches are found between B's vertices / A's edges (faces) and A's vertices / B's edges
//   (faces), and in dim 3 between edges; a gap (or penetration) below contact_tolerance counts;
// - a touch whose point lies within the tolerance of a convex sub-element (a face's convex
//   edge or vertex, an edge's convex end) is a touch of that sub-element: B's vertex on A's
//   convex edge is a vertex/edge touch, not a principal contact in dim 3;
// - a pair of higher elements holds when enough distinct touching points lie on both:
//   edge/edge (dim 2), edge/face, face/edge, parallel edge/edge (dim 3): two points farther
//   apart than twice the tolerance; face/face: three points not within that of one line;
// - a holding pair explains (replaces) every pair of its sub-elements;
// - vertex/vertex is never principal, and neither are A's concave (non-convex) vertices and
//   edges; a B vertex in A's concave corner touches each of the corner's edges (faces).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "estimator/model/task.h"

namespace cfid::model {

struct Element {
  int dim = 0;                         // 0 vertex, 1 edge, 2 face (dim-3 tasks only)
  std::string name;                    // "v3", "e2" (dim 2), "e1_5" (dim 3), "f0"
  std::vector<int> vertices;           // {i}; {i, j} (dim 2: i -> i+1; dim 3: i < j); face loop
  bool convex = true;                  // faces always; A's non-convex elements are never named
  bool flat = false;                   // dim-3 edge between two coplanar faces (a seam)
  std::vector<int> sub;                // element ids of the proper sub-elements
  std::vector<int> super;              // element ids of the elements this one lies on
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();     // outward: faces; dim-2 edges (in plane)
  double offset = 0;                   // normal . x on the face (edge) plane
  Eigen::Vector3d direction = Eigen::Vector3d::Zero();  // edges: unit, vertices[0] -> vertices[1]
  double length = 0;                   // edges
  Eigen::Vector3d u = Eigen::Vector3d::Zero(), v = Eigen::Vector3d::Zero();  // faces: plane basis
  std::vector<Eigen::Vector2d> loop2d;  // faces: loop in (u, v) coordinates
  std::vector<int> loop_edges;          // faces: element id of loop edge k (loop[k] -> loop[k+1])
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  // bounding sphere
  double radius = 0;
};

// One body's elements in its own frame (A: world; B: B's frame). dim-2 bodies lie in z = 0.
class BodyGeometry {
 public:
  BodyGeometry() = default;
  BodyGeometry(const Body& body, int dim);

  int dim = 2;
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Element> elements;
  std::vector<int> vertex_ids, edge_ids, face_ids;  // element ids by kind, in name order
  std::vector<std::array<int, 3>> triangles;       // surface triangulation (dim 2: none)
  double size = 0;                                  // bounding-box diagonal
  Eigen::Vector3d box_lo = Eigen::Vector3d::Zero(), box_hi = Eigen::Vector3d::Zero();

  int find(const std::string& name) const;  // element id, -1 when none
  const Element& element(int id) const { return elements.at(id); }
  // Is `sub_id` the element itself or one of its sub-elements?
  bool in_closure(int sub_id, int id) const;
  // Closest point of element `id` to p (body frame), and the distance.
  Eigen::Vector3d closest_point(int id, const Eigen::Vector3d& p) const;
  // Is p inside the body (dim 2: polygon, dim 3: solid; body frame)?
  bool contains(const Eigen::Vector3d& p) const;
  // Named elements: all of B's; for A the convex ones (faces always).
  bool named(int id) const { return elements[id].convex || elements[id].dim == top_dim(); }
  int top_dim() const { return dim == 2 ? 1 : 2; }
};

// R and t of a pose (task.h conventions); dim 2 rotates about z.
Eigen::Isometry3d pose_transform(const Pose& pose, int dim);
Pose make_pose(const Eigen::Isometry3d& transform, int dim);
Pose make_pose_2d(double x, double y, double theta);
// R = Rz(yaw) Ry(pitch) Rx(roll) and back (pitch in [-pi/2, pi/2]).
Eigen::Matrix3d rotation_from_rpy(double roll, double pitch, double yaw);
Eigen::Vector3d rpy_from_rotation(const Eigen::Matrix3d& rotation);

// "B.<x>/A.<y>"; splitting returns false when the text is not of that form.
std::string contact_name(const std::string& b_element, const std::string& a_element);
bool split_contact(const std::string& contact, std::string& b_element, std::string& a_element);
// Canonical CF name: contacts sorted by byte order, joined by " + " ("none" when empty).
std::string cf_name(std::vector<std::string> contacts);
std::vector<std::string> split_cf_name(const std::string& name);
// Is (dim of B element, dim of A element) a principal-contact kind in a task of this dim?
bool principal_kind(int task_dim, int b_dim, int a_dim);

struct ContactPair {
  int b = -1;  // element id in B
  int a = -1;  // element id in A
  std::string name;
};

class TaskGeometry {
 public:
  explicit TaskGeometry(const Task& task);
  ~TaskGeometry();
  TaskGeometry(const TaskGeometry&) = delete;
  TaskGeometry& operator=(const TaskGeometry&) = delete;

  const Task& task() const { return task_; }
  const BodyGeometry& a() const { return a_; }
  const BodyGeometry& b() const { return b_; }
  double tolerance() const { return task_.contact_tolerance; }

  // Principal contacts of B at `pose`, sorted by name.
  std::vector<ContactPair> classify_pairs(const Pose& pose) const;
  std::vector<std::string> classify(const Pose& pose) const;
  // Penetration deeper than the contact tolerance (FCL collision of B eroded by the
  // tolerance with A, plus containment).
  bool penetrates(const Pose& pose) const;
  // Gap between A and B (FCL); 0 when they touch or overlap.
  double distance(const Pose& pose) const;
  // Within pose_limits (dim 3: angles by R = Rz(yaw) Ry(pitch) Rx(roll))?
  bool in_limits(const Pose& pose) const;
  // A contact name's element ids; false when it names no element pair of a principal kind
  // with a named A element.
  bool resolve_contact(const std::string& contact, ContactPair& out) const;

 private:
  struct Fcl;
  Task task_;
  BodyGeometry a_, b_;
  std::vector<Eigen::Vector3d> b_eroded_;  // B's vertices moved inward by the tolerance
  std::unique_ptr<Fcl> fcl_;
};

// Conveniences that build a TaskGeometry per call (FCL trees included): for a few poses.
// Use TaskGeometry directly in loops.
std::vector<std::string> classify_contacts(const Task& task, const Pose& pose);
bool penetrates(const Task& task, const Pose& pose);

}  // namespace cfid::model
