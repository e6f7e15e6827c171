#include "drivers/transport/socketcan.h"

#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "common/errors.h"

#ifndef SO_RXQ_OVFL
#define SO_RXQ_OVFL 40
#endif

namespace cfid::drivers {

namespace {
int sys_socket(int d, int t, int p) { return ::socket(d, t, p); }
int sys_ioctl(int fd, unsigned long r, void* a) { return ::ioctl(fd, r, a); }
int sys_bind(int fd, const void* a, unsigned l) {
  return ::bind(fd, static_cast<const sockaddr*>(a), static_cast<socklen_t>(l));
}
int sys_setsockopt(int fd, int level, int name, const void* v, unsigned l) {
  return ::setsockopt(fd, level, name, v, static_cast<socklen_t>(l));
}
}  // namespace

SocketCanApi SocketCanApi::system() { return {sys_socket, sys_ioctl, sys_bind, sys_setsockopt}; }

SocketCanTransport::SocketCanTransport(SocketCanParams params, SocketCanApi api)
    : params_(std::move(params)), api_(api) {
  if (params_.interface.empty()) throw InputError("socketcan: no interface given (socketcan:can0)");
  if (params_.interface.size() >= IFNAMSIZ) {
    throw InputError("socketcan:" + params_.interface + ": interface name longer than " +
                     std::to_string(IFNAMSIZ - 1) + " characters");
  }
}

SocketCanTransport::~SocketCanTransport() { close(); }

void SocketCanTransport::open() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  int fd = api_.socket_fn(PF_CAN, SOCK_RAW | SOCK_CLOEXEC | SOCK_NONBLOCK, CAN_RAW);
  if (fd < 0) {
    const int err = errno;
    if (err == EAFNOSUPPORT || err == EPROTONOSUPPORT || err == ENOPROTOOPT ||
        err == ESOCKTNOSUPPORT || err == EINVAL) {
      throw IoError(describe() + ": no CAN support in this kernel (socket(PF_CAN, SOCK_RAW, CAN_RAW): " +
                    std::strerror(err) + "; load the can and can_raw modules, or use slcan:)");
    }
    throw IoError(describe() + ": cannot create a CAN socket: " + std::strerror(err));
  }
  ifreq ifr{};
  std::strncpy(ifr.ifr_name, params_.interface.c_str(), IFNAMSIZ - 1);
  if (api_.ioctl_fn(fd, SIOCGIFINDEX, &ifr) < 0) {
    const int err = errno;
    ::close(fd);
    if (err == ENODEV) {
      throw IoError(describe() + ": no such interface '" + params_.interface +
                    "' (see `ip link show`; bring it up with `ip link set " + params_.interface +
                    " up type can bitrate 1000000`)");
    }
    throw IoError(describe() + ": cannot look up the interface: " + std::strerror(err));
  }
  if (params_.receive_mask != 0) {
    // Extended and remote frames never match: the flags are in the mask and not in the ID.
    can_filter filter{};
    filter.can_id = params_.receive_id & CAN_SFF_MASK;
    filter.can_mask = (params_.receive_mask & CAN_SFF_MASK) | CAN_EFF_FLAG | CAN_RTR_FLAG;
    if (api_.setsockopt_fn(fd, SOL_CAN_RAW, CAN_RAW_FILTER, &filter, sizeof filter) < 0) {
      const int err = errno;
      ::close(fd);
      throw IoError(describe() + ": cannot set the receive filter (CAN_RAW_FILTER): " +
                    std::strerror(err));
    }
  }
  const can_err_mask_t err_mask = CAN_ERR_MASK;
  api_.setsockopt_fn(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof err_mask);
  const int own = params_.receive_own ? 1 : 0;
  api_.setsockopt_fn(fd, SOL_CAN_RAW, CAN_RAW_RECV_OWN_MSGS, &own, sizeof own);
  const int one = 1;
  api_.setsockopt_fn(fd, SOL_SOCKET, SO_RXQ_OVFL, &one, sizeof one);
  api_.setsockopt_fn(fd, SOL_SOCKET, SO_TIMESTAMP, &one, sizeof one);
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = ifr.ifr_ifindex;
  if (api_.bind_fn(fd, &addr, sizeof addr) < 0) {
    const int err = errno;
    ::close(fd);
    throw IoError(describe() + ": cannot bind: " + std::strerror(err) +
                  (err == ENETDOWN ? " (the interface is down: ip link set " + params_.interface + " up)"
                                   : std::string()));
  }
  fd_ = fd;
  was_open_ = true;
}

void SocketCanTransport::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  was_open_ = false;
}

bool SocketCanTransport::send(const CanFrame& frame) {
  if (fd_ < 0) return false;
  can_frame f{};
  f.can_id = frame.id & (frame.extended ? CAN_EFF_MASK : CAN_SFF_MASK);
  if (frame.extended) f.can_id |= CAN_EFF_FLAG;
  if (frame.remote) f.can_id |= CAN_RTR_FLAG;
  f.can_dlc = frame.dlc > 8 ? 8 : frame.dlc;
  std::memcpy(f.data, frame.data.data(), 8);
  ssize_t n = ::write(fd_, &f, sizeof f);
  if (n != static_cast<ssize_t>(sizeof f)) {
    counters_.errors++;
    set_error(describe() + ": send failed: " + std::strerror(errno) +
              (errno == ENOBUFS ? " (transmit queue full: is the bus connected and terminated?)"
                                : std::string()));
    return false;
  }
  counters_.frames_sent++;
  return true;
}

