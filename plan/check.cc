#include "plan/check.h"

namespace cfid::plan {

std::vector<std::string> check_plan(const Plan& plan, const model::Model& model,
                                    double no_contact_gap_s) {
  std::vector<std::string> problems;
  if (!plan.model_hash.empty() && plan.model_hash != model.hash)
    problems.push_back("plan is for model " + plan.model_hash + ", not " + model.hash);
  if (!plan.task.empty() && plan.task != model.task.name)
    problems.push_back("plan is for task '" + plan.task + "', the model's is '" + model.task.name + "'");
  // The last step whose CF the model knows.
  int prev_cf = -1;
  double prev_end = 0;
  for (size_t i = 0; i < plan.steps.size(); ++i) {
    const Step& s = plan.steps[i];
    const std::string where = "step " + std::to_string(i) + " (" + s.cf + ")";
    const int cf = model.find_cf(s.cf);
    if (cf < 0) {
      problems.push_back(where + ": no CF of that name in the model");
      continue;
    }
    if (!s.contacts.empty() && s.contacts != model.cfs[cf].contacts)
      problems.push_back(where + ": contacts differ from the CF's principal contacts");
    if (!(s.t_end >= s.t_start)) problems.push_back(where + ": t_end before t_start");
    double after = s.t_start;
    for (const auto& [g0, g1] : s.gaps) {
      if (!(g0 >= after && g1 >= g0 && g1 <= s.t_end))
        problems.push_back(where + ": gap [" + std::to_string(g0) + ", " + std::to_string(g1) +
                           "] is not inside the step, after the previous gap");
      after = g1;
    }
    if (prev_cf >= 0) {
      if (s.t_start < prev_end) problems.push_back(where + ": starts before the previous step ends");
      if (prev_cf == cf) problems.push_back(where + ": same CF as the previous step");
      const bool through_no_contact = s.t_start - prev_end > no_contact_gap_s;
      if (prev_cf != cf && !through_no_contact && !model.are_neighbours(prev_cf, cf))
        problems.push_back(where + ": " + model.cfs[prev_cf].name + " -> " + s.cf +
                           " is not a graph edge and does not pass through no contact");
    }
    prev_cf = cf;
    prev_end = s.t_end;
  }
  return problems;
}

}  // namespace cfid::plan
