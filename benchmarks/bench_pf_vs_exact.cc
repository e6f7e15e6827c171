// cfid-bench-pf-vs-exact: how far the particle filter's CF marginal is from the exact
// filter's, per simulated demonstration (cfid simulate random walks), with the estimator
// config as given. Prints per walk the mean total variation over in-contact samples, then the
// median, the mean and how many walks exceed 0.02 (the bound the bundled-model tests hold).
//
//   build/bin/cfid-bench-pf-vs-exact MODEL.cfm|TASK.yaml [--walks N] [--particles N]
//       [--config estimator.yaml] [--landing nearest|uniform] [--measurement paper|noise_aware]
//       [--occam on|off] [--cache-dir DIR] [--quiet] [--trace WALK]
//
// --landing, --measurement and --occam override the config's through_none_pose, measurement
// and occam. --trace WALK runs that walk only and prints every in-contact sample: time, TV,
// the true CF, and each filter's most likely CF with its probability and the other's
// probability of it (where the two part, and which way).
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "common/errors.h"
#include "estimator/filter/pf_vs_exact.h"
#include "estimator/model/model_cache.h"
#include "estimator/model/model_file.h"
#include "estimator/simulate/simulate.h"

namespace fs = std::filesystem;
using namespace cfid;

int main(int argc, char** argv) {
  std::string input, config = "config/estimator.yaml", cache = "build/cache", landing,
                      measurement, occam;
  int walks = 20, particles = 20000, trace = 0;
  bool quiet = false;
  for (int i = 1; i < argc; ++i) {
    const bool has_value = i + 1 < argc;
    if (!std::strcmp(argv[i], "--walks") && has_value) walks = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--particles") && has_value) particles = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--config") && has_value) config = argv[++i];
    else if (!std::strcmp(argv[i], "--landing") && has_value) landing = argv[++i];
    else if (!std::strcmp(argv[i], "--cache-dir") && has_value) cache = argv[++i];
    else if (!std::strcmp(argv[i], "--measurement") && has_value) measurement = argv[++i];
    else if (!std::strcmp(argv[i], "--occam") && has_value) occam = argv[++i];
    else if (!std::strcmp(argv[i], "--trace") && has_value) trace = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--quiet")) quiet = true;
    else if (argv[i][0] == '-' || !input.empty()) {
      std::fprintf(stderr, "cfid-bench-pf-vs-exact: unexpected argument '%s'\n", argv[i]);
      return 2;
    } else input = argv[i];
  }
  if (input.empty() || walks < 1 || particles < 1 || trace < 0 ||
      !(landing.empty() || landing == "nearest" || landing == "uniform") ||
      !(measurement.empty() || measurement == "paper" || measurement == "noise_aware") ||
      !(occam.empty() || occam == "on" || occam == "off")) {
    std::fprintf(stderr,
                 "usage: cfid-bench-pf-vs-exact MODEL.cfm|TASK.yaml [--walks N >= 1] "
                 "[--particles N >= 1] [--config FILE] [--landing nearest|uniform] "
                 "[--measurement paper|noise_aware] [--occam on|off] [--cache-dir DIR] "
                 "[--quiet] [--trace WALK >= 1]\n");
    return 2;
  }
  try {
    const model::Model m = fs::path(input).extension() == ".yaml"
                               ? model::load_or_build_model(input, cache, nullptr)
                               : model::load_model(input);
    filter::FilterParams p = filter::load_filter_params(config);
    p.particles = particles;
    p.memory_budget = size_t(1) << 32;
    if (!landing.empty())
      p.through_none_pose =
          landing == "nearest" ? filter::NeighbourPose::kNearest : filter::NeighbourPose::kUniform;
    if (!measurement.empty())
      p.measurement = measurement == "paper" ? filter::MeasurementModel::kPaper
                                             : filter::MeasurementModel::kNoiseAware;
    if (!occam.empty()) p.occam = occam == "on";
    std::vector<double> tvs, floors;
    const int first = trace > 0 ? trace : 1, last = trace > 0 ? trace : walks;
    for (int w = first; w <= last; ++w) {
      simulate::SimParams sp;
      sp.seed = static_cast<uint64_t>(w);
      const auto demo = simulate::simulate(m, simulate::random_walk(m, sp, sp.seed), sp);
      std::vector<Wrench> wrenches;
      for (const auto& s : demo.samples) wrenches.push_back(s.w);
      filter::PfVsExactObserver print_sample;
      if (trace > 0)
        print_sample = [&](size_t k, double tv, const filter::ParticleFilter& pf,
                           const filter::ExactFilter& ex) {
          Eigen::Index top_pf = 0, top_ex = 0;
          pf.cf_belief().maxCoeff(&top_pf);
          ex.cf_belief().maxCoeff(&top_ex);
          std::printf("t %.3f  TV %.4f  true %3d  pf %3d %.3f (ex %.3f)  ex %3d %.3f (pf %.3f)\n",
                      demo.samples[k].t, tv, demo.cf_index[k], int(top_pf),
                      pf.cf_belief()[top_pf], ex.cf_belief()[top_pf], int(top_ex),
                      ex.cf_belief()[top_ex], pf.cf_belief()[top_ex]);
        };
      const filter::PfVsExact r = filter::compare_with_exact(m, p, wrenches, print_sample);
      tvs.push_back(r.mean_tv);
      floors.push_back(r.mean_floor);
      if (!quiet)
        std::printf("walk %3d: %5d samples in contact, mean TV %.4f (Monte Carlo floor %.4f)\n", w,
                    r.in_contact, tvs.back(), floors.back());
    }
    std::vector<double> sorted = tvs;
    std::sort(sorted.begin(), sorted.end());
    double mean = 0, floor_mean = 0;
    int over = 0;
    for (size_t k = 0; k < tvs.size(); ++k) {
      mean += tvs[k] / tvs.size();
      floor_mean += floors[k] / floors.size();
      over += tvs[k] > 0.02 ? 1 : 0;
    }
    std::printf("%s: %d CFs, %d particles, landing %s, measurement %s%s, %d walks: median TV %.4f, "
                "mean %.4f (Monte Carlo floor %.4f), max %.4f, %d over 0.02\n",
                fs::path(input).stem().c_str(), m.n_cf(), particles,
                p.through_none_pose == filter::NeighbourPose::kNearest ? "nearest" : "uniform",
                p.measurement == filter::MeasurementModel::kPaper ? "paper" : "noise_aware",
                p.measurement == filter::MeasurementModel::kPaper ? "" : (p.occam ? " + occam" : ""),
                static_cast<int>(tvs.size()), sorted[sorted.size() / 2], mean, floor_mean, sorted.back(), over);
  } catch (const Error& e) {
    std::fprintf(stderr, "cfid-bench-pf-vs-exact: %s\n", e.what());
    return dynamic_cast<const InputError*>(&e) ? 2 : 1;
  }
  return 0;
}
