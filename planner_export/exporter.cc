#include "planner_export/exporter.h"

#include <dirent.h>
#include <signal.h>

#include <sys/stat.h>

#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <fstream>

#include "common/atomic_file.h"
#include "common/errors.h"
#include "common/yaml_params.h"
#include "estimator/decode/path_wire.h"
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
  if (msg.first_step < 0 || msg.first_step > (int64_t{1} << 48))
    throw InputError("CF_PATH: first_step " + std::to_string(msg.first_step) + " outside 0..2^48");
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
    steps.push_back(decode::from_wire(s));
  }
  return steps;
}

std::string state_file_for(const std::string& out_dir, const std::string& model_hash) {
  return out_dir + "/.cfid-exporter-" + file_name_of_task(model_hash.substr(0, 12)) + ".state";
}

namespace {

int64_t mono_ns() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

constexpr double kFirstBackoffS = 0.5, kMaxBackoffS = 30;
constexpr int64_t kSilenceNs = 5000000000LL;  // no CF_PATH this long: the estimator is gone
constexpr const char* kStateFormat = "cfid-exporter-state/1";

}  // namespace

Exporter::Exporter(const model::Model& model, const ExporterParams& params)
    : model_(model), params_(params) {
  validate(params_);
  if (::mkdir(params_.out_dir.c_str(), 0755) != 0 && errno != EEXIST)
    throw IoError(params_.out_dir + ": cannot create the plan directory: " + std::strerror(errno));
  probe_out_dir();
  remove_orphan_temporaries();
  load_state();
}

// A plan must be writable when the demonstration ends: a read-only or full directory is
// found now, not after the first demonstration.
void Exporter::probe_out_dir() const {
  const std::string probe = params_.out_dir + "/.cfid-exporter-probe." + std::to_string(::getpid());
  ::unlink(probe.c_str());
  try {
    write_new_file_atomically(probe, "probe\n");
  } catch (const IoError& e) {
    throw IoError(params_.out_dir + ": plans cannot be written there (" + e.what() + ")");
  }
  ::unlink(probe.c_str());
}

// The state file: the run and the first step index not yet in a plan, and the plan being
// written (its name and the index after it), saved before that plan is: at start, a pending
// plan that exists was written; one that does not was not. So no kill, between or during the
// two writes, makes a plan be written twice or lost.
void Exporter::load_state() {
  if (params_.state_file.empty()) return;
  std::ifstream in(params_.state_file);
  if (!in) return;  // none yet
  std::string format, model_key, hash, run_key, index_key, pending_index_key, pending_key, pending;
  long long run = 0, index = 0, pending_index = 0;
  const bool read = static_cast<bool>(in >> format >> model_key >> hash >> run_key >> run >> index_key >> index >>
                                      pending_index_key >> pending_index >> pending_key) &&
                    std::getline(in >> std::ws, pending);
  if (!read || format != kStateFormat || model_key != "model:" || run_key != "run_id:" ||
      index_key != "next_index:" || pending_index_key != "pending_next_index:" || pending_key != "pending_plan:" ||
      index < 0 || pending_index < index) {
    ++counters_.state_errors;
    counters_.last_error = params_.state_file + ": not an exporter state file, ignored";
    return;
  }
  if (hash != model_.hash) return;  // another model's
  struct stat st;
  if (pending != "-" && ::stat(pending.c_str(), &st) == 0) index = pending_index;
  have_saved_ = true;
  saved_run_ = state_run_ = run;
  saved_index_ = state_index_ = index;
}

bool Exporter::save_state(int64_t pending_index, const std::string& pending_plan) {
  if (params_.state_file.empty()) return true;
  try {
    write_file_atomically(params_.state_file,
                          std::string(kStateFormat) + "\nmodel: " + model_.hash + "\nrun_id: " +
                              std::to_string(state_run_) + "\nnext_index: " + std::to_string(state_index_) +
                              "\npending_next_index: " + std::to_string(pending_index) +
                              "\npending_plan: " + (pending_plan.empty() ? "-" : pending_plan) + "\n");
    return true;
  } catch (const IoError& e) {
    ++counters_.state_errors;
    counters_.last_error = std::string("exporter state not saved: ") + e.what();
    return false;
  }
}

