// Polyhedral cones in facet form (H-representation), with qhull.
//
// A WrenchCone (model.h) is { G a : a >= 0 } for its generators G. compute_facets() adds the
// same cone as { w : F w <= 0, E w = 0 }: F's rows are outward unit facet normals lying in the
// generators' span, E's rows an orthonormal basis of the span's orthogonal complement.
//
// Method: reduce to the span with an SVD (rank r). A pointed cone (some direction a has
// a . g > 0 for every generator g; a from a small LP, the Chebyshev centre of the dual cone) is
// the cone over a polytope: the central projection of the normalised generators onto the
// hyperplane a . x = 1, whose (r - 1)-dimensional convex hull (qhull) has exactly the cone's
// facets and extreme rays. Otherwise (rank 2, or a lineality space) the hull of the origin and
// the normalised generators, whose facets through the origin are the cone's; that hull also
// triangulates the generators' spherical cap, which the projection never computes. Hull facets
// whose vertices span fewer than r - 1 dimensions (flat slivers that degenerate input, e.g.
// near-parallel generators, can leave) are no facets of the cone and are dropped. Special
// cases: no generators / all zero (the cone {0}: no facets, E = identity), rank 1 (a ray: one
// facet; a line: none), a cone equal to its whole span (the origin is interior to the hull: no
// facets), half-spaces and cones with a lineality space (the origin lies inside a hull facet:
// that facet is kept). qhull failures throw cfid::Error.
//
// Distances: cone_distance() is the exact Euclidean distance by non-negative least squares on
// the generators (Lawson-Hanson active set, nnls.h); facet_distance_bound() is a fast lower
// bound from the facet form, sqrt(|E w|^2 + max(0, max_i F_i w)^2), exact when one facet is
// violated and the foot of the perpendicular on that facet lies in the cone.
//
// Convex hulls of point sets and their intersections (the force-torque similarity) are in
// convex_hull.h.
#pragma once

#include <Eigen/Core>

#include "estimator/model/model.h"
#include "estimator/model/nnls.h"

namespace cfid::model {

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

// Exact Euclidean distance from w to the cone of the generators (0 inside).
double cone_distance(const WrenchCone& cone, const Eigen::VectorXd& w);
double cone_distance(const WrenchCone& cone, const Eigen::VectorXd& w, NnlsWorkspace& workspace);

}  // namespace cfid::model
