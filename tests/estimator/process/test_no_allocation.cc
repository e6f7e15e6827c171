// The filter thread of the estimator allocates nothing per step: malloc is interposed and
// counts the calls made on the thread that runs Estimator::run(), once it is warm.
#include <catch2/catch.hpp>

#include <atomic>
#include <cstdlib>
#include <thread>

#include "estimator/decode/fixed_lag.h"
#include "estimator/process/estimator.h"
#include "estimator/simulate/simulate.h"
#include "tests/support/process_test_support.h"

extern "C" void* __libc_malloc(size_t);
extern "C" void* __libc_calloc(size_t, size_t);
extern "C" void* __libc_realloc(void*, size_t);
extern "C" void* __libc_memalign(size_t, size_t);

namespace {
thread_local bool t_watched = false;  // set on the thread that runs the filter loop
std::atomic<bool> g_armed{false};
std::atomic<long> g_allocations{0};
inline void count() {
  if (t_watched && g_armed.load(std::memory_order_relaxed)) g_allocations.fetch_add(1);
}
}  // namespace

extern "C" void* malloc(size_t n) {
  count();
  return __libc_malloc(n);
}
extern "C" void* calloc(size_t a, size_t b) {
  count();
  return __libc_calloc(a, b);
}
extern "C" void* realloc(void* p, size_t n) {
  count();
  return __libc_realloc(p, n);
}
extern "C" int posix_memalign(void** out, size_t align, size_t n) {
  count();
  *out = __libc_memalign(align, n);
  return *out ? 0 : 12;
}
extern "C" void* aligned_alloc(size_t align, size_t n) {
  count();
  return __libc_memalign(align, n);
}

using namespace cfid;

TEST_CASE("no allocation on the filter thread over 10,000 steps") {
  // The counter itself works: an allocation on a watched thread counts.
  t_watched = true;
  g_armed = true;
  delete new std::vector<int>(100);
  g_armed = false;
  t_watched = false;
  REQUIRE(g_allocations.exchange(0) >= 1);
  const model::Model m = test::corner_model_with_facets();
  simulate::SimParams sp;
  sp.seed = 8;
  const auto demo = simulate::simulate(m, simulate::random_walk(m, sp, 3), sp);
  filter::FilterParams fp;
  fp.particles = 300;
  process::ProcessParams pp;
  pp.lcm_queue_capacity = 100000;
  pp.ring_capacity = 16384;
  decode::DecoderParams dp;
  dp.lag_s = 0.1;
  lcm::LCM lcm("memq://");
  test::Collector col(lcm);
  process::Estimator est(m, fp, pp, lcm, std::make_unique<decode::FixedLagDecoder>(m, dp));
  std::atomic<bool> stop{false};
  process::RunReport report;
  std::thread runner([&] {
    t_watched = true;
    report = est.run(stop, false);
    g_armed = false;
  });
  auto send = [&](int i) {
    const auto msg = test::make_wrench(i, demo.samples[i % demo.samples.size()].w, 1000 * (i + 1));
    lcm.publish("FT_WRENCH", &msg);
  };
  int i = 0;
  for (; i < 500; ++i) send(i);  // warm-up: first messages, first path steps
  REQUIRE(col.wait_for([&] { return col.beliefs().size() >= 500; }, 20));
  g_armed = true;
  for (; i < 10500; ++i) {
    send(i);
    if (i % 50 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(5));  // statuses too
  }
  REQUIRE(col.wait_for([&] {
    int n = 0;
    for (const auto& b : col.beliefs()) n += !b.stale && b.wrench_seq >= 500;
    return n >= 10000;
  }, 60));
  g_armed = false;
  stop = true;
  runner.join();
  CHECK(g_allocations.load() == 0);
  CHECK(report.steps >= 10500);
  CHECK(!col.statuses().empty());
  CHECK(!col.paths().empty());
}
