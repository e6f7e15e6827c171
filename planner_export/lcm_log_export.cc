#include "planner_export/lcm_log_export.h"

#include <lcm/lcm-cpp.hpp>

#include "common/errors.h"

namespace cfid::planner_export {

LogExportResult export_log(const std::string& log_path, const model::Model& model,
                           ExporterParams params) {
  lcm::LogFile log(log_path, "r");
  if (!log.good()) throw InputError(log_path + ": cannot open LCM log");
  if (params.source == "lcm") {
    auto slash = log_path.find_last_of('/');
    params.source = slash == std::string::npos ? log_path : log_path.substr(slash + 1);
  }
  Exporter exporter(model, params);
  LogExportResult result;
  auto skipped = [&] {
    const ExporterCounters& c = exporter.counters();
    return c.malformed_messages + c.malformed_paths + c.out_of_order_messages;
  };
  while (const lcm::LogEvent* ev = log.readNextEvent()) {
    ++result.events;
    const bool path = ev->channel == "CF_PATH";
    if (!path && ev->channel != "CF_MODEL") continue;
    const int64_t skipped_before = skipped();
    // A skipped event is named by the log and its number (1-based, over all channels).
    const std::string where = log_path + ": event " + std::to_string(result.events) + " (" + ev->channel + ")";
    const size_t size = ev->datalen > 0 ? static_cast<size_t>(ev->datalen) : 0;
    if (path)
      exporter.on_path_message(ev->data, size, ev->timestamp, where);
    else
      exporter.on_model_message(ev->data, size, ev->timestamp, where);
    if (skipped() != skipped_before && result.problems.size() < LogExportResult::kMaxProblems) {
      const std::string& e = exporter.counters().last_error;
      result.problems.push_back(e.rfind(where, 0) == 0 ? e : where + ": " + e);
    }
  }
  exporter.flush();  // the end of the log ends the last demonstration
  result.plans = exporter.written();
  result.counters = exporter.counters();
  result.decode_errors = result.counters.malformed_messages;
  return result;
}

}  // namespace cfid::planner_export
