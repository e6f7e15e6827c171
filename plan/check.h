// `cfid plan check`, and what an executor checks before it runs a plan: the plan against the
// model it names.
#pragma once

#include <string>
#include <vector>

#include "estimator/model/model.h"
#include "plan/plan_file.h"

namespace cfid::plan {

// What an executor can trust: bounds on the numbers of a plan (and of a CF_PATH step, which
// the exporter checks with the same functions before it makes a plan of it).
constexpr double kMaxAbsTime = 1e10;     // s: the epoch clock until the year 2286
constexpr double kMaxAbsWrench = 1e6;    // N and N m: far beyond any F/T sensor's range
constexpr double kMaxAbsFacet = 1e6;     // entries of a guard's facets and complement

// "" when the step's numbers are usable, else what is wrong: a time, confidence or mean
// wrench that is NaN or infinite, a time beyond kMaxAbsTime, t_end before t_start, a
// confidence outside [0, 1], a mean wrench component beyond kMaxAbsWrench.
std::string step_value_problem(double t_start, double t_end, double confidence,
                               const double wrench_mean[6]);
// "" when `s` holds no control bytes (below 0x20, or 0x7f), else which byte where.
std::string control_byte_problem(const std::string& s);

// Problems of a plan against a model (empty when it is valid): unknown CF names, contacts that
// differ from the CF's, gaps outside their step, transitions that are neither graph edges nor
// pass through no contact (a pause between the steps longer than no_contact_gap_s), times that
// do not increase, two consecutive steps of the same CF, a model hash or task that is not the
// model's; numbers an executor cannot trust (step_value_problem, gaps and guards that are not
// finite or absurdly large), control bytes in any string; and each step's guard against the
// model: its cf_index must be the step's CF, its dim the model's wrench dimension, its facets
// and complement the CF's resulting cone (to the plan's 6 significant digits).
std::vector<std::string> check_plan(const Plan& plan, const model::Model& model,
                                    double no_contact_gap_s = 0.0015);

}  // namespace cfid::plan
