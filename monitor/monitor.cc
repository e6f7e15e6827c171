#include "monitor/monitor.h"

#include <cmath>
#include <exception>

#include "common/errors.h"
#include "common/wrench.h"
#include "lcmtypes/wire_check.h"

namespace cfid::monitor {

Monitor::Monitor(const plan::Plan& plan, const model::Model& model, const TrackerParams& params, bool use_beliefs,
                 double max_force, double max_torque)
    : plan_(plan),
      model_(model),
      guards_(plan, &model, params.units),
      tracker_(guards_, params),
      use_beliefs_(use_beliefs),
      max_force_(max_force),
      max_torque_(max_torque) {
  if (!(max_force > 0 && max_torque > 0 && std::isfinite(max_force) && std::isfinite(max_torque)))
    throw InputError("max_force and max_torque must be finite and > 0");
}

bool Monitor::on_wrench_message(const void* data, size_t size, int64_t recv_utime, cfid::cf_progress_t& out) {
  cfid::wrench_t msg;
  std::string why;
  if (!wire::decode_checked(data, size, msg, &why)) {
    ++counters_.undecodable;
    counters_.last_problem = "FT_WRENCH: " + why;
    return false;
  }
  if (const char* p = wire::utime_problem(msg.utime, recv_utime)) {
    ++counters_.invalid_wrenches;
    counters_.last_problem = std::string("FT_WRENCH: ") + p;
    return false;
  }
  Wrench w;
  w << msg.force[0], msg.force[1], msg.force[2], msg.torque[0], msg.torque[1], msg.torque[2];
  if (!w.allFinite()) {
    ++counters_.invalid_wrenches;
    counters_.last_problem = "FT_WRENCH: NaN or infinite components";
    return false;
  }
  if (w.head<3>().norm() > max_force_ || w.tail<3>().norm() > max_torque_) {
    ++counters_.invalid_wrenches;
    counters_.last_problem = "FT_WRENCH: implausible (beyond max_force or max_torque)";
    return false;
  }
  if (msg.utime < last_wrench_utime_) {
    ++counters_.invalid_wrenches;
    counters_.last_problem = "FT_WRENCH: utime before the previous wrench's";
    return false;
  }
  constexpr int32_t kUntrusted = cfid::wrench_t::SATURATED | cfid::wrench_t::STALE | cfid::wrench_t::SENSOR_ERROR;
  if (msg.status & kUntrusted) {
    ++counters_.untrusted_wrenches;
    return false;
  }
  last_wrench_utime_ = msg.utime;
  try {
    const Progress& p = tracker_.on_wrench(static_cast<double>(msg.utime) * 1e-6, w);
    ++counters_.wrenches;
    out.utime = msg.utime;
    out.wrench_seq = msg.seq;
    out.model_hash = model_.hash;
    out.plan_source = plan_.source;
    out.n_steps = guards_.n_steps();
    out.step = p.step;
    out.step_cf = p.step >= 0 ? guards_.step(p.step).cf : std::string();
    out.state = static_cast<int8_t>(p.state);
    out.in_contact = p.in_contact;
    out.inside_guard = p.guard.inside;
    out.margin = static_cast<float>(p.guard.margin);
    out.observed = static_cast<int8_t>(p.observed);
    out.observed_cf = p.observed_cf;
    out.from_beliefs = p.from_beliefs;
    out.off_plan_s = static_cast<float>(p.off_plan_s);
    out.left_step = p.left_step;
    return true;
  } catch (const std::exception& e) {  // finite input: not expected, but the bus must not stop us
    ++counters_.invalid_wrenches;
    counters_.last_problem = std::string("FT_WRENCH: ") + e.what();
    return false;
  }
}

void Monitor::on_belief_message(const void* data, size_t size, int64_t recv_utime) {
  cfid::cf_belief_t msg;
  std::string why;
  if (!wire::decode_checked(data, size, msg, &why)) {
    ++counters_.undecodable;
    counters_.last_problem = "CF_BELIEF: " + why;
    return;
  }
  if (msg.model_hash != model_.hash || msg.most_likely < -1 || msg.most_likely >= model_.n_cf() ||
      wire::utime_problem(msg.utime, recv_utime) != nullptr) {
    ++counters_.foreign_beliefs;
    counters_.last_problem = "CF_BELIEF: another model's, or a CF index or utime out of range";
    return;
  }
  if (msg.stale || !use_beliefs_) return;
  ++counters_.beliefs;
  tracker_.on_belief(static_cast<double>(msg.utime) * 1e-6, msg.most_likely);
}

}  // namespace cfid::monitor
