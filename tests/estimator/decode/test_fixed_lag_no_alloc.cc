// The online fixed-lag decoder runs on the estimator's filter thread: push() and finish()
// must not allocate. malloc and operator new are interposed for this binary.
#include <catch2/catch.hpp>

#include <cstdlib>
#include <new>

#include "common/rng.h"
#include "estimator/decode/fixed_lag.h"
#include "tests/support/small_models.h"

#include "tests/support/alloc_interposer.h"

TEST_CASE("fixed-lag push/finish: zero allocations over 20,000 samples") {
  const auto m = cfid::test::corner_model_2d();
  cfid::decode::DecoderParams p;
  p.max_steps = 16;
  cfid::decode::FixedLagDecoder d(m, p);
  cfid::Rng rng(3);
  Eigen::VectorXd b(m.n_cf());
  const cfid::Wrench z = cfid::Wrench::Zero();
  // The counter counts: an allocation made while counting is seen (else zero proves nothing).
  g_allocations = 0;
  g_counting = true;
  {
    void* volatile probe = std::malloc(16);
    int* volatile boxed = new int(1);
    g_counting = false;
    std::free(probe);
    delete boxed;
  }
  REQUIRE(g_allocations == 2);
  g_allocations = 0;
  g_counting = true;
  int cf = 0;
  for (int k = 0; k < 20000; ++k) {
    if (k % 700 == 0) cf = static_cast<int>(rng.below(m.n_cf()));
    const bool contact = (k / 2000) % 3 != 2;
    for (int c = 0; c < m.n_cf(); ++c) b[c] = c == cf ? 0.85 : 0.05;
    d.push(0.001 * k, b, contact ? 0 : 1, contact, z);
  }
  d.finish();
  g_counting = false;
  CHECK(g_allocations == 0);
  CHECK(d.steps().size() > 2);
}
