// Non-negative least squares (Lawson & Hanson 1974) for small systems: the exact distance from
// a wrench to a generator cone (cone_facets.h cone_distance).
#pragma once

#include <Eigen/Core>

#include <vector>

namespace cfid::model {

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

}  // namespace cfid::model
