// `cfid plan check`, and what an executor checks before it runs a plan: the plan against the
// model it names.
#pragma once

#include <string>
#include <vector>

#include "estimator/model/model.h"
#include "plan/plan_file.h"

namespace cfid::plan {

// Problems of a plan against a model (empty when it is valid): unknown CF names, contacts that
// differ from the CF's, gaps outside their step, transitions that are neither graph edges nor
// pass through no contact (a pause between the steps longer than no_contact_gap_s), times that
// do not increase, two consecutive steps of the same CF, a model hash or task that is not the
// model's.
std::vector<std::string> check_plan(const Plan& plan, const model::Model& model,
                                    double no_contact_gap_s = 0.0015);

}  // namespace cfid::plan
