// The bundled 2D model (config/tasks/rect_corner_2d.yaml), what plans and CF_PATH messages are
// checked against. make_seeds builds it and writes its payload into fuzz_model_file's corpus;
// the harnesses load that payload (a fraction of the build's time under the sanitizers).
#pragma once

#include <cstdint>
#include <fstream>
#include <sstream>
#include <string>

#include "common/sha256.h"
#include "estimator/model/model.h"
#include "estimator/model/model_builder.h"
#include "estimator/model/model_file.h"
#include "estimator/model/task.h"

namespace cfid::fuzz {

// A model file image around `payload`: magic, version, byte order, size, SHA-256.
inline std::string wrap_model_payload(const std::string& payload) {
  std::string f("CFIDMDL\0", 8);
  auto put = [&](uint64_t v, int n) {
    for (int i = 0; i < n; ++i) f.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
  };
  put(model::kModelFormatVersion, 4);
  put(0x01020304u, 4);
  put(payload.size(), 8);
  const std::string hex = sha256_hex(payload);
  for (int i = 0; i < 32; ++i) f.push_back(static_cast<char>(std::stoi(hex.substr(2 * i, 2), nullptr, 16)));
  return f + payload;
}

inline model::Model build_rect_model() {
  model::Model built = model::build_model(
      model::load_task(std::string(CFID_SOURCE_DIR) + "/config/tasks/rect_corner_2d.yaml"), {});
  model::encode_model_file(built);  // sets the content hash
  return built;
}

inline const model::Model& rect_model() {
  static model::Model m = [] {
    const std::string path =
        std::string(CFID_SOURCE_DIR) + "/tests/fuzz/corpus/fuzz_model_file/rect_corner_2d.payload";
    std::ifstream in(path, std::ios::binary);
    if (!in) return build_rect_model();
    std::ostringstream bytes;
    bytes << in.rdbuf();
    return model::decode_model_file(wrap_model_payload(bytes.str()), path);
  }();
  return m;
}

}  // namespace cfid::fuzz
