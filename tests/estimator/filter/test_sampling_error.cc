// expected_sampling_tv against brute force: many multinomial draws, their mean TV.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>
#include <vector>

#include "estimator/filter/sampling_error.h"

using cfid::filter::expected_sampling_tv;

namespace {

double monte_carlo_tv(const Eigen::VectorXd& p, int n, int trials, std::mt19937_64& rng) {
  std::discrete_distribution<int> draw(p.data(), p.data() + p.size());
  double sum = 0;
  std::vector<int> count(p.size());
  for (int t = 0; t < trials; ++t) {
    std::fill(count.begin(), count.end(), 0);
    for (int i = 0; i < n; ++i) ++count[draw(rng)];
    double tv = 0;
    for (Eigen::Index c = 0; c < p.size(); ++c) tv += std::abs(double(count[c]) / n - p[c]);
    sum += 0.5 * tv;
  }
  return sum / trials;
}

}  // namespace

TEST_CASE("expected_sampling_tv matches multinomial draws") {
  std::mt19937_64 rng(7);
  struct Case {
    Eigen::VectorXd p;
    int n;
  };
  std::vector<Case> cases;
  cases.push_back({Eigen::VectorXd::Constant(40, 1.0 / 40), 2000});
  Eigen::VectorXd skewed(6);
  skewed << 0.9, 0.05, 0.03, 0.015, 0.004, 0.001;  // tiny entries: n p < 1 for some
  cases.push_back({skewed, 300});
  cases.push_back({skewed, 5});
  Eigen::VectorXd two(2);
  two << 0.5, 0.5;
  cases.push_back({two, 1});  // one draw: TV is always 0.5
  for (const auto& c : cases) {
    const double expected = expected_sampling_tv(c.p, c.n);
    const double measured = monte_carlo_tv(c.p, c.n, 4000, rng);
    INFO("n " << c.n << ": closed form " << expected << ", Monte Carlo " << measured);
    CHECK(expected == Approx(measured).epsilon(0.03));
  }
  CHECK(expected_sampling_tv(two, 1) == Approx(0.5));
  // The textbook scaling for k equal classes: about sqrt(2 / pi) / 2 * sqrt(k / n).
  const double k = 40, n = 20000;
  CHECK(expected_sampling_tv(Eigen::VectorXd::Constant(40, 1 / k), 20000) ==
        Approx(0.5 * std::sqrt(2 / M_PI) * std::sqrt(k * (1 - 1 / k) / n)).epsilon(0.02));
  // A point mass has no sampling error; unnormalised input is normalised.
  Eigen::VectorXd point = Eigen::VectorXd::Zero(5);
  point[2] = 3;
  CHECK(expected_sampling_tv(point, 100) == 0);
  CHECK(expected_sampling_tv(2 * skewed, 300) == Approx(expected_sampling_tv(skewed, 300)));
}
