// cfid-monitor's message handling, without the LCM loop: FT_WRENCH and CF_BELIEF bytes in
// (checked before they are decoded, lcmtypes/wire_check.h), CF_PROGRESS messages out. Every
// message the bus carries is taken: what cannot be used is counted, never thrown.
#pragma once

#include <cstdint>
#include <string>

#include <cfid/cf_progress_t.hpp>

#include "estimator/model/model.h"
#include "monitor/progress_tracker.h"
#include "plan/guard.h"
#include "plan/plan_file.h"

namespace cfid::monitor {

struct MonitorCounters {
  int64_t wrenches = 0;          // checked against the plan
  int64_t beliefs = 0;           // of the plan's model, used
  int64_t undecodable = 0;       // failed the wire check or the decoder
  int64_t invalid_wrenches = 0;  // NaN or infinite, implausible, a bad utime, or out of order
  int64_t untrusted_wrenches = 0;  // SATURATED, STALE or SENSOR_ERROR: not checked
  int64_t foreign_beliefs = 0;   // of another model, or a most_likely out of range
  std::string last_problem;
};

class Monitor {
 public:
  // `plan` and `model` must outlive the monitor. `use_beliefs` false: guards alone even when
  // an estimator runs. Wrenches with |f| > max_force (N) or |tau| > max_torque (N m) are
  // implausible (the estimator's filter.max_force and max_torque): refused before they set
  // the time order, so that one cannot hold off the real ones.
  // @throw cfid::InputError as PlanGuards and ProgressTracker (plan and model that do not
  //        belong together, invalid params, a plan without steps).
  Monitor(const plan::Plan& plan, const model::Model& model, const TrackerParams& params, bool use_beliefs,
          double max_force = 1e4, double max_torque = 1e3);

  // True when `out` holds a progress message to publish (a usable wrench). Never throws.
  bool on_wrench_message(const void* data, size_t size, int64_t recv_utime, cfid::cf_progress_t& out);
  void on_belief_message(const void* data, size_t size, int64_t recv_utime);

  const MonitorCounters& counters() const { return counters_; }
  const plan::PlanGuards& guards() const { return guards_; }
  const Progress& progress() const { return tracker_.progress(); }

 private:
  const plan::Plan& plan_;
  const model::Model& model_;
  plan::PlanGuards guards_;
  ProgressTracker tracker_;
  bool use_beliefs_;
  double max_force_, max_torque_;
  MonitorCounters counters_;
  int64_t last_wrench_utime_ = -1;
};

}  // namespace cfid::monitor
