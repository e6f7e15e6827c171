// Models built on the fly from task files (`cfid identify --task`, `cfid eval
// --task-per-demo`, the benchmarks), cached by content: the key is the SHA-256 of the task
// file, the files it names (mesh, octomap), the build params and the model format version.
// A cached file that fails to load is rebuilt.
#pragma once

#include <functional>
#include <string>

#include "estimator/model/model.h"

namespace cfid::filter {

// $XDG_CACHE_HOME/cfid, else $HOME/.cache/cfid, else ./build/cache.
std::string default_model_cache_dir();

// True when this tree has the model builder (estimator/model/model_builder.cc).
bool have_model_builder();

// Loads TASK.yaml's model from `cache_dir` (default_model_cache_dir() when empty) or builds
// and stores it there. Throws cfid::InputError for a bad task file or when the tree has no
// model builder. `progress` gets the builder's stage lines and "model cache: ..." lines,
// `stage` (optional) the builder's progress within stages (estimator/model/progress.h).
model::Model load_or_build_model(
    const std::string& task_path, const std::string& cache_dir,
    const std::function<void(const std::string&)>& progress,
    const std::function<void(const std::string&, long, long)>& stage = {});

}  // namespace cfid::filter
