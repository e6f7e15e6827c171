// Decoded steps (the offline decoders', or a CF_PATH's) to a plan file's content, with the
// guards an executor needs from the model.
#pragma once

#include <string>
#include <vector>

#include "estimator/decode/decoder.h"
#include "estimator/model/model.h"
#include "plan/plan_file.h"

namespace cfid::planner_export {

// Consecutive steps of the same CF (separated by no contact or missing input) become one step
// with the gap in `gaps`; its confidence and mean wrench are the sample-weighted means of the
// parts. Each step's guard is its CF's resulting cone, inline up to plan::kMaxInlineFacets.
plan::Plan make_plan(const model::Model& model, const std::vector<decode::DecodedStep>& steps,
                     const std::string& source, const std::string& method);

}  // namespace cfid::planner_export
