// Polyhedral cones and polytopes in facet form (H-representation), with qhull.
//
// A WrenchCone (model.h) is { G a : a >= 0 } for its generators G. compute_facets() adds the
// same cone as { w : F w <= 0, E w = 0 }: F's rows are outward unit facet normals lying in the
// generators' span, E's rows an orthonormal basis of the span's orthogonal complement.
//
// Method: reduce to the span with an SVD (rank r), take the convex hull (qhull) of the origin
// and the normalised reduced generators, and keep the hull facets through the origin; those are
// exactly the cone's facets. Special cases: no generators / all zero (the cone {0}: no facets,
// E = identity), rank 1 (a ray: one facet; a line: none), a cone equal to its whole span (the
// origin is interior to the hull: no facets), half-spaces and cones with a lineality space (the
// origin lies inside a hull facet: that facet is kept). qhull failures throw cfid::Error.
//
// Distances: cone_distance() is the exact Euclidean distance by non-negative least squares on
// the generators (Lawson-Hanson active set); facet_distance_bound() is a fast lower bound from
// the facet form, sqrt(|E w|^2 + max(0, max_i F_i w)^2), exact when one facet is violated and
// the foot of the perpendicular on that facet lies in the cone.
//
// Convex hulls of point sets (volumes, facets) and intersections of two hulls (Chebyshev centre
// by a small simplex LP, then the halfspace intersection by duality through qhull) serve the
// force-torque similarity (similarity.h).
#pragma once

#include <Eigen/Core>

#include <vector>

#include "estimator/model/model.h"

namespace cfid::model {

// ----- cones --------------------------------------------------------------------------------

// Fills cone.facets, cone.facet_support and cone.complement from cone.generators (exact: the
// facet cone equals the generator cone up to rounding). Throws cfid::Error if qhull fails.
// Each facet is stored as the hyperplane through r - 1 linearly independent generators on it
// (r the rank; of a merged qhull facet the best-conditioned r - 1 of its vertices), so that
// facets_from_support() recomputes it exactly from the generators.
void compute_facets(WrenchCone& cone);

// Facet rows (k x d) from supports ((r - 1) x k column indices of `source`): row f is the unit
// vector orthogonal to complement's rows and to the normalised source columns support(., f),
// signed so that the source's columns lie on its non-positive side. Deterministic: the same
// inputs give the same bits (model files rely on it).
Eigen::MatrixXd facets_from_support(const Eigen::MatrixXd& source, const Eigen::MatrixXd& complement,
                                    const Eigen::MatrixXi& support);

// Fills cone.facets from `outer_generators` (same row count), whose cone must contain the cone
// of cone.generators and have the same span (e.g. a coarser circumscribed linearisation of the
// same friction cones), cone.facet_support (columns of outer_generators), and cone.complement
// from cone.generators' span. The facet form then
// describes a cone that contains the generator cone: membership is conservative (never rejects a
// true wrench), with fewer facets. Throws cfid::Error if qhull fails.
void compute_facets_from(WrenchCone& cone, const Eigen::MatrixXd& outer_generators);

// Columns of `generators` that are extreme for their conic hull (a subset whose conic hull is the
// same cone; duplicates and interior generators dropped). Zero columns are dropped. Hulls of many
// generators in 4 or more dimensions are slow and huge (a 6-D face contact with 60 cone sides has
// ~10^4 facets), so above `max_hull_generators` columns of rank >= 4 only exact duplicates are
// dropped. Falls back to that too when the hull cannot be computed.
Eigen::MatrixXd extreme_generators(const Eigen::MatrixXd& generators,
                                   int max_hull_generators = 400);

// Facet-form membership: F w <= tol * |w| and |E w| <= tol * |w|.
bool facets_contain(const WrenchCone& cone, const Eigen::VectorXd& w, double tol = 1e-9);

// Lower bound of the distance from w to the facet-form cone: sqrt(|E w|^2 + max(0, max F w)^2).
// Allocation-free; w.size() must equal the cone's dim.
double facet_distance_bound(const WrenchCone& cone, const Eigen::VectorXd& w);

// ----- non-negative least squares -----------------------------------------------------------

// Working memory for nnls()/cone_distance(); reused across calls it makes them allocation-free
// once it has grown to the largest generator count seen.
struct NnlsWorkspace {
  Eigen::VectorXd gradient;     // A^T (b - A x), one entry per column
  std::vector<int> passive;     // columns in the passive (free) set, at most rows(A)
  std::vector<char> in_passive;
};

struct NnlsResult {
  double residual = 0;          // |A x - b|
  int iterations = 0;
  bool converged = false;       // false: iteration cap reached (the residual is still an upper bound)
  // Non-zero coefficients: column indices and values (at most rows(A) of them).
  int active_count = 0;
  int active_index[6] = {0, 0, 0, 0, 0, 0};
  double active_value[6] = {0, 0, 0, 0, 0, 0};
};

// min |A x - b| subject to x >= 0 (Lawson & Hanson 1974), for A with at most 6 rows.
NnlsResult nnls(const Eigen::MatrixXd& A, const Eigen::VectorXd& b, NnlsWorkspace& workspace);

// Exact Euclidean distance from w to the cone of the generators (0 inside).
double cone_distance(const WrenchCone& cone, const Eigen::VectorXd& w);
double cone_distance(const WrenchCone& cone, const Eigen::VectorXd& w, NnlsWorkspace& workspace);

// ----- convex hulls of points ---------------------------------------------------------------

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

// Largest ball inside { x : A x <= b } (rows of A unit length), by a dense simplex LP on the
// dual. radius < 0: the set is empty (radius is then minus the largest violation of the best
// point); bounded == false: the LP is unbounded (the set contains a ray).
struct ChebyshevBall {
  Eigen::VectorXd centre;
  double radius = 0;
  bool bounded = true;
};
ChebyshevBall chebyshev_centre(const Eigen::MatrixXd& A, const Eigen::VectorXd& b);

// normals * x <= offsets + tol * max(1, |offsets|_inf).
bool hull_contains(const ConvexHull& hull, const Eigen::VectorXd& x, double tol = 1e-9);

// n points uniformly distributed in a full-dimensional hull (dim x n), deterministic for a seed.
Eigen::MatrixXd sample_hull(const ConvexHull& hull, int n, unsigned long long seed);

// Volume of the intersection of two full-dimensional hulls of the same dim. Intersections thinner
// than `min_depth` (the Chebyshev radius, in the hulls' units) count as empty.
double intersection_volume(const ConvexHull& a, const ConvexHull& b, double min_depth = 1e-9);

}  // namespace cfid::model
