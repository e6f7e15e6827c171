// The plan exporter: turns the estimator's CF_PATH (and CF_MODEL) into plan files, one per
// demonstration, written atomically once the path is final. The same state machine serves
// the `cfid-exporter` process (live LCM) and `cfid export LOG` (an LCM log offline).
//
// The exporter keeps the steps of the estimator's run that it has not exported yet, by their
// index in the run's path (CF_PATH first_step), so a demonstration longer than the message's
// window (process.path_max_steps) is whole, and a re-published path adds nothing twice. Steps
// that never arrived (a window that moved past them between two messages) are named in the
// plan's `truncated:` key, as is a demonstration whose estimator run ended (a CF_PATH of a new
// run_id, or no CF_PATH for 5 s: tick()) before it did, and one ended explicitly before its
// steps were final.
//
// Demonstrations: the pending steps split where no contact lasted `end_after_s` between two
// steps; the last one ends when the estimator has seen no contact for `end_after_s` on the
// demonstration's clock (CF_PATH t_now − t_last_contact; the estimator re-publishes CF_PATH at
// process.path_refresh_hz, so t_now advances whatever the decoder's lag), or when the input
// stopped after the contact ended (t_now stands still while CF_PATH keeps arriving for
// end_after_s on the receipt clock), or on command (SIGUSR1 to the process, --flush offline,
// and at shutdown). Steps not yet final are taken as they are at an explicit end, and waited
// for otherwise (the estimator makes them final once its input stopped for decoder.lag_s).
//
// Writing: a plan that cannot be written (disk full, read-only, permission, link(2) refused)
// stays in memory and is retried with back-off (0.5 s doubling to 30 s), counted and named in
// last_error; out_dir's writability is probed at start (IoError). With a state file (the
// process: out_dir/.cfid-exporter-<model hash>.state) the run and step index exported last
// survive a restart of the exporter: no plan is written twice. The state names the plan
// being written before it is written, so a kill between the two loses nothing and repeats
// nothing.
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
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
  // Where the exporter keeps what it exported last (run_id, next step index); empty: nowhere
  // (offline export). state_file_for() names the process' one.
  std::string state_file;
};

// out_dir/.cfid-exporter-<first 12 bytes of the model hash>.state
std::string state_file_for(const std::string& out_dir, const std::string& model_hash);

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
  int64_t truncated_plans = 0;       // plans written with a `truncated:` key
  int64_t estimator_runs = 0;        // CF_PATH run_ids seen (a restarted estimator adds one)
  int64_t steps_lost = 0;            // step indices that never arrived in any CF_PATH
  int64_t write_errors = 0;          // failed attempts to write a plan (kept, retried)
  int64_t state_errors = 0;          // failed writes of the state file (the plan waits), or a state file not read
  int64_t plans_pending = 0;         // plans made but not written yet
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
  // Ends the current demonstration now (command, shutdown, end of a log); writes whatever is
  // pending now, back-off or not.
  std::optional<std::string> flush();
  // Retries the plans not written yet when their back-off has passed, and ends a pending
  // demonstration as truncated when no CF_PATH came for 5 s (the estimator is gone; it
  // re-publishes at process.path_refresh_hz). Call it often (live only).
  std::optional<std::string> tick();

  const ExporterCounters& counters() const { return counters_; }
  const std::vector<std::string>& written() const { return written_; }
  // Temporaries of a killed exporter (PLAN.yaml.tmp.PID of a dead PID) removed at start.
  const std::vector<std::string>& removed_temporaries() const { return removed_temporaries_; }

 private:
  struct Entry {
    int64_t index = 0;       // in the run's path
    int64_t lost_before = 0; // step indices before this one that never arrived
    decode::DecodedStep step;
  };
  struct PendingWrite {
    std::string text;
    int64_t run_id = 0, next_index = 0;  // the state once it is written
  };

  void remove_orphan_temporaries();
  void probe_out_dir() const;
  void load_state();
  // Saves the state with the plan about to be written; false (counted, in last_error) when
  // it cannot.
  bool save_state(int64_t pending_index, const std::string& pending_plan);
  // Makes plans of the pending demonstrations that have ended (all of them with
  // `explicit_end`; as they are, final or not, with `as_is`) and queues them for
  // write_pending; `truncated` goes into the last one's `truncated:` key.
  void export_ready(bool last_ended, bool as_is, bool explicit_end, const std::string& truncated);
  std::optional<std::string> write_pending(bool force);
  std::string next_plan_path() const;

  const model::Model& model_;
  ExporterParams params_;
  ExporterCounters counters_;
  // True when `utime` is newer than *last and not too far ahead of its receipt; counts and
  // reports it otherwise.
  bool in_order(int64_t utime, int64_t recv_utime, int64_t* last, const char* channel);

  int64_t last_path_utime_ = INT64_MIN, last_model_utime_ = INT64_MIN;
  std::string decoder_ = "fixed-lag";
  // The estimator run being followed and its steps not exported yet.
  bool have_run_ = false;
  int64_t run_id_ = 0;
  int64_t next_index_ = 0;           // first step index of run_id_ not exported yet
  std::vector<Entry> pending_;
  // The newest CF_PATH's view.
  bool have_latest_ = false;
  double t_now_ = 0, t_last_contact_ = 0;
  bool in_contact_ = false;
  int64_t t_now_changed_recv_ = 0;   // receipt time at which t_now last changed
  int64_t last_path_ns_ = 0;         // monotonic, the last CF_PATH taken
  bool silenced_ = false;            // tick() ended the run's demonstration: no CF_PATH for 5 s
  // State read at start (the run and index exported last).
  bool have_saved_ = false;
  int64_t saved_run_ = 0, saved_index_ = 0;
  int64_t state_run_ = 0, state_index_ = 0;  // the run and index written up to
  // Plans made and not written yet, oldest first.
  std::deque<PendingWrite> writes_;
  double backoff_s_ = 0;
  int64_t next_retry_ns_ = 0;        // monotonic
  std::vector<std::string> written_;
  std::vector<std::string> removed_temporaries_;
};

// Steps of a CF_PATH message as decoder steps (checked against the model and with
// plan::step_value_problem, its decoder a known name: throws InputError):
// the inverse of what cfid-estimator publishes (Estimator::publish_path), the wire's steps
// back into the decoders' type.
std::vector<decode::DecodedStep> steps_of(const cfid::cf_path_t& msg, const model::Model& model);

}  // namespace cfid::planner_export
