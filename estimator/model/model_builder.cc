#include "estimator/model/model_builder.h"

#include "common/parallel_for.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <ctime>
#include <exception>
#include <numeric>
#include <thread>

#include <Eigen/Geometry>

#include "common/demand.h"
#include "common/errors.h"
#include "estimator/model/cf_enumeration.h"
#include "estimator/model/cone_facets.h"
#include "estimator/model/similarity.h"
#include "estimator/model/voxmap_pointshell.h"
#include "estimator/model/wrench_space.h"

namespace cfid::model {

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// CPU seconds of the whole process (every thread): beside the wall time it tells, on a shared
// machine, what a stage costs.
double process_cpu() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

std::string fmt(const char* format, ...) __attribute__((format(printf, 1, 2)));
std::string fmt(const char* format, ...) {
  char buf[512];
  va_list args;
  va_start(args, format);
  std::vsnprintf(buf, sizeof buf, format, args);
  va_end(args);
  return buf;
}

// Links each pose sample of a CF to its k nearest others (symmetrised), so the filter's pose
// index can random-walk through nearby poses instead of jumping across the CF.
void link_pose_neighbours(const Task& task, int k, ContactFormation& cf) {
  const int n = static_cast<int>(cf.poses.size());
  const double radius = body_radius(task);
  std::vector<std::vector<int>> links(n);
  for (int i = 0; i < n; ++i) {
    std::vector<std::pair<double, int>> d;
    for (int j = 0; j < n; ++j)
      if (j != i) d.emplace_back(pose_distance(task, radius, cf.poses[i].pose, cf.poses[j].pose), j);
    std::sort(d.begin(), d.end());
    for (int m = 0; m < std::min<int>(k, static_cast<int>(d.size())); ++m) {
      links[i].push_back(d[m].second);
      links[d[m].second].push_back(i);
    }
  }
  for (int i = 0; i < n; ++i) {
    auto& l = links[i];
    std::sort(l.begin(), l.end());
    l.erase(std::unique(l.begin(), l.end()), l.end());
    cf.poses[i].neighbours = l;
  }
}

// A stage's wall and CPU clocks, for its line of progress.
struct StageClock {
  Clock::time_point t0 = Clock::now();
  double c0 = process_cpu();
  double seconds() const { return seconds_since(t0); }
  double cpu() const { return process_cpu() - c0; }
};

void say(const ProgressFn& progress, const std::string& line) {
  if (progress) progress(line);
}

// 1. Which CFs B can reach, the graph, and pose samples per CF (FCL).
CfGraph enumerate_stage(const Task& task, const BuildParams& params, const ProgressFn& progress,
                        const StageFn& stage) {
  const StageClock clock;
  EnumerationParams ep;
  ep.poses_per_cf = params.poses_per_cf > 0 ? params.poses_per_cf : (task.dim == 2 ? 96 : 24);
  ep.search_samples = params.search_samples;
  ep.seed = params.seed;
  ep.progress = stage;
  CfGraph graph = enumerate_contact_formations(task, ep);
  if (graph.cfs.empty()) {
    throw InputError((task.path.empty() ? task.name : task.path) +
                     ": no contact formation is reachable within pose_limits");
  }
  say(progress, fmt("enumerate: %zu CFs, %zu edges (%.2f s, cpu %.2f s)", graph.cfs.size(),
                    graph.edges.size(), clock.seconds(), clock.cpu()));
  return graph;
}

// 2. Contacts of every pose sample by voxmap-pointshell (OctoMap), and the CFs' neighbour
// lists from the graph's edges; returns the number of pose samples kept.
size_t contacts_stage(const Task& task, const BuildParams& params, const CfGraph& graph,
                      const ProgressFn& progress, const StageFn& stage, Model& model) {
  const StageClock voxmap_clock;
  const double voxel = params.voxel_size > 0 ? params.voxel_size : task.voxel_size;
  VoxmapPointshell vps(task, voxel);
  say(progress, fmt("voxmap: voxel %.2f mm, %zu shell points (%.2f s, cpu %.2f s)", 1e3 * vps.voxel_size(),
                    vps.shell_points(), voxmap_clock.seconds(), voxmap_clock.cpu()));

  const StageClock clock;
  size_t n_poses = 0, n_points = 0, n_dropped = 0;
  model.cfs.resize(graph.cfs.size());
  {
    StageCounter counter(stage, "contacts", static_cast<long>(graph.cfs.size()));
    for (size_t i = 0; i < graph.cfs.size(); ++i) {
      counter.add();
      const EnumeratedCf& e = graph.cfs[i];
      ContactFormation& cf = model.cfs[i];
      cf.name = e.name;
      cf.contacts = e.contacts;
      for (const Pose& pose : e.poses) {
        PoseSample sample;
        sample.pose = pose;
        sample.contacts = vps.contacts(pose, cf.contacts);
        // A pose whose voxel contacts miss one of its principal contacts would give a cone of
        // another CF: drop it rather than mislabel wrenches.
        std::vector<bool> seen(cf.contacts.size(), false);
        for (const auto& c : sample.contacts)
          if (c.principal >= 0 && c.principal < static_cast<int>(seen.size())) seen[c.principal] = true;
        if (std::find(seen.begin(), seen.end(), false) != seen.end()) {
          ++n_dropped;
          continue;
        }
        n_points += sample.contacts.size();
        cf.poses.push_back(std::move(sample));
      }
      if (cf.poses.empty()) {
        throw Error("build: voxmap-pointshell found no complete contact set for any pose of CF '" +
                    cf.name + "' (voxel " + std::to_string(vps.voxel_size()) +
                    " m: try a smaller voxel_size)");
      }
      n_poses += cf.poses.size();
    }
  }
  for (const auto& [a, b] : graph.edges) {
    CFID_DEMAND(a >= 0 && b >= 0 && a < model.n_cf() && b < model.n_cf() && a != b);
    model.cfs[a].neighbours.push_back(b);
    model.cfs[b].neighbours.push_back(a);
  }
  for (auto& cf : model.cfs) {
    std::sort(cf.neighbours.begin(), cf.neighbours.end());
    cf.neighbours.erase(std::unique(cf.neighbours.begin(), cf.neighbours.end()), cf.neighbours.end());
  }
  say(progress, fmt("contacts: %zu poses, %zu contact points, %zu poses dropped (%.2f s, cpu %.2f s)",
                    n_poses, n_points, n_dropped, clock.seconds(), clock.cpu()));
  return n_poses;
}

// 3. Wrench cones per pose and per CF, in generator and facet form (qhull), and the pose
// samples' neighbour links. Every pose cone and every CF's resulting cone is one independent
// qhull job (libqhull_r is reentrant): one queue over all of them on every core, costliest
// first (a job's cost grows with its contact points; a resulting cone has its CF's distinct
// points).
void cones_stage(const Task& task, const BuildParams& params, size_t n_poses, const ProgressFn& progress,
                 const StageFn& stage, Model& model) {
  const StageClock clock;
  const WrenchSpaceParams cone_params;
  model.facet_cone_sides = cone_params.facet_cone_sides;
  struct Job {
    int cf, pose;  // pose -1: the CF's resulting cone
    size_t points;
  };
  std::vector<Job> jobs;
  for (int i = 0; i < model.n_cf(); ++i) {
    size_t all = 0;
    for (int p = 0; p < static_cast<int>(model.cfs[i].poses.size()); ++p) {
      const size_t k = model.cfs[i].poses[p].contacts.size();
      jobs.push_back({i, p, k});
      all += k;
    }
    jobs.push_back({i, -1, all});
  }
  std::vector<int> order(jobs.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return jobs[a].points > jobs[b].points; });
  // Work units for the time left: a job's qhull input grows with its points.
  long units = 0;
  for (const Job& j : jobs) units += static_cast<long>(j.points) + 1;
  {
    StageCounter counter(stage, "cones", units);
    parallel_for_queued(order, build_threads(), [&](int j, int) {
      ContactFormation& cf = model.cfs[static_cast<size_t>(jobs[j].cf)];
      if (jobs[j].pose >= 0) {
        PoseSample& p = cf.poses[static_cast<size_t>(jobs[j].pose)];
        p.cone = pose_wrench_cone(p.contacts, task, cone_params);
      } else {
        ResultingCone rc = resulting_cone(cf, task, cone_params);
        cf.resulting_cone = std::move(rc.cone);
        cf.phi_res = rc.phi_res;
        cf.omega_ratio = rc.omega_ratio;
      }
      counter.add(static_cast<long>(jobs[j].points) + 1);
    });
  }
  size_t max_facets = 0, sum_facets = 0;
  for (auto& cf : model.cfs) {
    for (const auto& p : cf.poses) {
      max_facets = std::max<size_t>(max_facets, p.cone.facets.rows());
      sum_facets += p.cone.facets.rows();
    }
    link_pose_neighbours(task, params.pose_neighbours, cf);
  }
  say(progress, fmt("cones: %zu pose cones, facets mean %.1f max %zu (%.2f s, cpu %.2f s)", n_poses,
                    n_poses ? double(sum_facets) / n_poses : 0.0, max_facets, clock.seconds(), clock.cpu()));
}

