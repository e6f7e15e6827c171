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
#include "lcmtypes/wire_check.h"
#include "plan/check.h"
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

std::string file_name_of_task(const std::string& task) {
  std::string out;
  for (char c : task) {
    const bool plain = (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') ||
                       c == '.' || c == '_' || c == '-';
    if (out.empty() && c == '.') continue;
    out += plain ? c : '_';
    if (out.size() >= 64) break;
  }
  return out.empty() ? "plan" : out;
}

std::vector<decode::DecodedStep> steps_of(const cfid::cf_path_t& msg, const model::Model& model) {
  std::vector<decode::DecodedStep> steps;
  if (msg.n_steps < 0 || msg.n_steps != static_cast<int>(msg.steps.size()))
    throw InputError("CF_PATH: n_steps " + std::to_string(msg.n_steps) + " does not match its steps");
  if (!msg.decoder.empty()) {
    bool known = false;
    for (decode::Method m : {decode::Method::kPaper, decode::Method::kViterbi, decode::Method::kFixedLag})
      known = known || msg.decoder == decode::to_string(m);
    if (!known) {
      const std::string shown = plan::control_byte_problem(msg.decoder).empty() && msg.decoder.size() <= 32
                                    ? "'" + msg.decoder + "'" : "of " + std::to_string(msg.decoder.size()) + " bytes";
      throw InputError("CF_PATH: decoder name " + shown + " is not paper, viterbi or fixed-lag");
    }
  }
  if (!std::isfinite(msg.t_now) || !std::isfinite(msg.t_last_contact) ||
      std::abs(msg.t_now) > plan::kMaxAbsTime || std::abs(msg.t_last_contact) > plan::kMaxAbsTime)
    throw InputError("CF_PATH: t_now or t_last_contact is not a finite time within " +
                     std::to_string(plan::kMaxAbsTime) + " s");
  double last_end = -plan::kMaxAbsTime;
  for (int i = 0; i < msg.n_steps; ++i) {
    const auto& s = msg.steps[i];
    if (s.cf < 0 || s.cf >= model.n_cf())
      throw InputError("CF_PATH step " + std::to_string(i) + ": CF index " + std::to_string(s.cf) +
                       " outside the model's " + std::to_string(model.n_cf()) + " CFs");
    if (std::string problem = plan::step_value_problem(s.t_start, s.t_end, s.confidence, s.wrench_mean);
        !problem.empty())
      throw InputError("CF_PATH step " + std::to_string(i) + ": " + problem);
    if (s.t_start < last_end) throw InputError("CF_PATH step " + std::to_string(i) + ": times do not increase");
    last_end = s.t_end;
    decode::DecodedStep p;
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

namespace {
// At most the first 12 bytes of a hash from a message, control bytes shown as '?'.
std::string shown_hash(const std::string& hash) {
  std::string out = hash.substr(0, 12);
  for (char& c : out)
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = '?';
  return out;
}
}  // namespace

bool Exporter::in_order(int64_t utime, int64_t recv_utime, int64_t* last, const char* channel) {
  const char* problem = wire::utime_problem(utime, recv_utime);
  if (!problem && utime > *last) {
    *last = utime;
    return true;
  }
  ++counters_.out_of_order_messages;
  counters_.last_error = std::string(channel) + " utime " + std::to_string(utime) + ": " +
                         (problem ? problem : "utime does not increase") + ", skipped";
  return false;
}

std::optional<std::string> Exporter::on_path_message(const void* data, size_t size, int64_t recv_utime,
                                                     const std::string& where) {
  cfid::cf_path_t msg;
  std::string why;
  if (!wire::decode_checked(data, size, msg, &why)) {
    ++counters_.paths_received;
    ++counters_.malformed_messages;
    counters_.last_error = where + ": " + why + ", skipped";
    return std::nullopt;
  }
  return on_path(msg, recv_utime);
}

void Exporter::on_model_message(const void* data, size_t size, int64_t recv_utime, const std::string& where) {
  cfid::cf_model_t msg;
  std::string why;
  if (!wire::decode_checked(data, size, msg, &why)) {
    ++counters_.models_received;
    ++counters_.malformed_messages;
    counters_.last_error = where + ": " + why + ", skipped";
    return;
  }
  on_model(msg, recv_utime);
}

void Exporter::on_model(const cfid::cf_model_t& msg, int64_t recv_utime) {
  ++counters_.models_received;
  if (!in_order(msg.utime, recv_utime, &last_model_utime_, "CF_MODEL")) return;
  if (msg.model_hash != model_.hash) {
    counters_.last_error = "CF_MODEL carries model " + shown_hash(msg.model_hash) +
                           ", the exporter's model is " + model_.hash.substr(0, 12);
  }
}

std::optional<std::string> Exporter::on_path(const cfid::cf_path_t& msg, int64_t recv_utime) {
  ++counters_.paths_received;
  if (msg.model_hash != model_.hash) {
    ++counters_.foreign_model_paths;
    counters_.last_error = "CF_PATH of model " + shown_hash(msg.model_hash) + " skipped (ours: " +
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
  if (!in_order(msg.utime, recv_utime, &last_path_utime_, "CF_PATH")) return std::nullopt;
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
  return params_.out_dir + "/" + file_name_of_task(model_.task.name) + "_" + stamp;
}

std::optional<std::string> Exporter::export_pending(bool explicit_end) {
  if (!latest_) return std::nullopt;
  std::vector<decode::DecodedStep> all = steps_of(*latest_, model_);
  std::vector<decode::DecodedStep> steps;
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
