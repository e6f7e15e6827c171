#include "estimator/model/nnls.h"

#include <Eigen/QR>

#include <algorithm>

#include "common/demand.h"

namespace cfid::model {

NnlsResult nnls(const Eigen::MatrixXd& A, const Eigen::VectorXd& b, NnlsWorkspace& ws) {
  using Mat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6>;
  using Vec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 6, 1>;
  const int d = static_cast<int>(A.rows());
  const int m = static_cast<int>(A.cols());
  CFID_DEMAND(d <= 6 && b.size() == d);
  NnlsResult result;
  if (ws.gradient.size() < m) ws.gradient.resize(m);  // grows only
  ws.in_passive.assign(static_cast<size_t>(m), 0);
  ws.passive.clear();
  ws.passive.reserve(7);

  double col_scale = 0;
  for (int j = 0; j < m; ++j) col_scale = std::max(col_scale, A.col(j).norm());
  const double tol = 1e-12 * std::max(col_scale * b.norm(), 1e-300);

  Vec x(0);         // values of the passive columns, in ws.passive order
  Vec r = b;        // residual b - A x
  Mat ap(d, 0);
  const int max_outer = 3 * m + 10;
  for (int outer = 0; outer < max_outer; ++outer) {
    ++result.iterations;
    // Gradient of -0.5 |A x - b|^2 over the columns outside the passive set.
    int best = -1;
    double best_value = tol;
    for (int j = 0; j < m; ++j) {
      if (ws.in_passive[j]) continue;
      const double g = A.col(j).dot(r);
      ws.gradient(j) = g;
      if (g > best_value) {
        best_value = g;
        best = j;
      }
    }
    if (best < 0 || static_cast<int>(ws.passive.size()) >= d) {
      result.converged = true;
      break;
    }
    ws.passive.push_back(best);
    ws.in_passive[best] = 1;
    x.conservativeResize(static_cast<Eigen::Index>(ws.passive.size()));
    x(x.size() - 1) = 0;

    bool stalled = false;
    for (int inner = 0; inner < 3 * d + 3; ++inner) {
      const int p = static_cast<int>(ws.passive.size());
      ap.resize(d, p);
      for (int k = 0; k < p; ++k) ap.col(k) = A.col(ws.passive[k]);
      Eigen::ColPivHouseholderQR<Mat> qr(ap);
      const Vec z = qr.solve(b);
      if (z.minCoeff() > 0) {
        x = z;
        break;
      }
      // Step back to the boundary of the feasible set and drop the columns that hit zero.
      double alpha = 1;
      for (int k = 0; k < p; ++k)
        if (z(k) <= 0) alpha = std::min(alpha, x(k) / (x(k) - z(k)));
      x = x + alpha * (z - x);
      int write = 0;
      bool dropped_new = false;
      for (int k = 0; k < p; ++k) {
        if (x(k) > 1e-15 * std::max(1.0, x.cwiseAbs().maxCoeff())) {
          ws.passive[write] = ws.passive[k];
          x(write) = x(k);
          ++write;
        } else {
          ws.in_passive[ws.passive[k]] = 0;
          if (ws.passive[k] == best) dropped_new = true;
        }
      }
      ws.passive.resize(write);
      x.conservativeResize(write);
      if (dropped_new && write == p - 1 && alpha == 0) {  // no progress possible: rounding
        stalled = true;
        break;
      }
    }
    r = b;
    for (size_t k = 0; k < ws.passive.size(); ++k) r -= x(k) * A.col(ws.passive[k]);
    if (stalled) {
      result.converged = true;
      break;
    }
  }
  result.residual = r.norm();
  result.active_count = static_cast<int>(ws.passive.size());
  for (int k = 0; k < result.active_count; ++k) {
    result.active_index[k] = ws.passive[k];
    result.active_value[k] = x(k);
  }
  return result;
}

}  // namespace cfid::model
