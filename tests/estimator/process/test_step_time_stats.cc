// The step-time statistics of CF_STATUS: exact up to the sample's capacity, from every step
// beyond it (a uniform sample: a slow second half moves the median as it should), the maximum
// always exact, and no allocation after construction.
#include <catch2/catch.hpp>

#include <algorithm>
#include <random>
#include <vector>

#include "estimator/process/step_time_stats.h"
#include "tests/support/alloc_interposer.h"

using cfid::process::StepTimeStats;

TEST_CASE("up to the capacity: the exact median and maximum", "[process][step_time]") {
  StepTimeStats stats(100);
  float median = -1, max = -1;
  stats.take(median, max);
  CHECK(median == 0);
  CHECK(max == 0);
  std::mt19937 rng(3);
  std::vector<float> all;
  for (int i = 0; i < 99; ++i) {
    const float v = std::uniform_real_distribution<float>(10, 500)(rng);
    all.push_back(v);
    stats.add(v);
  }
  stats.take(median, max);
  std::sort(all.begin(), all.end());
  CHECK(median == all[all.size() / 2]);
  CHECK(max == all.back());
  CHECK(stats.count() == 0);  // the next period starts empty
}

TEST_CASE("beyond the capacity: a uniform sample of every step", "[process][step_time]") {
  // 10,000 steps of 0, 1, ..., 9999 us into 200 slots. Over all steps the median is 5000; a
  // uniform sample of 200 has its median there within about 256 us (1 sigma: 1.2533 * 2887 /
  // sqrt(200)); the first 200 steps alone would say 100. Twenty periods of one object, each
  // its own draw, all within 5 sigma; the maximum exact in each.
  StepTimeStats stats(200);
  for (int period = 0; period < 20; ++period) {
    for (int i = 0; i < 10000; ++i) stats.add(static_cast<float>(i));
    CHECK(stats.count() == 10000);
    float median = 0, max = 0;
    stats.take(median, max);
    INFO("period " << period << ": median " << median);
    CHECK(median > 5000 - 5 * 256);
    CHECK(median < 5000 + 5 * 256);
    CHECK(max == 9999.f);
  }
}

TEST_CASE("add and take do not allocate", "[process][step_time]") {
  StepTimeStats stats(64);
  g_allocations = 0;
  g_counting = true;
  float median = 0, max = 0;
  for (int period = 0; period < 10; ++period) {
    for (int i = 0; i < 1000; ++i) stats.add(static_cast<float>(i % 97));
    stats.take(median, max);
  }
  g_counting = false;
  CHECK(g_allocations == 0);
  CHECK(max == 96.f);
}
