// The particle filter against the exact filter on the bundled models (config/tasks/*.yaml,
// built with the model builder), at 20,000 particles, over simulated demonstrations (cfid
// simulate's random walks: B's pose moves continuously, as a demonstrator moves it), with the
// shipped config/estimator.yaml and two measurement models: eq. 12 ("paper") and
// the noise-aware one without the Occam density ("noise_aware"); CFID_TEST_MEASUREMENT lists
// them, CFID_TEST_LANDING=uniform replaces the shipped nearest landings.
//
// Two checks per model and walk set, on the mean CF-marginal TV over in-contact samples:
// - within CFID_TEST_MAX_FLOOR_RATIO (3) times the Monte Carlo floor (plus 0.003): the TV
//   that 20,000 independent draws from the exact marginal would have
//   (estimator/filter/sampling_error.h). A sound particle filter lands near it (0.8-1.6 times
//   here; systematic sampling can go below it); one that samples another kernel or weighs by
//   another likelihood stays apart however many particles it has, while the floor shrinks as
//   1 / sqrt(N) (moves to neighbours twice too often: 14 times the floor on rect_corner_2d).
// - below CFID_TEST_MAX_TV, 0.02. On the 3D models the posterior spreads over
//   10-40 CFs of a few percent each, so the floor alone is 0.008-0.012 there.
//
// The shipped Occam density is measured, not checked here: with it the exact posterior can
// revive states whose mass fell below 1e-10 (the Occam edge of a narrow cone nested in the
// true CF's, 60 nats/s for the two-vertex CF inside the rect goal, lifts any remnant to
// certainty within half a second), a remnant no particle set holds. The kernel test in
// test_particle_filter.cc checks that the particle filter samples the system model exactly,
// and build/bin/cfid-bench-pf-vs-exact (benchmarks/bench_pf_vs_exact.cc, --trace) measures
// and shows the gap.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "common/errors.h"
#include "estimator/filter/pf_vs_exact.h"
#include "estimator/model/model_cache.h"
#include "estimator/simulate/simulate.h"
#include "tests/support/test_paths.h"

namespace fs = std::filesystem;
using namespace cfid::filter;

TEST_CASE("particle filter vs exact filter on the bundled models") {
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
  REQUIRE_FALSE(tasks.empty());
  for (const auto& task : tasks) {
    cfid::model::Model m;
    try {
      m = cfid::model::load_or_build_model(task, cfid::test::build_dir() + "/cache", nullptr);
    } catch (const cfid::Error& e) {
      // A bundled task whose model does not build is a failure here too: the filter would
      // otherwise go unchecked on it while the test passes.
      FAIL(task << ": the model builder failed, filter not checked on it: " << e.what());
    }
    // CFID_TEST_PARTICLES (default 20,000), CFID_TEST_MAX_TV (default 0.02),
    // CFID_TEST_MAX_FLOOR_RATIO (default 3), CFID_TEST_MEASUREMENT (default
    // "paper,noise_aware"), CFID_TEST_LANDING (default the shipped value).
    const char* np = std::getenv("CFID_TEST_PARTICLES");
    const char* max_tv_text = std::getenv("CFID_TEST_MAX_TV");
    const char* ratio_text = std::getenv("CFID_TEST_MAX_FLOOR_RATIO");
    const char* measurements = std::getenv("CFID_TEST_MEASUREMENT");
    const char* landing = std::getenv("CFID_TEST_LANDING");
    const double max_tv = max_tv_text ? std::atof(max_tv_text) : 0.02;
    const double max_ratio = ratio_text ? std::atof(ratio_text) : 3.0;
    std::string list = std::string(",") + (measurements ? measurements : "paper,noise_aware") + ",";
    for (const std::string name : {"paper", "noise_aware"}) {
      if (list.find("," + name + ",") == std::string::npos) continue;
      FilterParams p = load_filter_params(cfid::test::source_dir() + "/config/estimator.yaml");
      p.particles = np ? std::atoi(np) : 20000;
      REQUIRE(p.particles > 0);
      p.memory_budget = size_t(1) << 30;
      p.measurement = name == "paper" ? MeasurementModel::kPaper : MeasurementModel::kNoiseAware;
      p.occam = false;
      if (landing) {
        REQUIRE((std::string(landing) == "nearest" || std::string(landing) == "uniform"));
        p.through_none_pose = std::string(landing) == "nearest" ? NeighbourPose::kNearest
                                                                : NeighbourPose::kUniform;
      }
      double tv_sum = 0, floor_sum = 0;
      int n = 0;
      for (uint64_t walk_seed : {1, 2}) {
        cfid::simulate::SimParams sp;
        sp.seed = walk_seed;
        const auto demo =
            cfid::simulate::simulate(m, cfid::simulate::random_walk(m, sp, walk_seed), sp);
        std::vector<cfid::Wrench> wrenches;
        for (const auto& s : demo.samples) wrenches.push_back(s.w);
        const PfVsExact r = compare_with_exact(m, p, wrenches);
        tv_sum += r.mean_tv * r.in_contact;
        floor_sum += r.mean_floor * r.in_contact;
        n += r.in_contact;
      }
      REQUIRE(n > 0);
      const double tv = tv_sum / n, floor = floor_sum / n;
      INFO(task << ", measurement " << name << ": " << m.n_cf() << " CFs, mean TV " << tv
                << ", Monte Carlo floor " << floor);
      std::printf("%s: %d CFs, %d particles, measurement %s, landing %s: mean TV %.4f, Monte "
                  "Carlo floor %.4f (ratio %.2f), over %d samples\n",
                  task.c_str(), m.n_cf(), p.particles, name.c_str(),
                  p.through_none_pose == NeighbourPose::kNearest ? "nearest" : "uniform", tv,
                  floor, tv / floor, n);
      CHECK(tv < max_tv);
      // Plus a small absolute slack: near-certain posteriors have a floor near 0, while the few
      // samples it takes the particles to fill a CF just entered add a little TV of their own.
      CHECK(tv < max_ratio * floor + 0.003);
    }
  }
}
