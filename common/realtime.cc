#include "common/realtime.h"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include <cerrno>
#include <cstring>

#include "common/errors.h"

namespace cfid {

void apply_realtime(const RealtimeParams& params, const std::string& thread_name) {
  if (!params.enabled) return;
  if (params.priority < 1 || params.priority > 99) {
    throw InputError("--realtime: priority " + std::to_string(params.priority) +
                     " is outside 1..99");
  }
  if (params.lock_memory && mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
    throw IoError("--realtime: mlockall failed for " + thread_name + ": " +
                  std::strerror(errno) + " (raise RLIMIT_MEMLOCK or run with CAP_IPC_LOCK)");
  }
  if (params.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(params.cpu, &set);
    int rc = pthread_setaffinity_np(pthread_self(), sizeof(set), &set);
    if (rc != 0) {
      throw IoError("--realtime: cannot pin " + thread_name + " to CPU " +
                    std::to_string(params.cpu) + ": " + std::strerror(rc));
    }
  }
  sched_param sp{};
  sp.sched_priority = params.priority;
  int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
  if (rc != 0) {
    throw IoError("--realtime: SCHED_FIFO priority " + std::to_string(params.priority) +
                  " for " + thread_name + ": " + std::strerror(rc) +
                  " (run as root, or grant CAP_SYS_NICE / an rtprio limit)");
  }
}

}  // namespace cfid
