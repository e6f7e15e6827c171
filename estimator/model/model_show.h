// Human- and machine-readable views of a Model: `cfid model show`.
#pragma once

#include <string>

#include "estimator/model/model.h"

namespace cfid::model {

// Summary: task, CFs with their contacts, neighbours, similarities, phi_res / Omega ratios.
std::string model_summary(const Model& model);

// Graphviz drawing of the CF graph, edges shaded by similarity (darker = more similar),
// like the paper's Fig. 5. `use_torque`: shade by gamma (force-torque), else gamma_f.
std::string model_dot(const Model& model, bool use_torque = true);

// The same content for other programs: CFs in index order (name, principal contacts,
// neighbours, pose count, phi_res, omega_ratio), gamma_f, gamma, gamma_iou, the content hash.
std::string model_json(const Model& model);

// Escapes a string for a JSON string literal (with the quotes).
std::string json_string(const std::string& s);

}  // namespace cfid::model
