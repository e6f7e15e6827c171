// Where an execution is in a plan: the step-advance and leave rules of cfid-monitor
// (docs/running.md), without LCM, so that they can be tested on their own.
//
// Per measured wrench, the tracker observes which of the plan's steps the execution is in:
// - from beliefs (a CF_BELIEF of the plan's model, at most belief_timeout_s older than the
//   wrench): the belief's most likely CF; no contact when it says so;
// - from guards alone (no such belief): no contact when |f| < contact_force; else among the
//   current step and the next the ones whose guard holds the wrench (plan/guard.h, in the
//   units `units`, with the tolerance tolerance + tolerance_rel |w|), of those the one whose cone has the lower
//   dimension (a wrench on a face of the larger cone is the smaller CF's: cones of CFs with
//   fewer contacts are faces of their neighbours'), the current step on a tie; another CF
//   when neither guard holds it.
// The observation is then NONE (no contact), CURRENT, NEXT or OTHER (a CF that is neither).
// NEXT held for advance_after_s advances to the next step; OTHER held for leave_after_s
// leaves the plan (latched: the step stays the one it left at). No contact between the steps
// is part of a plan (a plan passes through no contact) and resets both timers.
#pragma once

#include <string>
#include <vector>

#include "common/wrench.h"
#include "plan/guard.h"

namespace cfid::monitor {

struct TrackerParams {
  double leave_after_s = 0.3;     // OTHER held this long: the execution left the plan
  double advance_after_s = 0.05;  // NEXT held this long: the execution is in the next step
  // The guards' units (plan/guard.h): the sensor's noise, as the estimator's
  // filter.sigma_force and sigma_torque (config/estimator.yaml), so margins are in sigmas.
  // The guards must be built with them (Monitor does).
  plan::GuardUnits units{0.05, 0.002};
  double tolerance = 3;           // guard tolerance, in those units
  double tolerance_rel = 0.05;    // ... plus this fraction of |w| in those units (the model's
                                  // error grows with the wrench: friction, pose, grip)
  double contact_force = 1.0;     // N: below, no contact (guards alone)
  double belief_timeout_s = 0.25; // a belief older than this (wrench clock) is not used
};

// @throw cfid::InputError naming the parameter: negative, NaN or infinite values.
void validate(const TrackerParams& params);

enum class Observed { kNone = 0, kCurrent = 1, kNext = 2, kOther = 3 };
enum class ExecutionState { kNotStarted = 0, kInStep = 1, kLeft = 2 };

struct Progress {
  double t = 0;                  // s, the wrench's time
  int step = -1;                 // current step, -1 before the first
  ExecutionState state = ExecutionState::kNotStarted;
  bool in_contact = false;
  plan::GuardCheck guard;        // of step max(step, 0)
  Observed observed = Observed::kNone;
  int observed_cf = -1;          // model CF index, -1 for none or unknown
  bool from_beliefs = false;
  double off_plan_s = 0;         // how long OTHER has been held
  int left_step = -1;            // the step the execution left at, -1 while it has not
  bool advanced = false;         // this wrench advanced the step
  bool left_now = false;         // this wrench left the plan
};

class ProgressTracker {
 public:
  // `guards` must outlive the tracker and be built with the model (cf_index of every step)
  // and params.units.
  // @throw cfid::InputError params invalid (validate), a plan without steps, a step without
  //        its model CF index.
  ProgressTracker(const plan::PlanGuards& guards, const TrackerParams& params);

  // A belief of the plan's model: most likely CF (-1 no contact) for the wrench at t_s.
  void on_belief(double t_s, int most_likely);
  // A measured wrench (finite; in B's frame, 6 components). Allocation-free.
  // @throw cfid::InputError a NaN or infinite component.
  const Progress& on_wrench(double t_s, const Wrench& w);
  const Progress& progress() const { return progress_; }

 private:
  Observed from_guards(const Wrench& w, double norm, int& observed_cf);
  const plan::PlanGuards& guards_;
  TrackerParams params_;
  Progress progress_;
  bool have_belief_ = false;
  double belief_t_ = 0;
  int belief_cf_ = -1;
  double next_since_ = -1, other_since_ = -1;  // start of the NEXT / OTHER run, -1 none
};

const char* observed_name(Observed o);
const char* state_name(ExecutionState s);

}  // namespace cfid::monitor
