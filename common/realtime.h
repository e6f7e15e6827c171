// The --realtime switch (after libfranka): SCHED_FIFO, mlockall and CPU affinity.
// Without it every process runs unprivileged, as tests and CI do.
#pragma once

#include <string>

namespace cfid {

struct RealtimeParams {
  bool enabled = false;
  int priority = 80;   // SCHED_FIFO priority, 1..99
  int cpu = -1;        // CPU to pin the calling thread to; -1 leaves affinity alone
  bool lock_memory = true;
};

// Applies the settings to the calling thread (and, for mlockall, the process).
// Throws cfid::IoError naming what failed (e.g. "SCHED_FIFO: Operation not permitted:
// run as root or grant CAP_SYS_NICE / rtprio in limits.conf").
void apply_realtime(const RealtimeParams& params, const std::string& thread_name);

}  // namespace cfid
