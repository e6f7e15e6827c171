// The particle filter against the exact filter on the bundled models (config/tasks/*.yaml,
// built with the model builder): CF marginal within 0.02 total variation at 20,000
// particles, averaged over a simulated run through the graph.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "common/errors.h"
#include "estimator/filter/exact_filter.h"
#include "estimator/filter/model_cache.h"
#include "estimator/filter/particle_filter.h"
#include "tests/estimator/filter/small_models.h"
#include "tests/test_paths.h"

namespace fs = std::filesystem;
using namespace cfid::filter;

TEST_CASE("particle filter vs exact filter on the bundled models") {
#ifndef CFID_HAVE_MODEL_BUILDER
  WARN("skipped: the model builder (estimator/model/model_builder.cc) is not in this tree yet");
  return;
#else
  std::vector<std::string> tasks;
  const fs::path dir = fs::path(cfid::test::source_dir()) / "config" / "tasks";
  if (fs::is_directory(dir))
    for (const auto& e : fs::directory_iterator(dir))
      if (e.path().extension() == ".yaml") tasks.push_back(e.path().string());
  // CFID_TEST_TASKS (comma-separated file names in config/tasks/) picks the tasks: CTest runs
  // one task per test so that the 3D models (minutes each to build on 2 cores) build side by
  // side; the models land in the build's model cache, which the 3D chain test reuses.
  if (const char* only = std::getenv("CFID_TEST_TASKS")) {
    const std::string list = std::string(",") + only + ",";
    tasks.erase(std::remove_if(tasks.begin(), tasks.end(),
                               [&](const std::string& t) {
                                 return list.find("," + fs::path(t).filename().string() + ",") ==
                                        std::string::npos;
                               }),
                tasks.end());
    REQUIRE_FALSE(tasks.empty());
  }
  std::sort(tasks.begin(), tasks.end());
  if (tasks.empty()) {
    WARN("skipped: no bundled tasks in config/tasks yet");
    return;
  }
  for (const auto& task : tasks) {
    cfid::model::Model m;
    try {
      m = load_or_build_model(task, cfid::test::build_dir() + "/cache", nullptr);
    } catch (const cfid::Error& e) {
      // The model builder's own failures are its tests' business; say so loudly here.
      WARN(task << ": the model builder failed, filter not checked on it: " << e.what());
      continue;
    }
    // A walk through the graph: none, CF, neighbour, neighbour, none, another CF.
    std::vector<int> walk = {-1, 0};
    for (int k = 0; k < 3; ++k) {
      const auto& nb = m.cfs[walk.back()].neighbours;
      walk.push_back(nb.empty() ? walk.back() : nb[(k * 7) % nb.size()]);
    }
    walk.push_back(-1);
    walk.push_back(m.n_cf() - 1);
    const auto demo = cfid::test::simulate_demo(m, walk, 400, 5);
    // CFID_TEST_PARTICLES (default 20,000) and CFID_TEST_MAX_TV (default 0.02): CTest runs
    // some configurations at more particles (tests/estimator/filter/CMakeLists.txt says which
    // and why).
    const char* np = std::getenv("CFID_TEST_PARTICLES");
    const char* max_tv = std::getenv("CFID_TEST_MAX_TV");
    FilterParams p;
    p.particles = np ? std::atoi(np) : 20000;
    // CFID_TEST_OCCAM_WEIGHT: the untempered likelihood (1) or the shipped default (unset).
    if (const char* ow = std::getenv("CFID_TEST_OCCAM_WEIGHT")) p.occam_weight = std::atof(ow);
    REQUIRE(p.particles > 0);
    p.memory_budget = size_t(1) << 30;
    ParticleFilter pf(m, p);
    ExactFilter ex(m, p);
    double tv_sum = 0;
    int n = 0;
    for (const auto& s : demo) {
      pf.step(s.w);
      if (!ex.step(s.w).in_contact) continue;
      tv_sum += 0.5 * (pf.cf_belief() - ex.cf_belief()).cwiseAbs().sum();
      ++n;
    }
    const double tv = tv_sum / std::max(1, n);
    INFO(task << ": " << m.n_cf() << " CFs, " << pf.states().n_states() << " states, mean TV "
              << tv);
    std::printf("%s: %d CFs, %d states, %d particles, occam_weight %g, mean TV %.4f\n",
                task.c_str(), m.n_cf(), pf.states().n_states(), p.particles, p.occam_weight, tv);
    CHECK(tv < (max_tv ? std::atof(max_tv) : 0.02));
  }
#endif
}
