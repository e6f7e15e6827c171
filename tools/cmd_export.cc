// `cfid export LOG` (plans from a recorded LCM log) and `cfid plan check PLAN --model M`.
#include <cstdio>

#include "common/cli/args.h"
#include "common/cli/run_guarded.h"
#include "common/errors.h"
#include "estimator/model/model_file.h"
#include "plan/check.h"
#include "plan/plan_file.h"
#include "planner_export/lcm_log_export.h"
#include "tools/command.h"

namespace cfid::tools {
namespace {

int run_export(const Args& args) {
  return cli::run_guarded("cfid export", [&]() -> int {
    cli::ArgParser p("cfid export", "cfid export LOG --model M.cfm [--out-dir DIR] [--end-after S]");
    p.positional("LOG", "LCM log with CF_PATH (and CF_MODEL) events");
    p.option("model", "the model file the estimator ran");
    p.option("out-dir", "where plans are written", "plans");
    p.option("end-after", "seconds without contact that end a demonstration", "1.0");
    if (!p.parse(args)) return kExitOk;
    if (!p.has("model")) throw InputError("cfid export: --model M.cfm is required");
    const model::Model m = model::load_model(p.get("model"));
    planner_export::ExporterParams params;
    params.out_dir = p.get("out-dir");
    params.end_after_s = p.get_double("end-after");
    auto r = planner_export::export_log(p.positionals()[0], m, params);
    for (const auto& plan : r.plans) std::printf("plan: %s\n", plan.c_str());
    for (const auto& problem : r.problems) std::fprintf(stderr, "cfid export: %s\n", problem.c_str());
    std::fprintf(stderr, "cfid export: %lld events, %lld paths, %zu plans, %lld foreign-model, %lld malformed, %lld undecodable, %lld out of order\n",
                 (long long)r.events, (long long)r.counters.paths_received, r.plans.size(),
                 (long long)r.counters.foreign_model_paths, (long long)r.counters.malformed_paths,
                 (long long)r.decode_errors, (long long)r.counters.out_of_order_messages);
    if (r.plans.empty()) {
      std::fprintf(stderr, "cfid export: no plan: the log has no CF_PATH of model %s\n", m.hash.substr(0, 12).c_str());
      return kExitFailure;
    }
    return kExitOk;
  });
}

int run_plan(const Args& args) {
  return cli::run_guarded("cfid plan", [&]() -> int {
    if (args.empty() || args[0] != "check") {
      std::fprintf(stderr, "usage: cfid plan check PLAN.yaml --model M.cfm\n");
      return (args.size() == 1 && (args[0] == "--help" || args[0] == "-h")) ? kExitOk : kExitBadInput;
    }
    cli::ArgParser p("cfid plan check", "cfid plan check PLAN.yaml --model M.cfm");
    p.positional("PLAN.yaml", "plan file (cfid-plan/1)");
    p.option("model", "model file");
    p.option("gap", "a gap between steps longer than this (s) passes through no contact (1.5 samples at 1 kHz, as the decoders)", "0.0015");
    if (!p.parse(Args(args.begin() + 1, args.end()))) return kExitOk;
    if (!p.has("model")) throw InputError("cfid plan check: --model M.cfm is required");
    const model::Model m = model::load_model(p.get("model"));
    const plan::Plan plan = plan::read_plan(p.positionals()[0]);
    auto problems = plan::check_plan(plan, m, p.get_double("gap"));
    for (const auto& s : problems) std::printf("%s: %s\n", p.positionals()[0].c_str(), s.c_str());
    if (!problems.empty()) return kExitBadInput;
    std::printf("%s: ok, %zu steps:", p.positionals()[0].c_str(), plan.steps.size());
    for (size_t i = 0; i < plan.steps.size(); ++i) std::printf("%s %s", i ? " ->" : "", plan.steps[i].cf.c_str());
    std::printf("\n");
    return kExitOk;
  });
}

}  // namespace

CFID_COMMAND("export", "plans from a recorded LCM log (CF_PATH)", run_export);
CFID_COMMAND("plan", "check a plan file against a model (plan check)", run_plan);

}  // namespace cfid::tools
