#include "estimator/filter/sampling_error.h"

#include <cmath>

#include "common/demand.h"

namespace cfid::filter {
namespace {

// E|X - n p| for X ~ Binomial(n, p) (de Moivre): 2 (1-p)^(n-f) p^(f+1) (f+1) C(n, f+1),
// f = floor(n p).
double binomial_mad(int n, double p) {
  if (!(p > 0) || !(p < 1)) return 0;
  const double f = std::floor(n * p);
  if (f + 1 > n) return 0;
  const double log_choose = std::lgamma(n + 1.0) - std::lgamma(f + 2.0) - std::lgamma(n - f);
  const double log_mad = std::log(2.0) + (n - f) * std::log1p(-p) + (f + 1) * std::log(p) +
                         std::log(f + 1) + log_choose;
  return std::exp(log_mad);
}

}  // namespace

double expected_sampling_tv(const Eigen::VectorXd& p, int n) {
  CFID_DEMAND(n > 0);
  const double total = p.sum();
  if (!(total > 0)) return 0;
  double sum = 0;
  for (Eigen::Index c = 0; c < p.size(); ++c) {
    CFID_DEMAND(p[c] >= 0);
    sum += binomial_mad(n, p[c] / total);
  }
  return 0.5 * sum / n;
}

}  // namespace cfid::filter
