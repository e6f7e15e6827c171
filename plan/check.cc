#include "plan/check.h"

#include <cmath>
#include <cstdio>

namespace cfid::plan {

namespace {

std::string num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

// A matrix of a guard against the model's (as written: %.6g, so relative 1e-5).
std::string matrix_problem(const Eigen::MatrixXd& plan, const Eigen::MatrixXd& model, const char* what) {
  if (!plan.allFinite()) return std::string(what) + " hold NaN or infinite values";
  if (plan.size() > 0 && plan.cwiseAbs().maxCoeff() > kMaxAbsFacet)
    return std::string(what) + " hold values beyond " + num(kMaxAbsFacet);
  const Eigen::Index model_rows = model.size() == 0 ? 0 : model.rows();
  if (plan.rows() != model_rows)
    return std::string(what) + ": " + std::to_string(plan.rows()) + " rows, the CF's cone has " +
           std::to_string(model_rows);
  if (plan.rows() == 0) return "";
  if (plan.cols() != model.cols())
    return std::string(what) + ": " + std::to_string(plan.cols()) + " columns, the model's have " +
           std::to_string(model.cols());
  for (Eigen::Index i = 0; i < plan.rows(); ++i)
    for (Eigen::Index j = 0; j < plan.cols(); ++j)
      if (std::abs(plan(i, j) - model(i, j)) > 1e-5 * std::max(1.0, std::abs(model(i, j))))
        return std::string(what) + " row " + std::to_string(i) + " differs from the CF's cone in the model";
  return "";
}

}  // namespace

std::string step_value_problem(double t_start, double t_end, double confidence,
                               const double wrench_mean[6]) {
  if (!std::isfinite(t_start) || !std::isfinite(t_end)) return "t_start or t_end is NaN or infinite";
  if (std::abs(t_start) > kMaxAbsTime || std::abs(t_end) > kMaxAbsTime)
    return "t_start or t_end beyond " + num(kMaxAbsTime) + " s";
  if (t_end < t_start) return "t_end " + num(t_end) + " before t_start " + num(t_start);
  if (!std::isfinite(confidence)) return "confidence is NaN or infinite";
  if (confidence < 0 || confidence > 1) return "confidence " + num(confidence) + " outside [0, 1]";
  for (int k = 0; k < 6; ++k) {
    if (!std::isfinite(wrench_mean[k])) return "wrench_mean[" + std::to_string(k) + "] is NaN or infinite";
    if (std::abs(wrench_mean[k]) > kMaxAbsWrench)
      return "wrench_mean[" + std::to_string(k) + "] " + num(wrench_mean[k]) + " beyond " + num(kMaxAbsWrench);
  }
  return "";
}

std::string control_byte_problem(const std::string& s) {
  for (size_t i = 0; i < s.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    if (c < 0x20 || c == 0x7f) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "control byte 0x%02x at offset %zu", c, i);
      return buf;
    }
  }
  return "";
}

std::vector<std::string> check_plan(const Plan& plan, const model::Model& model,
                                    double no_contact_gap_s) {
  std::vector<std::string> problems;
  const std::pair<const char*, const std::string*> header[] = {
      {"task", &plan.task}, {"model", &plan.model_hash}, {"source", &plan.source},
      {"created", &plan.created}, {"method", &plan.method}, {"truncated", &plan.truncated}};
  for (const auto& [key, value] : header)
    if (std::string p = control_byte_problem(*value); !p.empty()) problems.push_back(std::string(key) + ": " + p);
  if (!plan.model_hash.empty() && plan.model_hash != model.hash)
    problems.push_back("plan is for model " + plan.model_hash + ", not " + model.hash);
  if (!plan.task.empty() && plan.task != model.task.name)
    problems.push_back("plan is for task '" + plan.task + "', the model's is '" + model.task.name + "'");
  // The last step whose CF the model knows.
  int prev_cf = -1;
  double prev_end = 0;
  for (size_t i = 0; i < plan.steps.size(); ++i) {
    const Step& s = plan.steps[i];
    const std::string cf_text = control_byte_problem(s.cf).empty() ? s.cf : "?";
    const std::string where = "step " + std::to_string(i) + " (" + cf_text + ")";
    if (std::string p = control_byte_problem(s.cf); !p.empty()) problems.push_back(where + ": cf: " + p);
    for (const auto& c : s.contacts)
      if (std::string p = control_byte_problem(c); !p.empty()) problems.push_back(where + ": contacts: " + p);
    const int cf = model.find_cf(s.cf);
    if (cf < 0) {
      problems.push_back(where + ": no CF of that name in the model");
      continue;
    }
    if (!s.contacts.empty() && s.contacts != model.cfs[cf].contacts)
      problems.push_back(where + ": contacts differ from the CF's principal contacts");
    const std::string values = step_value_problem(s.t_start, s.t_end, s.confidence, s.wrench_mean.data());
    if (!values.empty()) problems.push_back(where + ": " + values);
    double after = s.t_start;
    for (const auto& [g0, g1] : s.gaps) {
      if (!(g0 >= after && g1 >= g0 && g1 <= s.t_end))
        problems.push_back(where + ": gap [" + num(g0) + ", " + num(g1) +
                           "] is not inside the step, after the previous gap");
      after = g1;
    }
    if (s.guard.cf_index >= 0) {
      const std::string g = where + ": guard: ";
      if (s.guard.cf_index != cf)
        problems.push_back(g + "cf_index " + std::to_string(s.guard.cf_index) + " is not the step's CF (index " +
                           std::to_string(cf) + " in the model)");
      if (s.guard.dim != model.wrench_dim())
        problems.push_back(g + "dim " + std::to_string(s.guard.dim) + ", the model's wrench dimension is " +
                           std::to_string(model.wrench_dim()));
      if (!s.guard.facets_in_model && s.guard.cf_index == cf && s.guard.dim == model.wrench_dim()) {
        const model::WrenchCone& cone = model.cfs[cf].resulting_cone;
        if (std::string p = matrix_problem(s.guard.facets, cone.facets, "facets"); !p.empty()) problems.push_back(g + p);
        if (std::string p = matrix_problem(s.guard.complement, cone.complement, "complement"); !p.empty())
          problems.push_back(g + p);
      }
    }
    if (!values.empty()) {
      prev_cf = -1;  // times of this step are not to be compared with
      continue;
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
