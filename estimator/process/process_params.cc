#include "estimator/process/process_params.h"

#include <cmath>
#include <sstream>

#include "common/atomic_file.h"
#include "common/errors.h"
#include "common/yaml_params.h"

namespace cfid::process {

ProcessParams parse_process_params(const std::string& text, const std::string& file) {
  const YAML::Node document = yaml::load_string(text, file);
  ProcessParams p;
  if (!document || !document.IsMap() || !document["process"]) return p;
  const YAML::Node node = document["process"];
  if (node.IsNull()) return p;
  if (!node.IsMap()) throw InputError(yaml::where(file, node) + ": key 'process': expected a map");
  const std::string ctx = "process";
  yaml::check_keys(node, file, ctx,
                   {"ring_capacity", "lcm_queue_capacity", "out_queue_slots", "nominal_rate_hz",
                    "stale_timeout_s", "max_backlog_ms", "status_rate_hz", "model_rate_hz", "path_max_steps",
                    "path_refresh_hz", "skip_flagged", "priority", "filter_cpu", "io_cpu", "lock_memory", "channels"});
  yaml::read(node, "ring_capacity", p.ring_capacity, file, ctx);
  yaml::read(node, "lcm_queue_capacity", p.lcm_queue_capacity, file, ctx);
  yaml::read(node, "out_queue_slots", p.out_queue_slots, file, ctx);
  yaml::read(node, "nominal_rate_hz", p.nominal_rate_hz, file, ctx);
  yaml::read(node, "stale_timeout_s", p.stale_timeout_s, file, ctx);
  yaml::read(node, "max_backlog_ms", p.max_backlog_ms, file, ctx);
  yaml::read(node, "status_rate_hz", p.status_rate_hz, file, ctx);
  yaml::read(node, "model_rate_hz", p.model_rate_hz, file, ctx);
  yaml::read(node, "path_max_steps", p.path_max_steps, file, ctx);
  yaml::read(node, "path_refresh_hz", p.path_refresh_hz, file, ctx);
  yaml::read(node, "skip_flagged", p.skip_flagged, file, ctx);
  yaml::read(node, "priority", p.priority, file, ctx);
  yaml::read(node, "filter_cpu", p.filter_cpu, file, ctx);
  yaml::read(node, "io_cpu", p.io_cpu, file, ctx);
  yaml::read(node, "lock_memory", p.lock_memory, file, ctx);
  if (node["channels"]) {
    const YAML::Node ch = node["channels"];
    const std::string cctx = "process.channels";
    if (!ch.IsMap()) throw InputError(yaml::where(file, ch) + ": key 'process.channels': expected a map");
    yaml::check_keys(ch, file, cctx, {"wrench", "belief", "path", "model", "status", "object_pose"});
    yaml::read(ch, "wrench", p.channels.wrench, file, cctx);
    yaml::read(ch, "belief", p.channels.belief, file, cctx);
    yaml::read(ch, "path", p.channels.path, file, cctx);
    yaml::read(ch, "model", p.channels.model, file, cctx);
    yaml::read(ch, "status", p.channels.status, file, cctx);
    yaml::read(ch, "object_pose", p.channels.object_pose, file, cctx);
  }
  validate(p, file + ": process");
  return p;
}

void validate(const ProcessParams& p, const std::string& where) {
  std::ostringstream problems;
  auto bad = [&](const std::string& what) { problems << (problems.tellp() > 0 ? "; " : "") << what; };
  auto int_range = [&](const char* name, int v, int lo, int hi) {
    if (v < lo || v > hi)
      bad(std::string(name) + ": must be in " + std::to_string(lo) + ".." + std::to_string(hi) +
          ", got " + std::to_string(v));
  };
  auto positive = [&](const char* name, double v, double hi) {
    if (!std::isfinite(v) || v <= 0 || v > hi) {
      std::ostringstream m;
      m << name << ": must be in (0, " << hi << "], got " << v;
      bad(m.str());
    }
  };
  int_range("ring_capacity", p.ring_capacity, 2, 1 << 24);
  int_range("lcm_queue_capacity", p.lcm_queue_capacity, 1, 1 << 20);
  int_range("out_queue_slots", p.out_queue_slots, 8, 1 << 20);
  int_range("path_max_steps", p.path_max_steps, 1, 1 << 20);
  int_range("priority", p.priority, 2, 99);
  int_range("filter_cpu", p.filter_cpu, -1, 4095);
  int_range("io_cpu", p.io_cpu, -1, 4095);
  positive("nominal_rate_hz", p.nominal_rate_hz, 1e6);
  positive("stale_timeout_s", p.stale_timeout_s, 3600);
  positive("status_rate_hz", p.status_rate_hz, 1000);
  positive("model_rate_hz", p.model_rate_hz, 1000);
  positive("path_refresh_hz", p.path_refresh_hz, 1000);
  if (!(p.max_backlog_ms >= 0 && p.max_backlog_ms <= 60000)) {
    std::ostringstream m;
    m << "max_backlog_ms: must be in [0, 60000], got " << p.max_backlog_ms;
    bad(m.str());
  }
  for (const auto* ch : {&p.channels.wrench, &p.channels.belief, &p.channels.path,
                         &p.channels.model, &p.channels.status})
    if (ch->empty() || ch->size() > 63) bad("channels: names must have 1..63 characters");
  if (problems.tellp() > 0) throw InputError(where + ": " + problems.str());
}

ProcessParams load_process_params(const std::string& path) {
  return parse_process_params(read_file(path), path);
}

RealtimeParams realtime_for_filter(const ProcessParams& p, bool enabled) {
  RealtimeParams r;
  r.enabled = enabled;
  r.priority = p.priority;
  r.cpu = p.filter_cpu;
  r.lock_memory = p.lock_memory;
  return r;
}

RealtimeParams realtime_for_io(const ProcessParams& p, bool enabled) {
  RealtimeParams r;
  r.enabled = enabled;
  r.priority = p.priority - 1;
  r.cpu = p.io_cpu;
  r.lock_memory = false;  // once for the whole process, by the filter thread
  return r;
}

}  // namespace cfid::process