// 4. Similarity between neighbouring CFs. 3D graphs reach hundreds of CFs and thousands of
// edges: the sampled 6-D intersections (similarity.h) are cut to keep a build within minutes;
// 2D is exact anyway.
void similarity_stage(const Task& task, const BuildParams& params, const ProgressFn& progress,
                      const StageFn& stage, Model& model) {
  const StageClock clock;
  SimilarityParams sp;
  if (task.dim == 3) {
    sp.intersection_samples = params.similarity_samples;
    sp.hull_cone_sides = params.hull_cone_sides;
  }
  SimilarityReport report;
  Similarity sim = compute_similarity(model.cfs, task, sp, &report, stage);
  model.gamma_f = std::move(sim.gamma_f);
  model.gamma = std::move(sim.gamma);
  model.gamma_iou = std::move(sim.gamma_iou);
  say(progress, fmt("similarity: %d pairs, %d degenerate hulls (force %.2f s, hulls %.2f s, pairs %.2f s, "
                    "cpu %.2f s)",
                    report.pairs, report.degenerate_hulls, report.seconds_force, report.seconds_hulls,
                    report.seconds_pairs, clock.cpu()));
}

}  // namespace

bool similarity_on(SimilarityMode mode, int dim) {
  return mode == SimilarityMode::kOn || (mode == SimilarityMode::kAuto && dim == 2);
}

Model build_model(const Task& task, const BuildParams& params, const ProgressFn& progress,
                  const StageFn& stage) {
  if (params.poses_per_cf < 0) throw InputError("build: poses_per_cf must be >= 0 (0: by dim)");
  if (params.pose_neighbours < 0) throw InputError("build: pose_neighbours must be >= 0");
  if (params.voxel_size < 0) throw InputError("build: voxel_size must be >= 0");

  const StageClock clock;
  Model model;
  model.task = task;
  const CfGraph graph = enumerate_stage(task, params, progress, stage);
  const size_t n_poses = contacts_stage(task, params, graph, progress, stage, model);
  cones_stage(task, params, n_poses, progress, stage, model);
  if (similarity_on(params.similarity, task.dim))
    similarity_stage(task, params, progress, stage, model);
  else
    say(progress, "similarity: not computed (only the paper decoder uses it; build with --similarity on)");
  say(progress, fmt("model: %d CFs built in %.2f s (cpu %.2f s)", model.n_cf(), clock.seconds(), clock.cpu()));
  return model;
}

}  // namespace cfid::model
