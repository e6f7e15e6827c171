// cfid-bench-pf-vs-exact: how far the particle filter's CF marginal is from the exact
// filter's, per simulated demonstration (cfid simulate random walks), with the estimator
// config as given. Prints per walk the mean total variation over in-contact samples, then the
// median, the mean and how many walks exceed 0.02 (the bound).
//
//   build/bin/cfid-bench-pf-vs-exact MODEL.cfm|TASK.yaml [--walks N] [--particles N]
//       [--config estimator.yaml] [--landing nearest|uniform] [--cache-dir DIR] [--quiet]
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "common/errors.h"
#include "estimator/filter/exact_filter.h"
#include "estimator/filter/model_cache.h"
#include "estimator/filter/particle_filter.h"
#include "estimator/model/model_file.h"
#include "estimator/simulate/simulate.h"

namespace fs = std::filesystem;
using namespace cfid;

int main(int argc, char** argv) {
  std::string input, config = "config/estimator.yaml", cache = "build/cache", landing;
  int walks = 20, particles = 20000;
  bool quiet = false;
  for (int i = 1; i < argc; ++i) {
    const bool has_value = i + 1 < argc;
    if (!std::strcmp(argv[i], "--walks") && has_value) walks = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--particles") && has_value) particles = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--config") && has_value) config = argv[++i];
    else if (!std::strcmp(argv[i], "--landing") && has_value) landing = argv[++i];
    else if (!std::strcmp(argv[i], "--cache-dir") && has_value) cache = argv[++i];
    else if (!std::strcmp(argv[i], "--quiet")) quiet = true;
    else if (argv[i][0] == '-' || !input.empty()) {
      std::fprintf(stderr, "cfid-bench-pf-vs-exact: unexpected argument '%s'\n", argv[i]);
      return 2;
    } else input = argv[i];
  }
  if (input.empty() || walks < 1 || particles < 1 ||
      !(landing.empty() || landing == "nearest" || landing == "uniform")) {
    std::fprintf(stderr,
                 "usage: cfid-bench-pf-vs-exact MODEL.cfm|TASK.yaml [--walks N >= 1] "
                 "[--particles N >= 1] [--config FILE] [--landing nearest|uniform] "
                 "[--cache-dir DIR] [--quiet]\n");
    return 2;
  }
  try {
    const model::Model m = fs::path(input).extension() == ".yaml"
                               ? filter::load_or_build_model(input, cache, nullptr)
                               : model::load_model(input);
    filter::FilterParams p = filter::load_filter_params(config);
    p.particles = particles;
    p.memory_budget = size_t(1) << 32;
    if (!landing.empty())
      p.through_none_pose =
          landing == "nearest" ? filter::NeighbourPose::kNearest : filter::NeighbourPose::kUniform;
    std::vector<double> tvs;
    for (int w = 1; w <= walks; ++w) {
      simulate::SimParams sp;
      sp.seed = static_cast<uint64_t>(w);
      const auto demo = simulate::simulate(m, simulate::random_walk(m, sp, sp.seed), sp);
      filter::ParticleFilter pf(m, p);
      filter::ExactFilter ex(m, p);
      double sum = 0;
      int n = 0;
      for (const auto& s : demo.samples) {
        pf.step(s.w);
        if (!ex.step(s.w).in_contact) continue;
        sum += 0.5 * (pf.cf_belief() - ex.cf_belief()).cwiseAbs().sum();
        ++n;
      }
      tvs.push_back(sum / std::max(1, n));
      if (!quiet) std::printf("walk %3d: %5d samples in contact, mean TV %.4f\n", w, n, tvs.back());
    }
    std::vector<double> sorted = tvs;
    std::sort(sorted.begin(), sorted.end());
    double mean = 0;
    int over = 0;
    for (double t : tvs) {
      mean += t / tvs.size();
      over += t > 0.02 ? 1 : 0;
    }
    std::printf("%s: %d CFs, %d particles, landing %s, %d walks: median TV %.4f, mean %.4f, "
                "max %.4f, %d over 0.02\n",
                fs::path(input).stem().c_str(), m.n_cf(), particles,
                p.through_none_pose == filter::NeighbourPose::kNearest ? "nearest" : "uniform",
                walks, sorted[sorted.size() / 2], mean, sorted.back(), over);
  } catch (const Error& e) {
    std::fprintf(stderr, "cfid-bench-pf-vs-exact: %s\n", e.what());
    return dynamic_cast<const InputError*>(&e) ? 2 : 1;
  }
  return 0;
}
