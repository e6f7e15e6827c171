// From a task to a Model: enumerate the CFs and graph, sample poses, find contacts by
// voxmap-pointshell, compute wrench cones and similarities. Offline, deterministic for a
// given task and params.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "estimator/model/model.h"
#include "estimator/model/progress.h"

namespace cfid::model {

// Changes whenever the builder's output for a task changes (model caches key on it).
constexpr int kModelBuilderVersion = 4;

// The similarity index (similarity.h) serves the paper decoder only. In 2D it is exact and
// cheap; in 3D its sampled 6-D hulls and intersections are two thirds of a build.
enum class SimilarityMode {
  kAuto,  // on in dim 2, off in dim 3
  kOn,
  kOff,
};
// Whether `mode` computes the similarity for a task of this dim.
bool similarity_on(SimilarityMode mode, int dim);

struct BuildParams {
  // n_x: pose samples per CF; 0: 96 in dim 2, 24 in dim 3. Dense enough in dim 2 that a CF's
  // poses come within a contact tolerance of its neighbours' (the filter lands CF changes on
  // poses that touch, filter_params.h landing_distance).
  int poses_per_cf = 0;
  int search_samples = 0;       // attempts per contact combination while enumerating; 0: by dim
  double voxel_size = 0;        // 0: the task's, else a default from the geometry's scale
  int pose_neighbours = 4;      // pose samples linked for the filter's random walk
  uint64_t seed = 1;
  int similarity_samples = 2000;  // dim 3: samples per hypervolume intersection (similarity.h)
  int hull_cone_sides = 4;        // dim 3: friction-cone sides of the hypervolumes
  SimilarityMode similarity = SimilarityMode::kAuto;  // off: the model's gamma matrices empty
};

// Called once per stage with a short line ("enumerate: 9 CFs, 16 edges (1.2 s)").
using ProgressFn = std::function<void(const std::string& line)>;

// `stage` (optional) gets each stage's progress (progress.h).
Model build_model(const Task& task, const BuildParams& params, const ProgressFn& progress = {},
                  const StageFn& stage = {});

}  // namespace cfid::model
