// The Chebyshev centre of a polyhedron (the centre of its largest inscribed ball), by a dense
// two-phase simplex LP; convex_hull.h intersection_volume() starts from it.
#pragma once

#include <Eigen/Core>

namespace cfid::model {

// Largest ball inside { x : A x <= b } (rows of A unit length), by a dense simplex LP on the
// dual. radius < 0: the set is empty (radius is then minus the largest violation of the best
// point); bounded == false: the LP is unbounded (the set contains a ray).
struct ChebyshevBall {
  Eigen::VectorXd centre;
  double radius = 0;
  bool bounded = true;
};
ChebyshevBall chebyshev_centre(const Eigen::MatrixXd& A, const Eigen::VectorXd& b);

}  // namespace cfid::model
