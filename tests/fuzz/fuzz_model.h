// The bundled 2D model (config/tasks/rect_corner_2d.yaml), built once per harness process:
// what plans and CF_PATH messages are checked against.
#pragma once

#include <string>

#include "estimator/model/model.h"
#include "estimator/model/model_builder.h"
#include "estimator/model/model_file.h"
#include "estimator/model/task.h"

namespace cfid::fuzz {

inline const model::Model& rect_model() {
  static model::Model m = [] {
    model::Model built = model::build_model(
        model::load_task(std::string(CFID_SOURCE_DIR) + "/config/tasks/rect_corner_2d.yaml"), {});
    model::encode_model_file(built);  // sets the content hash
    return built;
  }();
  return m;
}

}  // namespace cfid::fuzz
