#include "estimator/model/chebyshev_centre.h"

#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "common/demand.h"

namespace cfid::model {

namespace {

// The Chebyshev centre's LP in dual standard form, n = d + 1 rows:
//   min b . y  s.t.  sum_k y_k (a_k, 1) = (0, ..., 0, 1),  y >= 0,
// by a two-phase revised simplex with an explicit basis inverse (n <= 9). Columns 0..m-1 are
// the constraints' (a_k, 1), columns m..m+n-1 the artificials (unit vectors).
class DualSimplex {
 public:
  DualSimplex(const Eigen::MatrixXd& A, const Eigen::VectorXd& b)
      : A_(A),
        b_(b),
        d_(static_cast<int>(A.cols())),
        m_(static_cast<int>(A.rows())),
        n_(d_ + 1),
        basis_(n_),
        is_basic_(static_cast<size_t>(m_ + n_), 0),
        B_(n_, n_),
        Binv_(n_, n_),
        col_(n_),
        u_(n_),
        xb_(n_),
        pi_(n_),
        cb_(n_),
        rhs_(Eigen::VectorXd::Zero(n_)),
        b_scale_(std::max(1.0, b.cwiseAbs().maxCoeff())) {
    rhs_(d_) = 1;
    for (int i = 0; i < n_; ++i) {
      basis_[i] = m_ + i;
      is_basic_[m_ + i] = 1;
    }
  }

  // Pivots until no column improves phase 1 (the artificials' sum) or phase 2 (b . y); false
  // at the iteration cap.
  bool run_phase(int phase) {
    const int cap = 50 * (m_ + n_) + 1000;
    int stall = 0;
    double last_objective = std::numeric_limits<double>::infinity();
    for (int it = 0; it < cap; ++it) {
      refactor();
      xb_ = Binv_ * rhs_;
      for (int i = 0; i < n_; ++i) {
        const int k = basis_[i];
        cb_(i) = phase == 1 ? (k >= m_ ? 1.0 : 0.0) : (k < m_ ? b_(k) : 0.0);
      }
      const double objective = cb_.dot(xb_);
      stall = objective < last_objective - 1e-12 * b_scale_ ? 0 : stall + 1;
      last_objective = std::min(last_objective, objective);
      pi_ = Binv_.transpose() * cb_;
      const int enter = entering_column(phase, stall > 2 * n_);
      if (enter < 0) return true;
      column(enter, col_);
      u_ = Binv_ * col_;
      const int leave = leaving_row();
      if (leave < 0) return true;  // unbounded dual: cannot happen (primal is feasible)
      is_basic_[basis_[leave]] = 0;
      basis_[leave] = enter;
      is_basic_[enter] = 1;
    }
    return false;
  }

  // The artificials' remaining level after phase 1 (> 0: the dual is infeasible).
  double infeasibility() {
    refactor();
    xb_ = Binv_ * rhs_;
    double out = 0;
    for (int i = 0; i < n_; ++i)
      if (basis_[i] >= m_) out += std::max(0.0, xb_(i));
    return out;
  }

  // Drives remaining (zero-level) artificials out of the basis where a real column can replace
  // them.
  void drive_out_artificials() {
    for (int i = 0; i < n_; ++i) {
      if (basis_[i] < m_) continue;
      for (int k = 0; k < m_; ++k) {
        if (is_basic_[k]) continue;
        column(k, col_);
        u_ = Binv_ * col_;
        if (std::fabs(u_(i)) > 1e-9) {
          is_basic_[basis_[i]] = 0;
          basis_[i] = k;
          is_basic_[k] = 1;
          refactor();
          break;
        }
      }
    }
  }

  // The simplex multipliers of the final basis: the primal optimum (x, t).
  Eigen::VectorXd multipliers() {
    refactor();
    for (int i = 0; i < n_; ++i) {
      const int k = basis_[i];
      cb_(i) = k < m_ ? b_(k) : 0.0;
    }
    pi_ = Binv_.transpose() * cb_;
    return pi_;
  }

 private:
  void column(int k, Eigen::VectorXd& out) const {
    if (k < m_) {
      out.head(d_) = A_.row(k).transpose();
      out(d_) = 1;
    } else {
      out.setZero();
      out(k - m_) = 1;
    }
  }

  // B from the basis' columns, and its inverse.
  void refactor() {
    for (int i = 0; i < n_; ++i) {
      column(basis_[i], col_);
      B_.col(i) = col_;
    }
    Binv_ = B_.partialPivLu().inverse();
  }

  // Entering column: the most negative reduced cost (Bland's smallest index when stalling);
  // -1 when none improves.
  int entering_column(int phase, bool bland) const {
    int enter = -1;
    double best = -1e-11 * (phase == 1 ? 1.0 : b_scale_);
    const int candidates = phase == 1 ? m_ + n_ : m_;  // artificials never re-enter in phase 2
    for (int k = 0; k < candidates; ++k) {
      if (is_basic_[k]) continue;
      const double cost = phase == 1 ? (k >= m_ ? 1.0 : 0.0) : b_(k);
      double reduced = cost;
      if (k < m_) {
        reduced -= A_.row(k).dot(pi_.head(d_)) + pi_(d_);
      } else {
        reduced -= pi_(k - m_);
      }
      if (reduced < best) {
        best = reduced;
        enter = k;
        if (bland) break;
      }
    }
    return enter;
  }

  // Leaving row by the ratio test on u = B^-1 column (ties to the smallest basic index); -1
  // when the column is unbounded.
  int leaving_row() const {
    int leave = -1;
    double ratio = std::numeric_limits<double>::infinity();
    for (int i = 0; i < n_; ++i) {
      if (u_(i) <= 1e-12) continue;
      const double q = std::max(0.0, xb_(i)) / u_(i);
      if (q < ratio - 1e-15 || (q <= ratio + 1e-15 && leave >= 0 && basis_[i] < basis_[leave])) {
        ratio = q;
        leave = i;
      }
    }
    return leave;
  }

  const Eigen::MatrixXd& A_;
  const Eigen::VectorXd& b_;
  const int d_, m_, n_;
  std::vector<int> basis_;
  std::vector<char> is_basic_;
  Eigen::MatrixXd B_, Binv_;
  Eigen::VectorXd col_, u_, xb_, pi_, cb_, rhs_;
  const double b_scale_;
};

}  // namespace

ChebyshevBall chebyshev_centre(const Eigen::MatrixXd& A, const Eigen::VectorXd& b) {
  // Primal: max t s.t. a_k . x + t <= b_k; its optimum is the dual's simplex multiplier vector.
  const int d = static_cast<int>(A.cols());
  const int m = static_cast<int>(A.rows());
  ChebyshevBall ball;
  ball.centre = Eigen::VectorXd::Zero(d);
  CFID_DEMAND(b.size() == m);
  if (m == 0) {
    ball.bounded = false;
    return ball;
  }
  DualSimplex lp(A, b);
  lp.run_phase(1);
  if (lp.infeasibility() > 1e-9) {
    ball.bounded = false;  // dual infeasible: the primal is unbounded
    ball.radius = std::numeric_limits<double>::infinity();
    return ball;
  }
  lp.drive_out_artificials();
  lp.run_phase(2);
  ball.centre = lp.multipliers().head(d);
  // Report the radius the centre actually achieves (robust against rounding in the LP).
  ball.radius = (b - A * ball.centre).minCoeff();
  return ball;
}

}  // namespace cfid::model
