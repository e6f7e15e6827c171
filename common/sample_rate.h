// Rates and the per-step constants quoted for them. The filter's system model and the
// decoders' evidence are written for one step at kReferenceRateHz (1 kHz); at another sensor
// rate one sample spans step_share(rate) of such a step, and the filter and the decoders
// scale by it, so a stream at 4 kHz or 250 Hz reads like the same motion at 1 kHz.
#pragma once

#include <cmath>

namespace cfid {

constexpr double kReferenceRateHz = 1000;

// kReferenceRateHz / rate_hz, and exactly 1 within 0.1 % of the reference rate (a clock's
// drift or rounded timestamps are no other sensor); 1 for a rate that is not known (<= 0).
inline double step_share(double rate_hz) {
  if (!(rate_hz > 0) || !std::isfinite(rate_hz)) return 1.0;
  const double share = kReferenceRateHz / rate_hz;
  return std::abs(share - 1) <= 1e-3 ? 1.0 : share;
}

}  // namespace cfid
