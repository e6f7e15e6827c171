// A folder of labelled demonstrations, as `cfid eval --demos DIR` scores them: each
// demo_XXX.labels.csv beside its demo_XXX.csv (or .lcmlog), with an optional
// demo_XXX.truth.json, demo_XXX.motion.csv and demo_XXX.task.yaml (docs/formats.md); and a decoder's scores summed
// over the folder.
#pragma once

#include <string>
#include <vector>

#include "estimator/decode/metrics.h"

namespace cfid::offline {

struct DemoFiles {
  std::string name;    // demo_XXX
  std::string demo;    // demo_XXX.csv, else demo_XXX.lcmlog
  std::string labels;  // demo_XXX.labels.csv
  std::string truth;   // demo_XXX.truth.json, "" when there is none
  std::string motion;  // demo_XXX.motion.csv, "" when there is none
  std::string task;    // demo_XXX.task.yaml (it need not exist unless task_per_demo)
};

// The demonstrations of `dir` sorted by name. Throws cfid::InputError for a folder that is not
// one, a labels file without its demonstration, no labels file at all, and (task_per_demo) a
// demonstration without its task.
std::vector<DemoFiles> find_demos(const std::string& dir, bool task_per_demo);

// One decoder's scores summed over demonstrations; the means divide by n.
struct Totals {
  double frame_accuracy = 0, boundary = 0;
  int exact = 0, edit = 0, n = 0;
  void add(const decode::Scores& s);
};

}  // namespace cfid::offline
