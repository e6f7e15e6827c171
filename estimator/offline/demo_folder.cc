#include "estimator/offline/demo_folder.h"

#include <algorithm>
#include <filesystem>

#include "common/errors.h"

namespace cfid::offline {

namespace fs = std::filesystem;

std::vector<DemoFiles> find_demos(const std::string& dir, bool task_per_demo) {
  if (!fs::is_directory(dir)) throw InputError("--demos: '" + dir + "' is not a directory");
  std::vector<DemoFiles> out;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string file = e.path().filename().string();
    const std::string suffix = ".labels.csv";
    if (file.size() <= suffix.size() || file.compare(file.size() - suffix.size(), suffix.size(), suffix) != 0)
      continue;
    DemoFiles d;
    d.name = file.substr(0, file.size() - suffix.size());
    d.labels = e.path().string();
    d.demo = (fs::path(dir) / (d.name + ".csv")).string();
    if (!fs::exists(d.demo)) {
      const std::string log = (fs::path(dir) / (d.name + ".lcmlog")).string();
      if (!fs::exists(log)) throw InputError(d.labels + ": no " + d.name + ".csv or .lcmlog beside it");
      d.demo = log;
    }
    const fs::path truth = fs::path(dir) / (d.name + ".truth.json");
    if (fs::exists(truth)) d.truth = truth.string();
    const fs::path motion = fs::path(dir) / (d.name + ".motion.csv");
    if (fs::exists(motion)) d.motion = motion.string();
    d.task = (fs::path(dir) / (d.name + ".task.yaml")).string();
    if (task_per_demo && !fs::exists(d.task)) throw InputError(d.labels + ": --task-per-demo: no " + d.task);
    out.push_back(d);
  }
  std::sort(out.begin(), out.end(), [](const DemoFiles& a, const DemoFiles& b) { return a.name < b.name; });
  if (out.empty()) throw InputError("--demos: no demo_XXX.labels.csv in '" + dir + "'");
  return out;
}

void Totals::add(const decode::Scores& s) {
  frame_accuracy += s.frame_accuracy;
  boundary += s.boundary_error_s;
  exact += s.exact_sequence ? 1 : 0;
  edit += s.edit_distance;
  ++n;
}

}  // namespace cfid::offline
