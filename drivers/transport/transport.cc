#include "drivers/transport/transport.h"

#include <poll.h>
#include <time.h>

#include <cstdio>

namespace cfid::drivers {

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

std::string format_frame(const CanFrame& f) {
  char buf[64];
  int n = f.extended ? std::snprintf(buf, sizeof buf, "%08X#", f.id)
                     : std::snprintf(buf, sizeof buf, "%03X#", f.id);
  if (f.remote) {
    // candump's "123#R3": a remote frame's DLC follows the R (none when 0).
    n += f.dlc > 0 && f.dlc <= 8 ? std::snprintf(buf + n, sizeof buf - n, "R%d", f.dlc)
                                 : std::snprintf(buf + n, sizeof buf - n, "R");
  } else {
    for (int i = 0; i < f.dlc && i < 8; ++i) {
      n += std::snprintf(buf + n, sizeof buf - n, "%02X", f.data[i]);
    }
  }
  return std::string(buf, n);
}

int64_t wall_utime() {
  timespec ts;
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1000000 + ts.tv_nsec / 1000;
}

int64_t monotonic_us() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1000000 + ts.tv_nsec / 1000;
}

int wait_readable(int fd, int wake_fd, int64_t timeout_us) {
  pollfd fds[2];
  int n = 0;
  int fd_index = -1, wake_index = -1;
  if (fd >= 0) {
    fd_index = n;
    fds[n++] = {fd, POLLIN, 0};
  }
  if (wake_fd >= 0) {
    wake_index = n;
    fds[n++] = {wake_fd, POLLIN, 0};
  }
  if (timeout_us < 0) timeout_us = 0;
  timespec ts{static_cast<time_t>(timeout_us / 1000000),
              static_cast<long>((timeout_us % 1000000) * 1000)};
  int rc = ppoll(fds, n, &ts, nullptr);
  if (rc <= 0) return 0;
  int result = 0;
  if (fd_index >= 0) {
    if (fds[fd_index].revents & POLLIN) result |= 1;
    if (fds[fd_index].revents & (POLLHUP | POLLERR | POLLNVAL)) result |= 4;
  }
  if (wake_index >= 0 && (fds[wake_index].revents & POLLIN)) result |= 2;
  return result;
}

}  // namespace cfid::drivers
