// Rates and the per-step constants quoted for them. The filter's system model and the
// decoders' evidence are written for one step at kReferenceRateHz (1 kHz); at another sensor
// rate one sample spans step_share(rate) of such a step, and the filter and the decoders
// scale by it, so a stream at 4 kHz or 250 Hz reads like the same motion at 1 kHz.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace cfid {

constexpr double kReferenceRateHz = 1000;

// kReferenceRateHz / rate_hz, and exactly 1 within 0.1 % of the reference rate (a clock's
// drift or rounded timestamps are no other sensor); 1 for a rate that is not known (<= 0).
inline double step_share(double rate_hz) {
  if (!(rate_hz > 0) || !std::isfinite(rate_hz)) return 1.0;
  const double share = kReferenceRateHz / rate_hz;
  return std::abs(share - 1) <= 1e-3 ? 1.0 : share;
}

// The median of the intervals between successive times t[0..n) (0 for n < 2): a stream's
// sample period, robust to a few gaps and bursts.
template <typename TimeOf>
double median_interval(size_t n, TimeOf time_of) {
  if (n < 2) return 0;
  std::vector<double> d(n - 1);
  for (size_t k = 1; k < n; ++k) d[k - 1] = time_of(k) - time_of(k - 1);
  std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
  return d[d.size() / 2];
}

}  // namespace cfid
