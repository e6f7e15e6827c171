// The online fixed-lag decoder runs on the estimator's filter thread: push() and finish()
// must not allocate. malloc and operator new are interposed for this binary.
#include <catch2/catch.hpp>

#include <cstdlib>
#include <new>

#include "estimator/decode/fixed_lag.h"
#include "estimator/filter/rng.h"
#include "tests/estimator/filter/small_models.h"

extern "C" void* __libc_malloc(size_t);
extern "C" void* __libc_calloc(size_t, size_t);
extern "C" void* __libc_realloc(void*, size_t);
extern "C" void __libc_free(void*);

namespace {
volatile bool g_counting = false;
volatile long g_allocations = 0;
}  // namespace

extern "C" void* malloc(size_t n) {
  if (g_counting) g_allocations = g_allocations + 1;
  return __libc_malloc(n);
}
extern "C" void* calloc(size_t a, size_t b) {
  if (g_counting) g_allocations = g_allocations + 1;
  return __libc_calloc(a, b);
}
extern "C" void* realloc(void* p, size_t n) {
  if (g_counting) g_allocations = g_allocations + 1;
  return __libc_realloc(p, n);
}
extern "C" void free(void* p) { __libc_free(p); }
void* operator new(size_t n) {
  if (g_counting) g_allocations = g_allocations + 1;
  void* p = __libc_malloc(n ? n : 1);
  if (!p) throw std::bad_alloc();
  return p;
}
void* operator new[](size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { __libc_free(p); }
void operator delete[](void* p) noexcept { __libc_free(p); }
void operator delete(void* p, size_t) noexcept { __libc_free(p); }
void operator delete[](void* p, size_t) noexcept { __libc_free(p); }

TEST_CASE("fixed-lag push/finish: zero allocations over 20,000 samples") {
  const auto m = cfid::test::corner_model_2d();
  cfid::decode::DecoderParams p;
  p.max_steps = 16;
  cfid::decode::FixedLagDecoder d(m, p);
  cfid::filter::Rng rng(3);
  Eigen::VectorXd b(m.n_cf());
  const cfid::Wrench z = cfid::Wrench::Zero();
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
