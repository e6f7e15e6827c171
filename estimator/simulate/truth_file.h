// truth.json (`cfid-truth/1`, docs/formats.md) of a simulated demonstration: the requested and
// the labelled sequence, the label runs, the bias.
#pragma once

#include <string>

#include "estimator/model/model.h"
#include "estimator/simulate/simulate.h"

namespace cfid::simulate {

std::string format_truth_json(const SimulatedDemo& demo, const model::Model& model,
                              const std::string& demo_name, const std::string& csv_name,
                              const std::string& labels_name);

}  // namespace cfid::simulate
