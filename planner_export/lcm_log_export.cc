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
  while (const lcm::LogEvent* ev = log.readNextEvent()) {
    ++result.events;
    if (ev->channel == "CF_PATH") {
      cfid::cf_path_t msg;
      if (msg.decode(ev->data, 0, ev->datalen) < 0) {
        ++result.decode_errors;
        continue;
      }
      exporter.on_path(msg);
    } else if (ev->channel == "CF_MODEL") {
      cfid::cf_model_t msg;
      if (msg.decode(ev->data, 0, ev->datalen) < 0) {
        ++result.decode_errors;
        continue;
      }
      exporter.on_model(msg);
    }
  }
  exporter.flush();  // the end of the log ends the last demonstration
  result.plans = exporter.written();
  result.counters = exporter.counters();
  return result;
}

}  // namespace cfid::planner_export
