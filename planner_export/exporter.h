// The plan exporter: turns the estimator's CF_PATH (and CF_MODEL) into plan files, one per
// demonstration, written atomically once the path is final. The same state machine serves
// the `cfid-exporter` process (live LCM) and `cfid export LOG` (an LCM log offline).
//
// A demonstration ends when the estimator has seen no contact for `end_after_s` (on the
// demonstration's clock: CF_PATH t_now − t_last_contact), or on command (SIGUSR1 to the
// process, --flush offline, and at shutdown). Its plan holds the path's steps that started
// after the previous plan's last step; steps not yet final are taken as they are at an
// explicit end (command, shutdown, end of log) and wait otherwise.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <cfid/cf_model_t.hpp>
#include <cfid/cf_path_t.hpp>

#include "estimator/decode/decoder.h"
#include "estimator/model/model.h"

namespace cfid::planner_export {

struct ExporterParams {
  std::string out_dir = "plans";   // plans land here as <task>_<UTC time>.yaml
  double end_after_s = 1.0;        // no contact this long ends a demonstration
  std::string source = "lcm";      // the plan's `source:` (the log file offline)
};

// Loads params from YAML (keys: out_dir, end_after_s); unknown keys are errors.
ExporterParams load_exporter_params(const std::string& path);
void validate(const ExporterParams& params);

struct ExporterCounters {
  int64_t paths_received = 0;
  int64_t models_received = 0;
  int64_t foreign_model_paths = 0;   // CF_PATH whose model hash differs from ours: skipped
  // CF_PATH whose content an executor could not trust: CF indices out of range, step times
  // not increasing, values plan::step_value_problem refuses, an unknown decoder name: skipped
  int64_t malformed_paths = 0;
  int64_t malformed_messages = 0;    // CF_PATH / CF_MODEL that fail lcmtypes/wire_check.h: skipped
  // CF_PATH / CF_MODEL whose utime does not increase over the last one taken (an NTP step,
  // a second estimator, a log replayed into a live URL), or is more than wire::kMaxAheadUs (lcmtypes/wire_check.h) ahead
  // of its receipt: skipped
  int64_t out_of_order_messages = 0;
  int64_t plans_written = 0;
  std::string last_error;
};

// The task name as a file name: bytes other than [A-Za-z0-9._-] become '_', leading dots are
// dropped, at most 64 bytes; "plan" when nothing is left. A plan's file never leaves out_dir.
std::string file_name_of_task(const std::string& task);

class Exporter {
 public:
  // `model`: the model file the estimator runs (for names, contacts and guards). Plans are
  // only made from CF_PATH messages carrying this model's hash.
  Exporter(const model::Model& model, const ExporterParams& params);

  // `recv_utime`: when the message was received (live) or logged (offline); kNoReceipt: not
  // known (no bound on how far ahead the message's utime may be).
  static constexpr int64_t kNoReceipt = INT64_MAX;
  void on_model(const cfid::cf_model_t& msg, int64_t recv_utime = kNoReceipt);
  // Returns the path of a plan written because the demonstration ended, if any.
  std::optional<std::string> on_path(const cfid::cf_path_t& msg, int64_t recv_utime = kNoReceipt);
  // The same from the bytes on the wire, checked (lcmtypes/wire_check.h) before they are
  // decoded; `where` names the input in last_error ("CF_PATH", "run.lcmlog: event 12").
  std::optional<std::string> on_path_message(const void* data, size_t size, int64_t recv_utime,
                                             const std::string& where);
  void on_model_message(const void* data, size_t size, int64_t recv_utime, const std::string& where);
  // Ends the current demonstration now (command, shutdown, end of a log).
  std::optional<std::string> flush();

  const ExporterCounters& counters() const { return counters_; }
  const std::vector<std::string>& written() const { return written_; }
  // Temporaries of a killed exporter (PLAN.yaml.tmp.PID of a dead PID) removed at start.
  const std::vector<std::string>& removed_temporaries() const { return removed_temporaries_; }

 private:
  void remove_orphan_temporaries();
  std::optional<std::string> export_pending(bool explicit_end);
  std::string next_plan_path() const;

  const model::Model& model_;
  ExporterParams params_;
  ExporterCounters counters_;
  // True when `utime` is newer than *last and not too far ahead of its receipt; counts and
  // reports it otherwise.
  bool in_order(int64_t utime, int64_t recv_utime, int64_t* last, const char* channel);

  std::optional<cfid::cf_path_t> latest_;
  int64_t last_path_utime_ = INT64_MIN, last_model_utime_ = INT64_MIN;
  std::string decoder_ = "fixed-lag";
  double exported_until_ = -1e300;   // t_end of the last exported step
  std::vector<std::string> written_;
  std::vector<std::string> removed_temporaries_;
};

// Steps of a CF_PATH message as decoder steps (checked against the model and with
// plan::step_value_problem, its decoder a known name: throws InputError):
// the inverse of what cfid-estimator publishes (Estimator::publish_path), the wire's steps
// back into the decoders' type.
std::vector<decode::DecodedStep> steps_of(const cfid::cf_path_t& msg, const model::Model& model);

}  // namespace cfid::planner_export
