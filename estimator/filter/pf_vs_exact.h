// The particle filter against the exact filter on one wrench sequence: both run side by side
// with the same model and params, and every in-contact sample adds the total variation
// between their CF marginals and the Monte Carlo floor of the particle count
// (sampling_error.h). One loop for the CI test (tests/estimator/filter/test_bundled_models.cc)
// and the benchmark command (benchmarks/bench_pf_vs_exact.cc).
#pragma once

#include <cstddef>
#include <functional>
#include <vector>

#include "estimator/filter/exact_filter.h"
#include "estimator/filter/filter_params.h"
#include "estimator/filter/particle_filter.h"
#include "estimator/model/model.h"

namespace cfid::filter {

struct PfVsExact {
  double mean_tv = 0;     // mean over in-contact samples of 0.5 sum_c |pf_c - exact_c|
  double mean_floor = 0;  // mean over the same samples of expected_sampling_tv(exact, N)
  int in_contact = 0;     // samples the exact filter saw in contact (0: both means are 0)
};

// Called after each in-contact sample k with that sample's TV and both filters.
using PfVsExactObserver =
    std::function<void(size_t k, double tv, const ParticleFilter&, const ExactFilter&)>;

PfVsExact compare_with_exact(const model::Model& m, const FilterParams& p,
                             const std::vector<Wrench>& wrenches,
                             const PfVsExactObserver& observe = {});

}  // namespace cfid::filter
