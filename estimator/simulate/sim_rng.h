// The simulator's draws over the common generator (common/rng.h). pick() is a modulo where
// Rng::below() multiplies and shifts: the two differ only in their bias, far below any figure,
// but every simulated demonstration (the tests' data and the figures of docs/results.md) is
// this stream, so the simulator keeps its own.
#pragma once

#include <cstdint>

#include "common/rng.h"
#include "estimator/simulate/sim_params.h"

namespace cfid::simulate {

class SimRng : public Rng {
 public:
  explicit SimRng(uint64_t seed) : Rng(seed) {}
  // Uniform in (lo, hi] (uniform_positive() scaled).
  double uniform_in(double lo, double hi) { return lo + (hi - lo) * uniform_positive(); }
  double uniform_in(const Range& r) { return uniform_in(r.lo, r.hi); }
  // Uniform integer in [0, n), n > 0.
  int pick(int n) { return static_cast<int>(next() % static_cast<uint64_t>(n)); }
};

}  // namespace cfid::simulate
