// The cfid-estimator process' own parameters: `process:` in config/estimator.yaml (the
// `filter:` and `decoder:` sections belong to the filter and the decoders:
// estimator/config/estimator_config.h).
#pragma once

#include <cstddef>
#include <string>

#include "common/realtime.h"

namespace cfid::process {

struct Channels {
  std::string wrench = "FT_WRENCH";
  std::string belief = "CF_BELIEF";
  std::string path = "CF_PATH";
  std::string model = "CF_MODEL";
  std::string status = "CF_STATUS";
  // B's pose per wrench sample from the driver (publish_object_pose), the motion witness's
  // input; without it the filter runs on the wrench alone.
  std::string object_pose = "OBJECT_POSE";
};

struct ProcessParams {
  int ring_capacity = 4096;        // wrenches buffered between the LCM thread and the filter
  int lcm_queue_capacity = 1000;   // LCM's own queue for FT_WRENCH (LCM's default is 30)
  int out_queue_slots = 512;       // encoded messages waiting for the publisher thread
  double nominal_rate_hz = 1000;   // input rate: a step longer than 1/rate is a deadline miss
  double stale_timeout_s = 0.05;   // no wrench received for this long: input is stale, belief held
  // A wrench that waited in the ring longer than this is dropped unstepped (counted in
  // CF_STATUS.backlog_dropped), so that the filter's latency stays bounded when it falls
  // behind; 0: never dropped.
  double max_backlog_ms = 500;
  double status_rate_hz = 10;      // CF_STATUS (and the held CF_BELIEF while stale)
  double model_rate_hz = 1;        // CF_MODEL
  int path_max_steps = 1024;       // CF_PATH carries at most the newest this many steps
  // CF_PATH is re-published this often even when unchanged (its t_now advancing), so that a
  // lost message is recovered and the exporter sees a demonstration end at any end_after_s.
  double path_refresh_hz = 2;
  bool skip_flagged = true;        // skip wrenches flagged SATURATED, SENSOR_ERROR, INCOMPLETE or STALE
  // Applied with --realtime only (common/realtime.h): the filter thread at `priority`
  // pinned to `filter_cpu`, the LCM receive and publish threads at priority - 1 on `io_cpu`.
  int priority = 80;
  int filter_cpu = -1;
  int io_cpu = -1;
  bool lock_memory = true;
  Channels channels;
};

// Reads `process:` of an estimator config (absent: defaults). Unknown keys are InputError with
// file:line:col; validate() is called.
ProcessParams parse_process_params(const std::string& yaml_text, const std::string& file);
ProcessParams load_process_params(const std::string& path);
// Throws InputError naming every bad value ("process.ring_capacity: must be >= 2, got 0").
void validate(const ProcessParams& params, const std::string& where = "process");

// Realtime settings for one of the process' threads.
RealtimeParams realtime_for_filter(const ProcessParams& params, bool enabled);
RealtimeParams realtime_for_io(const ProcessParams& params, bool enabled);

}  // namespace cfid::process
