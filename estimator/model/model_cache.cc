#include "estimator/model/model_cache.h"

#include <cstdlib>
#include <filesystem>

#include "common/atomic_file.h"
#include "common/errors.h"
#include "common/sha256.h"
#include "estimator/model/model_builder.h"
#include "estimator/model/model_file.h"
#include "estimator/model/task.h"

namespace cfid::model {

namespace fs = std::filesystem;

std::string default_model_cache_dir() {
  if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x) return std::string(x) + "/cfid";
  if (const char* h = std::getenv("HOME"); h && *h) return std::string(h) + "/.cache/cfid";
  return "build/cache";
}

Model load_or_build_model(const std::string& task_path, const std::string& cache_dir,
                          const std::function<void(const std::string&)>& progress,
                          const std::function<void(const std::string&, long, long)>& stage,
                          SimilarityMode similarity) {
  const Task task = load_task(task_path);  // validates, names the errors
  BuildParams params;
  params.similarity = similarity;
  std::string key_text = "cfid-model-cache/1\nformat " + std::to_string(kModelFormatVersion) +
                         "\nbuilder " + std::to_string(kModelBuilderVersion) +
                         "\ntask " + sha256_hex(read_file(task_path));
  if (!task.a.mesh_path.empty()) key_text += "\nmesh_a " + sha256_hex(read_file(task.a.mesh_path));
  if (!task.b.mesh_path.empty()) key_text += "\nmesh_b " + sha256_hex(read_file(task.b.mesh_path));
  if (!task.a.octomap_path.empty())
    key_text += "\noctomap " + sha256_hex(read_file(task.a.octomap_path));
  key_text += "\nparams " + std::to_string(params.poses_per_cf) + " " +
              std::to_string(params.search_samples) + " " + std::to_string(params.voxel_size) +
              " " + std::to_string(params.pose_neighbours) + " " + std::to_string(params.seed);
  // (Only a model without the index adds to the key: models with it keep their cache names.)
  if (!similarity_on(similarity, task.dim)) key_text += "\nno similarity";
  const std::string dir = cache_dir.empty() ? default_model_cache_dir() : cache_dir;
  const std::string path = dir + "/" + task.name + "-" + sha256_hex(key_text).substr(0, 16) + ".cfm";
  auto say = [&](const std::string& line) {
    if (progress) progress(line);
  };
  std::error_code ec;
  if (fs::exists(path, ec)) {
    try {
      Model m = load_model(path);
      say("model cache: " + path);
      return m;
    } catch (const Error& e) {
      say(std::string("model cache: rebuilding (") + e.what() + ")");
    }
  }
  Model m = build_model(task, params, progress ? ProgressFn(progress) : ProgressFn(), stage);
  fs::create_directories(dir, ec);
  try {
    save_model(m, path);
    say("model cache: stored " + path);
  } catch (const Error& e) {
    say(std::string("model cache: not stored (") + e.what() + ")");
  }
  return m;
}

}  // namespace cfid::model
