// Convex hulls of point sets: in the plane by Andrew's monotone chain; in 2 to 8 dimensions
// (facets, volume, a triangulation for uniform sampling) with qhull, and the volume of the intersection of two hulls (the Chebyshev centre by a small
// simplex LP, chebyshev_centre.h, then the halfspace intersection by duality through qhull).
// They serve the force-torque similarity (similarity.h).
#pragma once

#include <Eigen/Core>

#include <vector>

namespace cfid::model {

// Twice the signed area of the triangle (o, u, v): positive when o -> u -> v turns
// counter-clockwise.
double cross_2d(const Eigen::Vector2d& o, const Eigen::Vector2d& u, const Eigen::Vector2d& v);

// The convex hull of points in the plane (Andrew's monotone chain): counter-clockwise,
// collinear points dropped, the first point not repeated. Sorted by (x, y) first, a point
// closer than `merge_below` to the last point kept before it is merged into that one (0: none
// is). Fewer than three points (after merging) come back sorted, as they are.
std::vector<Eigen::Vector2d> convex_hull_2d(std::vector<Eigen::Vector2d> points, double merge_below = 0);

struct ConvexHull {
  int dim = 0;                    // ambient dimension
  bool full_dimensional = false;  // false: the points lie in a lower-dimensional affine set
                                  // (volume 0, no facets)
  Eigen::MatrixXd normals;        // k x dim, outward unit normals
  Eigen::VectorXd offsets;        // inside iff normals * x <= offsets
  Eigen::MatrixXd vertices;       // dim x v
  double volume = 0;
  // A triangulation for uniform sampling: simplex s is (interior, vertices[simplices(.., s)]).
  Eigen::VectorXd interior;       // centroid of the vertices
  Eigen::MatrixXi simplices;      // dim x s, columns of `vertices`
  Eigen::VectorXd simplex_volumes;
  int facet_count() const { return static_cast<int>(normals.rows()); }
};

// Convex hull of the columns of `points` (dim x n, dim 2..8). Throws cfid::Error on qhull errors.
ConvexHull convex_hull(const Eigen::MatrixXd& points);

// normals * x <= offsets + tol * max(1, |offsets|_inf).
bool hull_contains(const ConvexHull& hull, const Eigen::VectorXd& x, double tol = 1e-9);

// n points uniformly distributed in a full-dimensional hull (dim x n), deterministic for a seed.
Eigen::MatrixXd sample_hull(const ConvexHull& hull, int n, unsigned long long seed);

// Volume of the intersection of two full-dimensional hulls of the same dim. Intersections thinner
// than `min_depth` (the Chebyshev radius, in the hulls' units) count as empty.
double intersection_volume(const ConvexHull& a, const ConvexHull& b, double min_depth = 1e-9);

}  // namespace cfid::model
