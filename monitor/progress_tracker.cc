#include "monitor/progress_tracker.h"

#include <cmath>

#include "common/errors.h"

namespace cfid::monitor {

void validate(const TrackerParams& p) {
  const std::pair<const char*, double> values[] = {
      {"leave_after_s", p.leave_after_s}, {"advance_after_s", p.advance_after_s},
      {"tolerance", p.tolerance},         {"tolerance_rel", p.tolerance_rel},
      {"contact_force", p.contact_force}, {"belief_timeout_s", p.belief_timeout_s}};
  for (const auto& [name, v] : values)
    if (!std::isfinite(v) || v < 0)
      throw InputError(std::string(name) + " " + std::to_string(v) + ": must be a finite number >= 0");
  if (!(std::isfinite(p.units.force) && p.units.force > 0 && std::isfinite(p.units.torque) && p.units.torque > 0))
    throw InputError("units " + std::to_string(p.units.force) + " N, " + std::to_string(p.units.torque) +
                     " N m: must be finite numbers > 0");
}

ProgressTracker::ProgressTracker(const plan::PlanGuards& guards, const TrackerParams& params)
    : guards_(guards), params_(params) {
  validate(params);
  if (guards.n_steps() == 0) throw InputError("the plan has no steps: nothing to follow");
  for (int i = 0; i < guards.n_steps(); ++i)
    if (guards.step(i).cf_index < 0)
      throw InputError("step " + std::to_string(i) + " (" + guards.step(i).cf + "): no CF index (guards need the model)");
}

void ProgressTracker::on_belief(double t_s, int most_likely) {
  have_belief_ = true;
  belief_t_ = t_s;
  belief_cf_ = most_likely;
}

Observed ProgressTracker::from_guards(const Wrench& w, double norm, int& observed_cf) {
  observed_cf = -1;
  if (w.head<3>().norm() < params_.contact_force) return Observed::kNone;
  const double tol = params_.tolerance + params_.tolerance_rel * norm;
  const int step = progress_.step;
  const int next = step + 1 < guards_.n_steps() ? step + 1 : -1;
  const bool in_current = step >= 0 && guards_.check(step, w, tol).inside;
  const bool in_next = next >= 0 && guards_.check(next, w, tol).inside;
  Observed o = Observed::kOther;
  if (in_current && in_next)
    o = guards_.step(next).cone.rank() < guards_.step(step).cone.rank() ? Observed::kNext : Observed::kCurrent;
  else if (in_current)
    o = Observed::kCurrent;
  else if (in_next)
    o = Observed::kNext;
  if (o == Observed::kCurrent) observed_cf = guards_.step(step).cf_index;
  if (o == Observed::kNext) observed_cf = guards_.step(next).cf_index;
  return o;
}

const Progress& ProgressTracker::on_wrench(double t_s, const Wrench& w) {
  if (!w.allFinite()) throw InputError("wrench with NaN or infinite components");
  Progress& p = progress_;
  p.t = t_s;
  p.advanced = false;
  p.left_now = false;
  double coords[6];
  plan::to_guard_coordinates(w, guards_.dim(), coords);
  // |w| in the guards' units.
  double norm2 = 0;
  for (int j = 0; j < guards_.dim(); ++j) {
    const bool torque = guards_.dim() == 3 ? j == 2 : j >= 3;
    const double u = coords[j] / (torque ? params_.units.torque : params_.units.force);
    norm2 += u * u;
  }
  const double norm = std::sqrt(norm2);
  const double tol = params_.tolerance + params_.tolerance_rel * norm;
  p.in_contact = w.head<3>().norm() >= params_.contact_force;
  p.guard = guards_.check(p.step < 0 ? 0 : p.step, coords, tol);
  if (p.state == ExecutionState::kLeft) return p;  // latched

  p.from_beliefs = have_belief_ && t_s - belief_t_ <= params_.belief_timeout_s && belief_t_ - t_s <= params_.belief_timeout_s;
  const int next = p.step + 1 < guards_.n_steps() ? p.step + 1 : -1;
  if (p.from_beliefs) {
    p.observed_cf = belief_cf_;
    if (belief_cf_ < 0)
      p.observed = Observed::kNone;
    else if (p.step >= 0 && belief_cf_ == guards_.step(p.step).cf_index)
      p.observed = Observed::kCurrent;
    else if (next >= 0 && belief_cf_ == guards_.step(next).cf_index)
      p.observed = Observed::kNext;
    else
      p.observed = Observed::kOther;
  } else {
    p.observed = from_guards(w, norm, p.observed_cf);
  }

  if (p.observed == Observed::kNext) {
    if (next_since_ < 0) next_since_ = t_s;
  } else {
    next_since_ = -1;
  }
  if (p.observed == Observed::kOther) {
    if (other_since_ < 0) other_since_ = t_s;
  } else {
    other_since_ = -1;
  }
  p.off_plan_s = other_since_ < 0 ? 0 : t_s - other_since_;
  if (next_since_ >= 0 && t_s - next_since_ >= params_.advance_after_s) {
    ++p.step;
    p.state = ExecutionState::kInStep;
    p.advanced = true;
    next_since_ = -1;
    p.observed = Observed::kCurrent;
    p.guard = guards_.check(p.step, coords, tol);
  } else if (other_since_ >= 0 && p.off_plan_s >= params_.leave_after_s) {
    p.state = ExecutionState::kLeft;
    p.left_step = p.step;
    p.left_now = true;
  }
  return p;
}

const char* observed_name(Observed o) {
  switch (o) {
    case Observed::kNone: return "none";
    case Observed::kCurrent: return "current";
    case Observed::kNext: return "next";
    case Observed::kOther: return "other";
  }
  return "?";
}

const char* state_name(ExecutionState s) {
  switch (s) {
    case ExecutionState::kNotStarted: return "not started";
    case ExecutionState::kInStep: return "in step";
    case ExecutionState::kLeft: return "left";
  }
  return "?";
}

}  // namespace cfid::monitor
