// A bundled task's model (config/tasks/NAME), built once per test binary through the model
// cache in the build folder.
#pragma once

#include <map>
#include <string>

#include "estimator/model/model_cache.h"
#include "tests/support/test_paths.h"

namespace cfid::test {

inline const model::Model& bundled_model(const std::string& task_file) {
  static std::map<std::string, model::Model> models;
  auto it = models.find(task_file);
  if (it == models.end())
    it = models.emplace(task_file, model::load_or_build_model(source_dir() + "/config/tasks/" + task_file,
                                                               build_dir() + "/cache", {}))
             .first;
  return it->second;
}

}  // namespace cfid::test