// Temporaries of an exporter killed while writing (PLAN.yaml.tmp.PID, common/atomic_file.h):
// removed when their writer is gone; never a plan, whose name ends in .yaml.
void Exporter::remove_orphan_temporaries() {
  DIR* dir = ::opendir(params_.out_dir.c_str());
  if (!dir) return;
  while (const dirent* e = ::readdir(dir)) {
    const std::string name = e->d_name;
    // PLAN.yaml.tmp.PID, the state's .state.tmp.PID, the start's probe .cfid-exporter-probe.PID
    // (and its temporary .cfid-exporter-probe.PID.tmp.PID).
    static const std::string kProbe = ".cfid-exporter-probe.";
    std::string pid_text;
    if (name.rfind(kProbe, 0) == 0) {
      pid_text = name.substr(kProbe.size(), name.find('.', kProbe.size()) - kProbe.size());
    } else {
      size_t at = name.rfind(".yaml.tmp.");
      if (at == std::string::npos) at = name.rfind(".state.tmp.");
      if (at == std::string::npos) continue;
      pid_text = name.substr(name.find(".tmp.", at) + 5);
    }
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
  std::vector<decode::DecodedStep> steps;
  try {
    steps = steps_of(msg, model_);
  } catch (const InputError& e) {
    ++counters_.malformed_paths;
    counters_.last_error = e.what();
    return std::nullopt;
  }
  if (!in_order(msg.utime, recv_utime, &last_path_utime_, "CF_PATH")) return std::nullopt;
  if (!msg.decoder.empty()) decoder_ = msg.decoder;
  last_path_ns_ = mono_ns();

  std::optional<std::string> written;
  // A new estimator run: what the old one left pending is all there will be of it.
  if (have_run_ && msg.run_id != run_id_) {
    export_ready(true, true, true, "the estimator run ended before the demonstration did (a restarted estimator)");
    pending_.clear();
    have_run_ = false;
    have_latest_ = false;
  }
  if (!have_run_) {
    if (!(silenced_ && msg.run_id == run_id_)) {  // the same run back after a silence: as it was
      ++counters_.estimator_runs;
      run_id_ = msg.run_id;
      // The run this exporter (or the one before its restart) exported from last.
      next_index_ = have_saved_ && saved_run_ == run_id_ ? saved_index_ : 0;
    }
    have_run_ = true;
    silenced_ = false;
  }
  // The message's steps replace what it covers (a step may have changed, or been withdrawn
  // at the tail); steps before its window stay.
  const int64_t first = msg.first_step;
  while (!pending_.empty() && pending_.back().index >= first) pending_.pop_back();
  int64_t expected = pending_.empty() ? next_index_ : pending_.back().index + 1;
  for (size_t i = 0; i < steps.size(); ++i) {
    const int64_t index = first + static_cast<int64_t>(i);
    if (index < next_index_) continue;  // exported already
    Entry e;
    e.index = index;
    e.step = steps[i];
    if (index > expected) {
      e.lost_before = index - expected;
      counters_.steps_lost += e.lost_before;
      counters_.last_error = "CF_PATH steps " + std::to_string(expected) + ".." + std::to_string(index - 1) +
                             " never arrived (the window moved past them); the plan will say so";
    }
    expected = index + 1;
    pending_.push_back(e);
  }
  if (have_latest_ && msg.t_now == t_now_) {
    // t_now stands still: no input reaches the estimator
  } else {
    t_now_changed_recv_ = recv_utime;
  }
  have_latest_ = true;
  t_now_ = msg.t_now;
  t_last_contact_ = msg.t_last_contact;
  in_contact_ = msg.in_contact;
  // The demonstration has ended when nothing touched for end_after_s: on its own clock, or,
  // when its clock stopped (no input) after the contact ended, on the receipt clock.
  const bool by_clock = !msg.in_contact && msg.t_now - msg.t_last_contact >= params_.end_after_s;
  const double stopped_s = recv_utime != kNoReceipt && t_now_changed_recv_ != kNoReceipt
                               ? (recv_utime - t_now_changed_recv_) * 1e-6 : 0;
  const bool by_stop = !msg.in_contact && stopped_s > 0 &&
                       msg.t_now - msg.t_last_contact + stopped_s >= params_.end_after_s;
  // Steps not final are waited for (the estimator makes them final when its input stops).
  export_ready(by_clock || by_stop, false, false, "");
  if (auto w = write_pending(false)) written = w;
  return written;
}

std::optional<std::string> Exporter::flush() {
  export_ready(true, true, true, "");
  return write_pending(true);
}

std::optional<std::string> Exporter::tick() {
  // The estimator re-publishes CF_PATH at process.path_refresh_hz (2 Hz): silence this long
  // with steps pending means it is gone (killed, hung, its host down).
  if (!pending_.empty() && last_path_ns_ != 0 && mono_ns() - last_path_ns_ > kSilenceNs) {
    export_ready(true, true, true, "no CF_PATH for " + std::to_string(kSilenceNs / 1000000000) +
                                       " s: the estimator stopped before the demonstration ended");
    have_run_ = false;  // whatever comes next starts afresh (the same run: after what was written)
    silenced_ = true;
    have_latest_ = false;
  }
  return write_pending(false);
}

std::string Exporter::next_plan_path() const {
  std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y%m%dT%H%M%SZ", &tm);
  return params_.out_dir + "/" + file_name_of_task(model_.task.name) + "_" + stamp;
}

void Exporter::export_ready(bool last_ended, bool as_is, bool explicit_end,
                                                  const std::string& truncated) {
  // Demonstrations: runs of pending steps without a no-contact gap of end_after_s.
  size_t begin = 0;
  while (begin < pending_.size()) {
    size_t end = begin + 1;
    // Where steps never arrived, what lay between is unknown: no split there (the plan says
    // it is truncated).
    while (end < pending_.size() &&
           (pending_[end].step.t_start - pending_[end - 1].step.t_end < params_.end_after_s ||
            pending_[end].lost_before > 0))
      ++end;
    const bool last = end == pending_.size();
    if (last && !last_ended && !explicit_end) break;
    bool final_steps = true;
    for (size_t i = begin; i < end; ++i) final_steps = final_steps && pending_[i].step.is_final;
    if (!final_steps && !as_is && !explicit_end) break;  // the decoder may still change them
    std::vector<decode::DecodedStep> steps;
    int64_t lost = 0, lost_first = -1;
    for (size_t i = begin; i < end; ++i) {
      steps.push_back(pending_[i].step);
      if (pending_[i].lost_before > 0) {
        if (lost_first < 0) lost_first = pending_[i].index - pending_[i].lost_before;
        lost += pending_[i].lost_before;
      }
    }
    plan::Plan plan = make_plan(model_, steps, params_.source, decoder_);
    std::string why = last ? truncated : "";
    if (why.empty() && !final_steps)
      why = "ended (command, shutdown, end of the log) before its steps were final";
    if (lost > 0)
      why += std::string(why.empty() ? "" : "; ") + std::to_string(lost) + " step(s) of the path from index " +
             std::to_string(lost_first) + " never reached the exporter";
    plan.truncated = why;
    if (!why.empty()) ++counters_.truncated_plans;
    next_index_ = pending_[end - 1].index + 1;
    writes_.push_back({plan::format_plan(plan), run_id_, next_index_});
    begin = end;
  }
  pending_.erase(pending_.begin(), pending_.begin() + static_cast<std::ptrdiff_t>(begin));
  counters_.plans_pending = static_cast<int64_t>(writes_.size());
}

std::optional<std::string> Exporter::write_pending(bool force) {
  std::optional<std::string> last;
  if (writes_.empty()) return last;
  if (!force && next_retry_ns_ != 0 && mono_ns() < next_retry_ns_) return last;
  while (!writes_.empty()) {
    const PendingWrite& w = writes_.front();
    // Never overwrite an earlier plan: a name taken already gets a suffix.
    const std::string base = next_plan_path();
    std::string path;
    struct stat st;
    for (int k = 0; k <= 1000; ++k) {
      path = base + (k ? "_" + std::to_string(k) : "") + ".yaml";
      if (::stat(path.c_str(), &st) != 0) break;
    }
    std::string error;
    if (w.run_id != state_run_) {
      state_run_ = w.run_id;  // a new run: nothing of it exported yet
      state_index_ = 0;
    }
    if (!save_state(w.next_index, path)) {
      error = counters_.last_error;
    } else {
      try {
        write_new_file_atomically(path, w.text);
      } catch (const IoError& e) {
        error = e.what();
      }
    }
    if (!error.empty()) {
      ++counters_.write_errors;
      backoff_s_ = backoff_s_ == 0 ? kFirstBackoffS : std::min(kMaxBackoffS, 2 * backoff_s_);
      next_retry_ns_ = mono_ns() + static_cast<int64_t>(backoff_s_ * 1e9);
      char text[64];
      std::snprintf(text, sizeof text, "%.1f", backoff_s_);
      counters_.last_error = error + ": " + std::to_string(writes_.size()) +
                             " plan(s) kept in memory, retried in " + text + " s";
      break;
    }
    backoff_s_ = 0;
    next_retry_ns_ = 0;
    state_index_ = w.next_index;
    writes_.pop_front();
    ++counters_.plans_written;
    written_.push_back(path);
    last = path;
  }
  counters_.plans_pending = static_cast<int64_t>(writes_.size());
  return last;
}

}  // namespace cfid::planner_export