void SocketCanTransport::handle_error_frame(uint32_t can_id, const uint8_t* data) {
  counters_.errors++;
  std::string what;
  if (can_id & CAN_ERR_BUSOFF) {
    counters_.bus_off++;
    bus_off_ = true;
    what += " bus-off";
  }
  if (can_id & CAN_ERR_RESTARTED) {
    counters_.restarts++;
    bus_off_ = false;
    what += " controller restarted";
  }
  if (can_id & CAN_ERR_CRTL) {
    if (data[1] & (CAN_ERR_CRTL_RX_OVERFLOW | CAN_ERR_CRTL_TX_OVERFLOW)) {
      counters_.frames_dropped++;
      what += " controller overflow";
    }
    if (data[1] & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE)) what += " error-passive";
    if (data[1] & (CAN_ERR_CRTL_RX_WARNING | CAN_ERR_CRTL_TX_WARNING)) what += " error-warning";
  }
  if (can_id & CAN_ERR_ACK) what += " no ACK (is anything else on the bus?)";
  if (can_id & CAN_ERR_PROT) what += " protocol violation";
  if (can_id & CAN_ERR_TRX) what += " transceiver";
  if (can_id & CAN_ERR_LOSTARB) what += " lost arbitration";
  if (can_id & CAN_ERR_TX_TIMEOUT) what += " TX timeout";
  if (what.empty()) what = " error frame";
  set_error(describe() + ":" + what);
}

int SocketCanTransport::receive(CanFrame* out, int max, int64_t timeout_us, int wake_fd) {
  if (fd_ < 0) {
    // The interface went down or away after a successful open: reopen with back-off.
    if (was_open_ && monotonic_us() >= next_reopen_us_) {
      try {
        open();
        counters_.reconnects++;
        set_error(describe() + ": reopened");
        backoff_ms_ = 100;
      } catch (const Error& e) {
        set_error(std::string(e.what()) + "; retry in " + std::to_string(backoff_ms_) + " ms");
        next_reopen_us_ = monotonic_us() + static_cast<int64_t>(backoff_ms_) * 1000;
        backoff_ms_ = std::min(5000, backoff_ms_ * 2);
      }
    }
    if (fd_ < 0) {
      wait_readable(-1, wake_fd, timeout_us);
      return 0;
    }
  }
  int n = 0;
  const int w = wait_readable(fd_, wake_fd, timeout_us);
  if (!(w & 1)) return 0;
  while (n < max) {
    can_frame f{};
    iovec iov{&f, sizeof f};
    alignas(cmsghdr) char control[CMSG_SPACE(sizeof(timeval)) + CMSG_SPACE(sizeof(uint32_t))];
    msghdr msg{};
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    msg.msg_control = control;
    msg.msg_controllen = sizeof control;
    ssize_t got = ::recvmsg(fd_, &msg, MSG_DONTWAIT);
    if (got < 0) {
      if (errno != EAGAIN && errno != EINTR) {
        counters_.errors++;
        set_error(describe() + ": read failed: " + std::strerror(errno));
        if (errno == ENETDOWN || errno == ENODEV) {
          ::close(fd_);
          fd_ = -1;
          next_reopen_us_ = monotonic_us() + static_cast<int64_t>(backoff_ms_) * 1000;
        }
      }
      break;
    }
    if (got != static_cast<ssize_t>(sizeof f)) {
      counters_.malformed++;
      continue;
    }
    int64_t stamp = 0;
    for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c; c = CMSG_NXTHDR(&msg, c)) {
      if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_TIMESTAMP) {
        timeval tv;
        std::memcpy(&tv, CMSG_DATA(c), sizeof tv);
        stamp = static_cast<int64_t>(tv.tv_sec) * 1000000 + tv.tv_usec;
      } else if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_RXQ_OVFL) {
        uint32_t drops = 0;
        std::memcpy(&drops, CMSG_DATA(c), sizeof drops);
        if (drops > last_drop_count_) counters_.frames_dropped += drops - last_drop_count_;
        last_drop_count_ = drops;
      }
    }
    if (f.can_id & CAN_ERR_FLAG) {
      handle_error_frame(f.can_id & CAN_ERR_MASK, f.data);
      continue;
    }
    CanFrame& o = out[n++];
    o.extended = (f.can_id & CAN_EFF_FLAG) != 0;
    o.remote = (f.can_id & CAN_RTR_FLAG) != 0;
    o.id = f.can_id & (o.extended ? CAN_EFF_MASK : CAN_SFF_MASK);
    o.dlc = f.can_dlc > 8 ? 8 : f.can_dlc;
    std::memcpy(o.data.data(), f.data, 8);
    o.host_utime = wall_utime();
    o.device_utime = stamp;
    counters_.frames_received++;
  }
  return n;
}

}  // namespace cfid::drivers
