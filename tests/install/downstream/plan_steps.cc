// plan_steps: prints the steps of a plan file, and with a model checks the plan against it.
// It links cfid::plan alone, as an executor would.
//   plan_steps PLAN.yaml [MODEL.cfm]
#include <cstdio>
#include <exception>
#include <string>

#include "estimator/model/model_file.h"
#include "plan/check.h"
#include "plan/plan_file.h"

int main(int argc, char** argv) {
  if (argc < 2 || argc > 3) {
    std::fprintf(stderr, "usage: plan_steps PLAN.yaml [MODEL.cfm]\n");
    return 2;
  }
  try {
    const cfid::plan::Plan plan = cfid::plan::read_plan(argv[1]);
    std::printf("task %s\nmodel %s\nmethod %s\nsteps %zu\n", plan.task.c_str(),
                plan.model_hash.c_str(), plan.method.c_str(), plan.steps.size());
    for (size_t i = 0; i < plan.steps.size(); ++i) {
      const cfid::plan::Step& s = plan.steps[i];
      std::printf("step %zu %s %.6f %.6f %.6f\n", i, s.cf.c_str(), s.t_start, s.t_end,
                  s.confidence);
    }
    if (argc == 3) {
      const cfid::model::Model model = cfid::model::load_model(argv[2]);
      const std::vector<std::string> problems = cfid::plan::check_plan(plan, model);
      for (const std::string& p : problems) std::printf("problem %s\n", p.c_str());
      std::printf("check %s\n", problems.empty() ? "ok" : "failed");
      return problems.empty() ? 0 : 1;
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "plan_steps: %s\n", e.what());
    return 2;
  }
}
