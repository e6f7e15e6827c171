// cfid-monitor: follows the execution of a plan. Subscribes FT_WRENCH (and CF_BELIEF when an
// estimator runs), publishes CF_PROGRESS per wrench, prints each step reached and the moment
// the execution leaves the plan (docs/running.md). SIGINT/SIGTERM: a summary, exit 0.
#include <lcm/lcm-cpp.hpp>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "common/cli/args.h"
#include "common/cli/process_main.h"
#include "common/cli/run_guarded.h"
#include "common/errors.h"
#include "estimator/model/model_file.h"
#include "monitor/monitor.h"
#include "plan/check.h"
#include "plan/plan_file.h"

namespace {

constexpr const char* kProgram = "cfid-monitor";

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

double positive_option(const cfid::cli::ArgParser& p, const std::string& name, double fallback) {
  if (!p.has(name)) return fallback;
  const double v = p.get_double(name);
  if (!std::isfinite(v) || v < 0)
    throw cfid::InputError("--" + name + " " + p.get(name) + ": must be a finite number >= 0");
  return v;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace cfid;
  return cli::run_guarded(kProgram, [&]() -> int {
    cli::ArgParser p(kProgram,
                     "cfid-monitor --plan P.yaml --model M.cfm [--leave-after-s S] [--advance-after-s S]\n"
                     "             [--sigma-force N] [--sigma-torque NM] [--tolerance T] [--tolerance-rel R]\n"
                     "             [--contact-force N] [--ignore-beliefs]\n"
                     "             [--lcm-url URL] [--quiet]\n\n"
                     "Subscribes FT_WRENCH and CF_BELIEF; publishes CF_PROGRESS per wrench: the plan's step the\n"
                     "execution is in, whether the wrench is inside that step's guard and by what margin, and\n"
                     "when the execution leaves the plan (docs/running.md, docs/formats.md).");
    const monitor::TrackerParams defaults;
    p.option("plan", "the plan being executed (cfid-plan/1)");
    p.option("model", "the model file the plan names (its hash)");
    p.option("leave-after-s", "a CF that is neither the current nor the next step, held this long, leaves the plan",
             num(defaults.leave_after_s));
    p.option("advance-after-s", "the next step's CF held this long advances to it", num(defaults.advance_after_s));
    p.option("sigma-force", "N: the guards' force unit, the sensor's noise", num(defaults.units.force));
    p.option("sigma-torque", "N m: the guards' torque unit, the sensor's noise", num(defaults.units.torque));
    p.option("tolerance", "guard tolerance, in those units", num(defaults.tolerance));
    p.option("tolerance-rel", "... plus this fraction of the wrench's magnitude in those units",
             num(defaults.tolerance_rel));
    p.option("contact-force", "N: below, no contact (guards alone)", num(defaults.contact_force));
    p.flag("ignore-beliefs", "guards alone, even when CF_BELIEF arrives");
    p.option("lcm-url", "LCM URL (default: $LCM_DEFAULT_URL, else " + std::string(cli::kDefaultLcmUrl) + ")");
    p.flag("quiet", "print only the steps reached and leaving the plan");
    if (!p.parse(std::vector<std::string>(argv + 1, argv + argc))) return kExitOk;
    cli::install_stop_signals();
    if (!p.has("plan")) throw InputError("--plan P.yaml is required");
    if (!p.has("model")) throw InputError("--model M.cfm is required");
    monitor::TrackerParams params;
    params.leave_after_s = positive_option(p, "leave-after-s", params.leave_after_s);
    params.advance_after_s = positive_option(p, "advance-after-s", params.advance_after_s);
    params.tolerance = positive_option(p, "tolerance", params.tolerance);
    params.tolerance_rel = positive_option(p, "tolerance-rel", params.tolerance_rel);
    params.contact_force = positive_option(p, "contact-force", params.contact_force);
    params.units.force = positive_option(p, "sigma-force", params.units.force);
    params.units.torque = positive_option(p, "sigma-torque", params.units.torque);
    if (params.units.force == 0 || params.units.torque == 0) throw InputError("--sigma-force and --sigma-torque must be > 0");

    const plan::Plan plan = plan::read_plan(p.get("plan"));
    const model::Model model = model::load_model(p.get("model"));
    // A plan that does not check against its model is not followed (what is wrong, first).
    const std::vector<std::string> problems = plan::check_plan(plan, model);
    if (!problems.empty())
      throw InputError(p.get("plan") + ": " + problems.front() +
                       (problems.size() > 1 ? " (and " + std::to_string(problems.size() - 1) + " more)" : ""));
    monitor::Monitor mon(plan, model, params, !p.has("ignore-beliefs"));
    const bool quiet = p.has("quiet");

    const std::string url = cli::resolve_lcm_url(p.get("lcm-url"));
    lcm::LCM lcm(url);
    if (!lcm.good()) throw IoError("cannot open LCM at " + url);

    struct Handler {
      monitor::Monitor& mon;
      lcm::LCM& lcm;
      cfid::cf_progress_t out;
      int64_t publish_errors = 0;
      void on_wrench(const lcm::ReceiveBuffer* rbuf, const std::string&) {
        if (!mon.on_wrench_message(rbuf->data, rbuf->data_size, rbuf->recv_utime, out)) return;
        if (lcm.publish("CF_PROGRESS", &out) != 0) ++publish_errors;
        const monitor::Progress& pr = mon.progress();
        if (pr.advanced)
          std::printf("step %d/%d: %s at t=%.3f (%s)\n", pr.step, mon.guards().n_steps(),
                      mon.guards().step(pr.step).cf.c_str(), pr.t, pr.from_beliefs ? "beliefs" : "guards");
        if (pr.left_now)
          std::printf("left the plan at step %d (%s) at t=%.3f: %s held %.3f s (%s)\n", pr.left_step,
                      pr.left_step >= 0 ? mon.guards().step(pr.left_step).cf.c_str() : "before the first step", pr.t,
                      pr.observed_cf >= 0 ? "a CF that is neither the current nor the next step"
                                          : "a wrench outside the current and the next step's guards",
                      pr.off_plan_s, pr.from_beliefs ? "beliefs" : "guards");
        if (pr.advanced || pr.left_now) std::fflush(stdout);
      }
      void on_belief(const lcm::ReceiveBuffer* rbuf, const std::string&) {
        mon.on_belief_message(rbuf->data, rbuf->data_size, rbuf->recv_utime);
      }
    } handler{mon, lcm, {}};
    lcm::Subscription* s1 = lcm.subscribe("FT_WRENCH", &Handler::on_wrench, &handler);
    lcm::Subscription* s2 = lcm.subscribe("CF_BELIEF", &Handler::on_belief, &handler);
    s1->setQueueCapacity(1000);
    s2->setQueueCapacity(1000);
    if (!quiet)
      std::fprintf(stderr, "cfid-monitor: plan %s (%d steps, model %s), on %s\n", p.get("plan").c_str(),
                   mon.guards().n_steps(), model.hash.substr(0, 12).c_str(), url.c_str());

    std::string last_problem;
    const std::atomic<bool>& stop = cli::stop_flag();
    while (!stop.load()) {
      const int rc = lcm.handleTimeout(100);
      if (rc < 0 && errno != EINTR && !stop.load())
        throw IoError("LCM receive failed: " + std::string(std::strerror(errno)));
      if (!quiet && mon.counters().last_problem != last_problem) {
        last_problem = mon.counters().last_problem;
        std::fprintf(stderr, "cfid-monitor: %s\n", last_problem.c_str());
      }
    }
    const auto& c = mon.counters();
    const monitor::Progress& pr = mon.progress();
    std::printf("cfid-monitor: %lld wrenches, %lld beliefs, %lld undecodable, %lld invalid, %lld untrusted, "
                "%lld foreign beliefs, %lld publish errors; final step %d/%d, %s\n",
                (long long)c.wrenches, (long long)c.beliefs, (long long)c.undecodable, (long long)c.invalid_wrenches,
                (long long)c.untrusted_wrenches, (long long)c.foreign_beliefs, (long long)handler.publish_errors,
                pr.step, mon.guards().n_steps(), monitor::state_name(pr.state));
    return kExitOk;
  });
}
