// The Monte Carlo floor: the mean total variation between a distribution and the empirical
// distribution of n independent draws from it. A sound particle filter of n particles lands
// near it (systematic sampling can go a little below, resampling noise and weight spread
// add), one with a wrong kernel or likelihood does not, so this is the yardstick for the
// particle filter against the exact filter (tests/estimator/filter/test_bundled_models.cc,
// benchmarks/bench_pf_vs_exact.cc): spread over k CFs of similar belief it is about
// 0.4 sqrt(k / n), 0.018 for k = 40 at n = 20,000.
#pragma once

#include <Eigen/Core>

namespace cfid::filter {

// E[ 0.5 sum_c |X_c / n - p_c| ] for X ~ Multinomial(n, p), p a probability vector (entries
// >= 0; normalised here). Each X_c is Binomial(n, p_c), whose mean absolute deviation has de
// Moivre's closed form, evaluated in logs (exact for any n, no normal approximation).
double expected_sampling_tv(const Eigen::VectorXd& p, int n);

}  // namespace cfid::filter
