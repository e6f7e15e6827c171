// SocketCAN raw sockets (can0, vcan0, ...): frames, error frames (bus-off, controller
// restarts, overruns) and kernel queue drops (SO_RXQ_OVFL), reported in the counters.
// The system calls go through SocketCanApi so that tests can reach every failure path
// on a machine without CAN support.
#pragma once

#include <sys/types.h>

#include <cstdint>
#include <string>

#include "drivers/transport/transport.h"

namespace cfid::drivers {

struct SocketCanApi {
  int (*socket_fn)(int domain, int type, int protocol);
  int (*ioctl_fn)(int fd, unsigned long request, void* arg);
  int (*bind_fn)(int fd, const void* addr, unsigned len);
  int (*setsockopt_fn)(int fd, int level, int name, const void* value, unsigned len);
  static SocketCanApi system();
};

struct SocketCanParams {
  std::string interface;   // "can0"
  bool receive_own = false;
  // CAN_RAW_FILTER: the socket receives only standard data frames whose ID matches
  // receive_id under receive_mask (the sensor's IDs: a busy bus's other traffic never reaches
  // the decoder). receive_mask 0: every frame.
  uint32_t receive_id = 0;
  uint32_t receive_mask = 0;
};

class SocketCanTransport : public CanTransport {
 public:
  explicit SocketCanTransport(SocketCanParams params, SocketCanApi api = SocketCanApi::system());
  ~SocketCanTransport() override;

  // Throws IoError "socketcan:can0: no CAN support in this kernel (...)" when socket(PF_CAN)
  // fails for lack of the protocol family, "socketcan:can0: no such interface" on ENODEV.
  void open() override;
  void close() override;
  bool send(const CanFrame& frame) override;
  int receive(CanFrame* out, int max, int64_t timeout_us, int wake_fd) override;
  bool connected() const override { return fd_ >= 0; }
  std::string describe() const override { return "socketcan:" + params_.interface; }

 private:
  void handle_error_frame(uint32_t can_id, const uint8_t* data);
  SocketCanParams params_;
  SocketCanApi api_;
  int fd_ = -1;
  uint32_t last_drop_count_ = 0;
  bool was_open_ = false;       // reopen only what was opened once
  int64_t next_reopen_us_ = 0;
  int backoff_ms_ = 100;
  bool bus_off_ = false;
};

}  // namespace cfid::drivers
