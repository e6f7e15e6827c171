// `cfid export LOG`: the exporter run over an LCM log (CF_MODEL, CF_PATH events) offline.
#pragma once

#include <string>
#include <vector>

#include "planner_export/exporter.h"

namespace cfid::planner_export {

struct LogExportResult {
  std::vector<std::string> plans;  // files written, in order
  ExporterCounters counters;
  int64_t events = 0;
  int64_t decode_errors = 0;   // events that fail lcmtypes/wire_check.h (counters.malformed_messages)
  // The first skipped events (at most kMaxProblems), each naming the log, the event number and
  // what is wrong.
  static constexpr size_t kMaxProblems = 20;
  std::vector<std::string> problems;
};

// Reads the log; throws InputError for a missing or unreadable log.
LogExportResult export_log(const std::string& log_path, const model::Model& model,
                           ExporterParams params);

}  // namespace cfid::planner_export
