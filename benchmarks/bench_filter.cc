// cfid-bench-filter: the particle filter's step time (predict, update, resample) for 1k, 10k
// and 100k particles on each bundled model (config/tasks/*.yaml, built and cached) or on the
// model files given as arguments, with the filter settings of the estimator config (particles
// replaced). Prints median and p99 per configuration, and the distinct states whose likelihood
// a step evaluates. With --motion every step also gets B's pose in a base frame (the walk's
// pose sample, A at a fixed pose): the motion witness's cost (pose_witness.h).
//
//   build/bin/cfid-bench-filter [MODEL.cfm|TASK.yaml ...] [--steps N] [--cache-dir DIR]
//                               [--config config/estimator.yaml] [--particles N] [--motion]
// (--particles: only that count, e.g. to profile one configuration)
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "common/errors.h"
#include "common/rng.h"
#include "estimator/filter/particle_filter.h"
#include "estimator/model/pose.h"
#include "estimator/model/model_cache.h"
#include "estimator/model/model_file.h"

namespace fs = std::filesystem;
using namespace cfid;

namespace {

// In-contact wrenches drawn from the model: a walk over CFs (graph edges), positive
// combinations of a pose cone's generators, 3..15 N, sensor-like noise.
std::vector<Wrench> demo_of(const model::Model& m, int n, uint64_t seed,
                            std::vector<MotionSample>* motion) {
  Rng rng(seed);
  std::vector<Wrench> out;
  const Eigen::Matrix3d ra = Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  int cf = 0, pose = 0;
  Eigen::VectorXd a;
  const int force_dim = m.wrench_dim() == 3 ? 2 : 3;
  for (int k = 0; k < n; ++k) {
    if (k % 400 == 0) {
      const auto& nb = m.cfs[cf].neighbours;
      if (k > 0 && !nb.empty()) cf = nb[rng.below(static_cast<uint32_t>(nb.size()))];
      const auto& poses = m.cfs[cf].poses;
      pose = poses.empty() ? -1 : static_cast<int>(rng.below(static_cast<uint32_t>(poses.size())));
      const auto& g = pose < 0 ? m.cfs[cf].resulting_cone.generators : poses[pose].cone.generators;
      a = Eigen::VectorXd(g.cols());
      for (int j = 0; j < a.size(); ++j) a[j] = 0.1 + rng.uniform();
      const Eigen::VectorXd w0 = g * a;
      a *= (3 + 12 * rng.uniform()) / std::max(1e-9, w0.head(force_dim).norm());
    }
    const auto& g = pose < 0 ? m.cfs[cf].resulting_cone.generators : m.cfs[cf].poses[pose].cone.generators;
    const Eigen::VectorXd wc = g * a;
    Wrench w = Wrench::Zero();
    if (wc.size() == 3) {
      w[0] = wc[0];
      w[1] = wc[1];
      w[5] = wc[2];
    } else {
      w = wc;
    }
    for (int i = 0; i < 6; ++i) w[i] += (i < 3 ? 0.05 : 0.002) * (rng.uniform() + rng.uniform() - 1) * 2.45;
    out.push_back(w);
    if (motion != nullptr && pose >= 0) {
      const Eigen::Isometry3d b = model::pose_transform(m.cfs[cf].poses[pose].pose, m.task.dim);
      MotionSample ms;
      ms.t = 0.001 * k;
      ms.p = ra * b.translation();
      ms.q = Eigen::Quaterniond(ra * b.linear());
      motion->push_back(ms);
    } else if (motion != nullptr) {
      motion->push_back(MotionSample{});
    }
  }
  return out;
}

void bench(const std::string& name, const model::Model& m, int steps,
           const filter::FilterParams& config, const std::vector<int>& counts, bool with_motion) {
  std::vector<MotionSample> motion;
  const auto demo = demo_of(m, steps + 200, 7, with_motion ? &motion : nullptr);
  auto pose = [&](int k) { return with_motion ? &motion[k] : nullptr; };
  for (int particles : counts) {
    filter::FilterParams p = config;
    p.particles = particles;
    p.memory_budget = size_t(1) << 31;
    filter::ParticleFilter pf(m, p);
    for (int k = 0; k < 200; ++k) pf.step(demo[k], pose(k));  // warm-up
    std::vector<double> us;
    us.reserve(steps);
    int resampled = 0;
    const uint64_t evaluated0 = pf.counters().states_evaluated;
    for (int k = 200; k < steps + 200; ++k) {
      const auto t0 = std::chrono::steady_clock::now();
      const auto s = pf.step(demo[k], pose(k));
      const auto t1 = std::chrono::steady_clock::now();
      us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
      resampled += s.resampled ? 1 : 0;
    }
    std::sort(us.begin(), us.end());
    // Distinct occupied states per step: the likelihood evaluations, the step's other cost.
    const double evaluated =
        static_cast<double>(pf.counters().states_evaluated - evaluated0) / steps;
    std::printf("%-22s%s %4d CFs %6d states %7d particles: median %8.1f us  p99 %8.1f us  "
                "(resampled %4.1f%% of steps, %.0f states evaluated per step, %.2f MiB)\n",
                name.c_str(), with_motion ? " +motion" : "", m.n_cf(), pf.states().n_states(),
                particles, us[us.size() / 2],
                us[static_cast<size_t>(0.99 * (us.size() - 1))], 100.0 * resampled / steps,
                evaluated, pf.memory().total / (1024.0 * 1024.0));
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> inputs;
  int steps = 3000;
  std::string cache = "build/cache", config = "config/estimator.yaml";
  bool config_given = false;
  bool with_motion = false;
  std::vector<int> counts = {1000, 10000, 100000};
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--steps") && i + 1 < argc) steps = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--particles") && i + 1 < argc) {
      const int n = std::atoi(argv[++i]);
      if (n < 1) {
        std::fprintf(stderr, "cfid-bench-filter: --particles %s: must be a positive count\n",
                     argv[i]);
        return 2;
      }
      counts = {n};
    }
    else if (!std::strcmp(argv[i], "--config") && i + 1 < argc) config = argv[++i], config_given = true;
    else if (!std::strcmp(argv[i], "--cache-dir") && i + 1 < argc) cache = argv[++i];
    else if (!std::strcmp(argv[i], "--motion")) with_motion = true;
    else inputs.push_back(argv[i]);
  }
  if (inputs.empty() && fs::is_directory("config/tasks")) {
    for (const auto& e : fs::directory_iterator("config/tasks"))
      if (e.path().extension() == ".yaml") inputs.push_back(e.path().string());
    std::sort(inputs.begin(), inputs.end());
  }
  if (inputs.empty()) {
    std::fprintf(stderr, "cfid-bench-filter: no models (run from the repository, or pass MODEL.cfm / TASK.yaml)\n");
    return 2;
  }
  try {
    // Without the default config file (run from elsewhere), the built-in defaults; a --config
    // that cannot be read is an error.
    const filter::FilterParams params = config_given || fs::exists(config)
                                            ? filter::load_filter_params(config)
                                            : filter::FilterParams{};
    for (const auto& in : inputs) {
      const bool is_task = fs::path(in).extension() == ".yaml";
      const model::Model m = is_task ? model::load_or_build_model(in, cache, nullptr) : model::load_model(in);
      bench(fs::path(in).stem().string(), m, std::max(100, steps), params, counts, with_motion);
    }
  } catch (const Error& e) {
    std::fprintf(stderr, "cfid-bench-filter: %s\n", e.what());
    return e.what() && dynamic_cast<const InputError*>(&e) ? 2 : 1;
  }
  return 0;
}
