#include "estimator/filter/model_cache.h"

#include <cstdlib>
#include <filesystem>

#include "common/atomic_file.h"
#include "common/errors.h"
#include "common/sha256.h"
#include "estimator/model/model_file.h"
#include "estimator/model/task.h"
#ifdef CFID_HAVE_MODEL_BUILDER
#include "estimator/model/model_builder.h"
#endif

namespace cfid::filter {

namespace fs = std::filesystem;

std::string default_model_cache_dir() {
  if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x) return std::string(x) + "/cfid";
  if (const char* h = std::getenv("HOME"); h && *h) return std::string(h) + "/.cache/cfid";
  return "build/cache";
}

bool have_model_builder() {
#ifdef CFID_HAVE_MODEL_BUILDER
  return true;
#else
  return false;
#endif
}

model::Model load_or_build_model(const std::string& task_path, const std::string& cache_dir,
                                 const std::function<void(const std::string&)>& progress,
                                 const std::function<void(const std::string&, long, long)>& stage) {
  const model::Task task = model::load_task(task_path);  // validates, names the errors
#ifndef CFID_HAVE_MODEL_BUILDER
  (void)cache_dir;
  (void)progress;
  (void)stage;
  throw InputError(task_path + ": cannot build a model: this build has no model builder "
                   "(estimator/model/model_builder.cc); build one elsewhere and pass --model");
#else
  model::BuildParams params;
  std::string key_text = "cfid-model-cache/1\nformat " + std::to_string(model::kModelFormatVersion) +
                         "\nbuilder " + std::to_string(model::kModelBuilderVersion) +
                         "\ntask " + sha256_hex(read_file(task_path));
  if (!task.a.mesh_path.empty()) key_text += "\nmesh_a " + sha256_hex(read_file(task.a.mesh_path));
  if (!task.b.mesh_path.empty()) key_text += "\nmesh_b " + sha256_hex(read_file(task.b.mesh_path));
  if (!task.a.octomap_path.empty())
    key_text += "\noctomap " + sha256_hex(read_file(task.a.octomap_path));
  key_text += "\nparams " + std::to_string(params.poses_per_cf) + " " +
              std::to_string(params.search_samples) + " " + std::to_string(params.voxel_size) +
              " " + std::to_string(params.pose_neighbours) + " " + std::to_string(params.seed);
  const std::string dir = cache_dir.empty() ? default_model_cache_dir() : cache_dir;
  const std::string path = dir + "/" + task.name + "-" + sha256_hex(key_text).substr(0, 16) + ".cfm";
  auto say = [&](const std::string& line) {
    if (progress) progress(line);
  };
  std::error_code ec;
  if (fs::exists(path, ec)) {
    try {
      model::Model m = model::load_model(path);
      say("model cache: " + path);
      return m;
    } catch (const Error& e) {
      say(std::string("model cache: rebuilding (") + e.what() + ")");
    }
  }
  model::Model m = model::build_model(task, params, progress ? model::ProgressFn(progress)
                                                             : model::ProgressFn(),
                                      stage);
  fs::create_directories(dir, ec);
  try {
    model::save_model(m, path);
    say("model cache: stored " + path);
  } catch (const Error& e) {
    say(std::string("model cache: not stored (") + e.what() + ")");
  }
  return m;
#endif
}

}  // namespace cfid::filter
