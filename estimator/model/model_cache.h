// Models built on the fly from task files (`cfid identify --task`, `cfid eval
// --task-per-demo`, `cfid model build --cache-dir`, the benchmarks), cached by content: the key
// is the SHA-256 of the task file, the files it names (mesh, octomap), the build params, the
// model format version and the builder version. A cached file that fails to load is rebuilt.
#pragma once

#include <functional>
#include <string>

#include "estimator/model/model.h"
#include "estimator/model/model_builder.h"

namespace cfid::model {

// $XDG_CACHE_HOME/cfid, else $HOME/.cache/cfid, else ./build/cache.
std::string default_model_cache_dir();

// Loads TASK.yaml's model from `cache_dir` (default_model_cache_dir() when empty) or builds
// and stores it there. Throws cfid::InputError for a bad task file. `progress` gets the
// builder's stage lines and "model cache: ..." lines.
// `stage` gets the builder's progress within its stages (model_builder.h StageFn).
// `similarity`: whether the model carries the similarity index (model_builder.h); models
// with and without it are cached apart.
Model load_or_build_model(const std::string& task_path, const std::string& cache_dir,
                          const std::function<void(const std::string&)>& progress,
                          const std::function<void(const std::string&, long, long)>& stage = {},
                          SimilarityMode similarity = SimilarityMode::kAuto);

}  // namespace cfid::model
