// One body of a task as named elements (docs/formats.md, "Task files"): vertices, edges and
// (dim 3) faces with their names, sub- and super-elements, planes and convexity.
#pragma once

#include <Eigen/Core>

#include <array>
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
  // Closest point of element `id` to p (body frame).
  Eigen::Vector3d closest_point(int id, const Eigen::Vector3d& p) const;
  // Is p inside the body (dim 2: polygon, dim 3: solid; body frame)?
  bool contains(const Eigen::Vector3d& p) const;
  // Named elements: all of B's; for A the convex ones (faces always).
  bool named(int id) const { return elements[id].convex || elements[id].dim == top_dim(); }
  int top_dim() const { return dim == 2 ? 1 : 2; }
};

}  // namespace cfid::model
