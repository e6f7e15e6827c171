// Follows a plan through a stream of wrenches with cfid::plan's guards (plan/guard.h): reads
// the plan, loads the model it names, and for every wrench of a demonstration CSV says which
// step's guard holds. An executor would do this with its F/T sensor instead of the file.
//   follow_plan PLAN.yaml MODEL.cfm DEMO.csv
#include <cstdio>

#include "common/demo_csv.h"
#include "estimator/model/model_file.h"
#include "plan/guard.h"

int main(int argc, char** argv) try {
  if (argc != 4) return std::fprintf(stderr, "usage: follow_plan PLAN.yaml MODEL.cfm DEMO.csv\n"), 2;
  const cfid::plan::Plan plan = cfid::plan::read_plan(argv[1]);
  const cfid::model::Model model = cfid::model::load_model(argv[2]);
  const cfid::plan::GuardUnits sigma{0.05, 0.002};  // the sensor's noise (N, N m): margins in sigmas
  const cfid::plan::PlanGuards guards(plan, &model, sigma);  // inline guards, else the model's cones
  int step = -1;  // before the first step
  for (const cfid::WrenchSample& s : cfid::read_demo_csv(argv[3])) {
    if (s.w.head<3>().norm() < 1.0) continue;  // no contact: every cone holds the zero wrench
    const double tolerance = 3 + 0.05 * s.w.head<3>().norm() / sigma.force;  // noise, model error
    // The current step or the next; when both hold, the lower-dimensional cone (the CF with
    // fewer contacts lies on a face of its neighbour's cone).
    const bool here = step >= 0 && guards.check(step, s.w, tolerance).inside;
    const bool next = step + 1 < guards.n_steps() && guards.check(step + 1, s.w, tolerance).inside;
    if (next && (!here || guards.step(step + 1).cone.rank() < guards.step(step).cone.rank())) {
      ++step;
      std::printf("t=%.3f step %d %s margin %.3f\n", s.t, step, guards.step(step).cf.c_str(),
                  guards.check(step, s.w, tolerance).margin);
    }
  }
  std::printf("reached step %d of %d\n", step, guards.n_steps());
  return step == guards.n_steps() - 1 ? 0 : 1;
} catch (const std::exception& e) {
  return std::fprintf(stderr, "follow_plan: %s\n", e.what()), 1;
}
