#include "planner_export/make_plan.h"

#include <algorithm>

namespace cfid::planner_export {

plan::Plan make_plan(const model::Model& model, const std::vector<decode::DecodedStep>& steps,
                     const std::string& source, const std::string& method) {
  plan::Plan out;
  out.task = model.task.name;
  out.model_hash = model.hash;
  out.source = source;
  out.created = plan::utc_now_iso8601();
  out.method = method;
  double weight_last = 0;  // samples (or seconds) behind out.steps.back()
  for (const auto& s : steps) {
    const double weight = s.samples > 0 ? s.samples : std::max(s.t_end - s.t_start, 1e-6);
    if (!out.steps.empty() && out.steps.back().guard.cf_index == s.cf) {
      plan::Step& f = out.steps.back();
      const double a = weight_last / (weight_last + weight), b = 1 - a;
      f.gaps.emplace_back(f.t_end, s.t_start);
      f.t_end = s.t_end;
      f.confidence = a * f.confidence + b * s.confidence;
      f.wrench_mean = a * f.wrench_mean + b * s.wrench_mean;
      weight_last += weight;
      continue;
    }
    weight_last = weight;
    plan::Step f;
    const auto& cf = model.cfs.at(s.cf);
    f.cf = cf.name;
    f.contacts = cf.contacts;
    f.t_start = s.t_start;
    f.t_end = s.t_end;
    f.confidence = s.confidence;
    f.wrench_mean = s.wrench_mean;
    f.guard.cf_index = s.cf;
    f.guard.dim = model.wrench_dim();
    if (cf.resulting_cone.facets.rows() > plan::kMaxInlineFacets) {
      f.guard.facets_in_model = true;
    } else {
      f.guard.facets = cf.resulting_cone.facets;
      f.guard.complement = cf.resulting_cone.complement;
      if (f.guard.facets.rows() == 0) f.guard.facets.resize(0, f.guard.dim);
      if (f.guard.complement.rows() == 0) f.guard.complement.resize(0, f.guard.dim);
    }
    out.steps.push_back(std::move(f));
  }
  return out;
}

}  // namespace cfid::planner_export
