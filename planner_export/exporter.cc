#include "planner_export/exporter.h"

#include <dirent.h>
#include <signal.h>

#include <sys/stat.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <ctime>

#include "common/atomic_file.h"
#include "common/errors.h"
#include "common/yaml_params.h"
#include "plan/plan_file.h"
#include "planner_export/make_plan.h"

namespace cfid::planner_export {

ExporterParams load_exporter_params(const std::string& path) {
  ExporterParams p;
  YAML::Node root = yaml::load_file(path);
  if (!root || root.IsNull()) return p;
  yaml::check_keys(root, path, "", {"out_dir", "end_after_s"});
  yaml::read(root, "out_dir", p.out_dir, path, "");
  yaml::read(root, "end_after_s", p.end_after_s, path, "");
  try {
    validate(p);
  } catch (const InputError& e) {
    throw InputError(path + ": " + e.what());
  }
  return p;
}

void validate(const ExporterParams& p) {
  if (p.out_dir.empty()) throw InputError("'out_dir' must not be empty");
  if (!(p.end_after_s > 0) || !std::isfinite(p.end_after_s))
    throw InputError("'end_after_s' must be > 0, got " + std::to_string(p.end_after_s));
}

std::vector<decode::PlanStep> steps_of(const cfid::cf_path_t& msg, const model::Model& model) {
  std::vector<decode::PlanStep> steps;
  if (msg.n_steps < 0 || msg.n_steps != static_cast<int>(msg.steps.size()))
    throw InputError("CF_PATH: n_steps " + std::to_string(msg.n_steps) + " does not match its steps");
  double last_end = -1e300;
  for (int i = 0; i < msg.n_steps; ++i) {
    const auto& s = msg.steps[i];
    if (s.cf < 0 || s.cf >= model.n_cf())
      throw InputError("CF_PATH step " + std::to_string(i) + ": CF index " + std::to_string(s.cf) +
                       " outside the model's " + std::to_string(model.n_cf()) + " CFs");
    if (!std::isfinite(s.t_start) || !std::isfinite(s.t_end) || s.t_end < s.t_start || s.t_start < last_end)
      throw InputError("CF_PATH step " + std::to_string(i) + ": times do not increase");
    last_end = s.t_end;
    decode::PlanStep p;
    p.cf = s.cf;
    p.t_start = s.t_start;
    p.t_end = s.t_end;
    p.confidence = s.confidence;
    for (int k = 0; k < 6; ++k) p.wrench_mean[k] = s.wrench_mean[k];
    p.is_final = s.is_final;
    steps.push_back(p);
  }
  return steps;
}

Exporter::Exporter(const model::Model& model, const ExporterParams& params)
    : model_(model), params_(params) {
  validate(params_);
  if (::mkdir(params_.out_dir.c_str(), 0755) != 0 && errno != EEXIST)
    throw IoError(params_.out_dir + ": cannot create the plan directory: " + std::strerror(errno));
  remove_orphan_temporaries();
}

// Temporaries of an exporter killed while writing (PLAN.yaml.tmp.PID, common/atomic_file.h):
// removed when their writer is gone; never a plan, whose name ends in .yaml.
void Exporter::remove_orphan_temporaries() {
  DIR* dir = ::opendir(params_.out_dir.c_str());
  if (!dir) return;
  while (const dirent* e = ::readdir(dir)) {
    const std::string name = e->d_name;
    const size_t at = name.rfind(".yaml.tmp.");
    if (at == std::string::npos) continue;
    const std::string pid_text = name.substr(at + 10);
    if (pid_text.empty() || pid_text.find_first_not_of("0123456789") != std::string::npos) continue;
    const long pid = std::strtol(pid_text.c_str(), nullptr, 10);
    if (pid > 0 && (::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH)) continue;  // alive
    const std::string path = params_.out_dir + "/" + name;
    if (::unlink(path.c_str()) == 0) removed_temporaries_.push_back(path);
  }
  ::closedir(dir);
}

void Exporter::on_model(const cfid::cf_model_t& msg) {
  ++counters_.models_received;
  if (msg.model_hash != model_.hash) {
    counters_.last_error = "CF_MODEL carries model " + msg.model_hash.substr(0, 12) +
                           ", the exporter's model is " + model_.hash.substr(0, 12);
  }
}

std::optional<std::string> Exporter::on_path(const cfid::cf_path_t& msg) {
  ++counters_.paths_received;
  if (msg.model_hash != model_.hash) {
    ++counters_.foreign_model_paths;
    counters_.last_error = "CF_PATH of model " + msg.model_hash.substr(0, 12) + " skipped (ours: " +
                           model_.hash.substr(0, 12) + ")";
    return std::nullopt;
  }
  try {
    (void)steps_of(msg, model_);
  } catch (const InputError& e) {
    ++counters_.malformed_paths;
    counters_.last_error = e.what();
    return std::nullopt;
  }
  latest_ = msg;
  if (!msg.decoder.empty()) decoder_ = msg.decoder;
  // The demonstration has ended when nothing touched for end_after_s.
  if (!msg.in_contact && msg.t_now - msg.t_last_contact >= params_.end_after_s) {
    return export_pending(false);
  }
  return std::nullopt;
}

std::optional<std::string> Exporter::flush() { return export_pending(true); }

std::string Exporter::next_plan_path() const {
  std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y%m%dT%H%M%SZ", &tm);
  return params_.out_dir + "/" + model_.task.name + "_" + stamp;
}

std::optional<std::string> Exporter::export_pending(bool explicit_end) {
  if (!latest_) return std::nullopt;
  std::vector<decode::PlanStep> all = steps_of(*latest_, model_);
  std::vector<decode::PlanStep> steps;
  for (const auto& s : all)
    if (s.t_start > exported_until_) steps.push_back(s);
  if (steps.empty()) return std::nullopt;
  if (!explicit_end) {
    for (const auto& s : steps)
      if (!s.is_final) return std::nullopt;  // the decoder may still change them
  }
  const plan::Plan plan = make_plan(model_, steps, params_.source, decoder_);
  const std::string text = plan::format_plan(plan);
  // Never overwrite an earlier plan: a name taken already gets a suffix.
  const std::string base = next_plan_path();
  std::string path;
  for (int k = 0;; ++k) {
    path = base + (k ? "_" + std::to_string(k) : "") + ".yaml";
    try {
      write_new_file_atomically(path, text);
      break;
    } catch (const IoError& e) {
      struct stat st;
      if (::stat(path.c_str(), &st) != 0 || k > 1000) throw;  // not a name clash
    }
  }
  exported_until_ = steps.back().t_end;
  ++counters_.plans_written;
  written_.push_back(path);
  return path;
}

}  // namespace cfid::planner_export
