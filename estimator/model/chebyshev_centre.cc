#include "estimator/model/chebyshev_centre.h"

#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "common/demand.h"

namespace cfid::model {

ChebyshevBall chebyshev_centre(const Eigen::MatrixXd& A, const Eigen::VectorXd& b) {
  // Primal: max t s.t. a_k . x + t <= b_k. Dual (standard form, n = d + 1 rows):
  //   min b . y  s.t.  sum_k y_k (a_k, 1) = (0, ..., 0, 1),  y >= 0.
  // Solved by a two-phase revised simplex with an explicit inverse (n <= 9); the primal optimum
  // is the simplex multiplier vector.
  const int d = static_cast<int>(A.cols());
  const int m = static_cast<int>(A.rows());
  const int n = d + 1;
  ChebyshevBall ball;
  ball.centre = Eigen::VectorXd::Zero(d);
  CFID_DEMAND(b.size() == m);
  if (m == 0) {
    ball.bounded = false;
    return ball;
  }
  auto column = [&](int k, Eigen::VectorXd& out) {
    if (k < m) {
      out.head(d) = A.row(k).transpose();
      out(d) = 1;
    } else {
      out.setZero();
      out(k - m) = 1;
    }
  };
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(n);
  rhs(d) = 1;
  std::vector<int> basis(n);
  std::vector<char> is_basic(static_cast<size_t>(m + n), 0);
  for (int i = 0; i < n; ++i) {
    basis[i] = m + i;
    is_basic[m + i] = 1;
  }
  Eigen::MatrixXd B(n, n), Binv(n, n);
  Eigen::VectorXd col(n), u(n), xb(n), pi(n), cb(n);
  const double b_scale = std::max(1.0, b.cwiseAbs().maxCoeff());

  auto run_phase = [&](int phase) -> bool {  // false: iteration cap
    const int cap = 50 * (m + n) + 1000;
    int stall = 0;
    double last_objective = std::numeric_limits<double>::infinity();
    for (int it = 0; it < cap; ++it) {
      for (int i = 0; i < n; ++i) {
        column(basis[i], col);
        B.col(i) = col;
      }
      Binv = B.partialPivLu().inverse();
      xb = Binv * rhs;
      for (int i = 0; i < n; ++i) {
        const int k = basis[i];
        cb(i) = phase == 1 ? (k >= m ? 1.0 : 0.0) : (k < m ? b(k) : 0.0);
      }
      const double objective = cb.dot(xb);
      stall = objective < last_objective - 1e-12 * b_scale ? 0 : stall + 1;
      last_objective = std::min(last_objective, objective);
      const bool bland = stall > 2 * n;
      pi = Binv.transpose() * cb;
      // Entering column: most negative reduced cost (Bland's smallest index when stalling).
      int enter = -1;
      double best = -1e-11 * (phase == 1 ? 1.0 : b_scale);
      const int candidates = phase == 1 ? m + n : m;  // artificials never re-enter in phase 2
      for (int k = 0; k < candidates; ++k) {
        if (is_basic[k]) continue;
        const double cost = phase == 1 ? (k >= m ? 1.0 : 0.0) : b(k);
        double reduced = cost;
        if (k < m) {
          reduced -= A.row(k).dot(pi.head(d)) + pi(d);
        } else {
          reduced -= pi(k - m);
        }
        if (reduced < best) {
          best = reduced;
          enter = k;
          if (bland) break;
        }
      }
      if (enter < 0) return true;
      column(enter, col);
      u = Binv * col;
      int leave = -1;
      double ratio = std::numeric_limits<double>::infinity();
      for (int i = 0; i < n; ++i) {
        if (u(i) <= 1e-12) continue;
        const double q = std::max(0.0, xb(i)) / u(i);
        if (q < ratio - 1e-15 || (q <= ratio + 1e-15 && leave >= 0 && basis[i] < basis[leave])) {
          ratio = q;
          leave = i;
        }
      }
      if (leave < 0) return true;  // unbounded dual: cannot happen (primal is feasible)
      is_basic[basis[leave]] = 0;
      basis[leave] = enter;
      is_basic[enter] = 1;
    }
    return false;
  };

  run_phase(1);
  for (int i = 0; i < n; ++i) {
    column(basis[i], col);
    B.col(i) = col;
  }
  Binv = B.partialPivLu().inverse();
  xb = Binv * rhs;
  double infeasibility = 0;
  for (int i = 0; i < n; ++i)
    if (basis[i] >= m) infeasibility += std::max(0.0, xb(i));
  if (infeasibility > 1e-9) {
    ball.bounded = false;  // dual infeasible: the primal is unbounded
    ball.radius = std::numeric_limits<double>::infinity();
    return ball;
  }
  // Drive remaining (zero-level) artificials out of the basis where a real column can replace them.
  for (int i = 0; i < n; ++i) {
    if (basis[i] < m) continue;
    for (int k = 0; k < m; ++k) {
      if (is_basic[k]) continue;
      column(k, col);
      u = Binv * col;
      if (std::fabs(u(i)) > 1e-9) {
        is_basic[basis[i]] = 0;
        basis[i] = k;
        is_basic[k] = 1;
        for (int c = 0; c < n; ++c) {
          column(basis[c], col);
          B.col(c) = col;
        }
        Binv = B.partialPivLu().inverse();
        break;
      }
    }
  }
  run_phase(2);
  for (int i = 0; i < n; ++i) {
    column(basis[i], col);
    B.col(i) = col;
    const int k = basis[i];
    cb(i) = k < m ? b(k) : 0.0;
  }
  Binv = B.partialPivLu().inverse();
  pi = Binv.transpose() * cb;
  ball.centre = pi.head(d);
  // Report the radius the centre actually achieves (robust against rounding in the LP).
  ball.radius = (b - A * ball.centre).minCoeff();
  return ball;
}

}  // namespace cfid::model
