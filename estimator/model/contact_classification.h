// Which principal contacts a pose of B makes with A (docs/formats.md, "Task files"):
// - touches are found between B's vertices / A's edges (faces) and A's vertices / B's edges
//   (faces), and in dim 3 between edges; a gap (or penetration) below the contact tolerance
//   counts;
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

#include <string>
#include <vector>

#include "estimator/model/body_geometry.h"
#include "estimator/model/task.h"

namespace cfid::model {

struct ContactPair {
  int b = -1;  // element id in B
  int a = -1;  // element id in A
  std::string name;
};

// The principal contacts of B at `pose` on A by the rules above, sorted by name.
std::vector<ContactPair> classify_contact_pairs(const BodyGeometry& a, const BodyGeometry& b, int task_dim,
                                                double tolerance, const Pose& pose);

}  // namespace cfid::model
