// No heap allocation per filter step: malloc, calloc, realloc and operator new are
// interposed for this whole binary and counted while `g_counting` is set.
#include <catch2/catch.hpp>

#include <cstdlib>
#include <new>
#include <vector>

#include "estimator/filter/block_filter.h"
#include "estimator/filter/exact_filter.h"
#include "estimator/filter/particle_filter.h"
#include "tests/support/small_models.h"

#include "tests/support/alloc_interposer.h"

TEST_CASE("the interposer sees allocations") {
  g_counting = true;
  void* volatile p = std::malloc(16);
  int* volatile q = new int(3);
  g_counting = false;
  std::free(p);
  delete q;
  CHECK(g_allocations == 2);
  g_allocations = 0;
}

TEST_CASE("zero allocations over 10,000 particle filter, exact filter and block filter steps") {
  using namespace cfid::filter;
  const auto m = cfid::test::corner_model_2d();
  const auto demo = cfid::test::simulate_demo(m, {-1, 0, 1, 3, -1, 2, 3}, 1500, 11);
  REQUIRE(demo.size() >= 10000);
  // B's pose in a base frame, turning and sliding: the motion witness runs every 20 steps.
  std::vector<cfid::MotionSample> motion(10000);
  for (size_t k = 0; k < motion.size(); ++k) {
    motion[k].t = 0.001 * static_cast<double>(k);
    motion[k].p = Eigen::Vector3d(0.2 + 1e-5 * static_cast<double>(k % 300), 0.1, 0);
    motion[k].q = Eigen::Quaterniond(Eigen::AngleAxisd(0.3 + 1e-4 * static_cast<double>(k % 500),
                                                       Eigen::Vector3d::UnitZ()));
  }
  for (auto measurement : {MeasurementModel::kNoiseAware, MeasurementModel::kPaper}) {
    FilterParams p;
    p.particles = 2000;
    p.measurement = measurement;
    p.roughening = 0.1;
    ParticleFilter pf(m, p);
    ExactFilter ex(m, p);
    FilterParams q = p;  // the block filter's engine: 250 Hz, stepped every 4th sample
    q.sample_rate_hz = 250;
    BlockFilter block(std::make_unique<ExactFilter>(m, q), 4);
    cfid::Wrench nan_sample = cfid::Wrench::Constant(std::nan(""));
    g_allocations = 0;
    g_counting = true;
    uint64_t resamples = 0;
    for (size_t k = 0; k < 10000; ++k) {
      // Motion on the second half only: the first runs the filters as without it.
      const cfid::MotionSample* pose = k >= 5000 && k % 13 != 0 ? &motion[k] : nullptr;
      const StepStatus s = pf.step(k % 997 == 0 ? nan_sample : demo[k].w, pose);
      resamples += s.resampled ? 1 : 0;
      ex.step(demo[k].w, pose);
      block.step(k % 991 == 0 ? nan_sample : demo[k].w, pose);
    }
    g_counting = false;
    CHECK(g_allocations == 0);
    CHECK(resamples > 0);
    CHECK(pf.counters().invalid > 0);
    CHECK(block.counters().steps == 10000);
    CHECK(block.counters().invalid > 0);
  }
}
