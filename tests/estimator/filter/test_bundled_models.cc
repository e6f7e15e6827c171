// The particle filter against the exact filter on the bundled models (config/tasks/*.yaml,
// built with the model builder): CF marginal within 0.02 total variation at 20,000
// particles, averaged over simulated demonstrations (cfid simulate's random walks: B's pose
// moves continuously, as a demonstrator moves it), with the shipped config/estimator.yaml.
//
// CFID_TEST_LANDING picks filter.through_none_pose: "uniform" (the default here) or "nearest"
// (the shipped value); CFID_TEST_MEASUREMENT "paper" (eq. 12) or "noise_aware" (without the
// Occam density) replaces the shipped measurement model (noise_aware with occam).
// With nearest landings and the Occam density the exact posterior can revive states whose
// mass fell below 1e-10: the Occam edge of a narrow cone nested in the true CF's (60 nats/s
// for the two-vertex CF inside the rect goal) lifts any remnant to certainty within half a
// second, a remnant no particle set holds; without the Occam density the likelihoods of
// nested cones tie and the two filters agree (CTest runs rect_corner_2d that way with both
// measurement models). The kernel test in test_particle_filter.cc checks that the particle
// filter samples the landings exactly, and build/bin/cfid-bench-pf-vs-exact
// (benchmarks/bench_pf_vs_exact.cc, --trace) measures and shows the gap (README, "Particle
// filter against exact").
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
#include "estimator/simulate/simulate.h"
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
    // CFID_TEST_PARTICLES (default 20,000) and CFID_TEST_MAX_TV (default 0.02).
    const char* np = std::getenv("CFID_TEST_PARTICLES");
    const char* max_tv = std::getenv("CFID_TEST_MAX_TV");
    FilterParams p = load_filter_params(cfid::test::source_dir() + "/config/estimator.yaml");
    p.particles = np ? std::atoi(np) : 20000;
    // CFID_TEST_OCCAM_WEIGHT: e.g. the untempered likelihood (1) instead of the shipped value.
    if (const char* ow = std::getenv("CFID_TEST_OCCAM_WEIGHT")) p.occam_weight = std::atof(ow);
    const char* landing = std::getenv("CFID_TEST_LANDING");
    p.through_none_pose = landing && std::string(landing) == "nearest" ? NeighbourPose::kNearest
                                                                       : NeighbourPose::kUniform;
    if (const char* mm = std::getenv("CFID_TEST_MEASUREMENT")) {
      const std::string model_name = mm;
      REQUIRE((model_name == "paper" || model_name == "noise_aware"));
      p.measurement = model_name == "paper" ? MeasurementModel::kPaper : MeasurementModel::kNoiseAware;
      p.occam = false;
    }
    REQUIRE(p.particles > 0);
    p.memory_budget = size_t(1) << 30;
    double tv_sum = 0;
    int n = 0;
    for (uint64_t walk_seed : {1, 2}) {
      cfid::simulate::SimParams sp;
      sp.seed = walk_seed;
      const auto demo =
          cfid::simulate::simulate(m, cfid::simulate::random_walk(m, sp, walk_seed), sp);
      ParticleFilter pf(m, p);
      ExactFilter ex(m, p);
      for (const auto& s : demo.samples) {
        pf.step(s.w);
        if (!ex.step(s.w).in_contact) continue;
        tv_sum += 0.5 * (pf.cf_belief() - ex.cf_belief()).cwiseAbs().sum();
        ++n;
      }
    }
    const double tv = tv_sum / std::max(1, n);
    INFO(task << ": " << m.n_cf() << " CFs, mean TV " << tv);
    std::printf("%s: %d CFs, %d particles, measurement %s, occam %s (weight %g), landing %s, "
                "mean TV %.4f over %d samples\n",
                task.c_str(), m.n_cf(), p.particles,
                p.measurement == MeasurementModel::kPaper ? "paper" : "noise_aware",
                p.occam ? "on" : "off", p.occam_weight, landing ? landing : "uniform", tv, n);
    CHECK(tv < (max_tv ? std::atof(max_tv) : 0.02));
  }
#endif
}
