#include "drivers/sensor/ati_rdt.h"

#include <netdb.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "common/errors.h"
#include "drivers/sensor/wrench_flags.h"
#include "drivers/transport/transport.h"

namespace cfid::drivers {

namespace {
uint32_t be32(const uint8_t* p) {
  return (static_cast<uint32_t>(p[0]) << 24) | (static_cast<uint32_t>(p[1]) << 16) |
         (static_cast<uint32_t>(p[2]) << 8) | p[3];
}
}  // namespace

void format_rdt_request(uint16_t command, uint32_t count, uint8_t out[8]) {
  out[0] = 0x12;
  out[1] = 0x34;
  out[2] = static_cast<uint8_t>(command >> 8);
  out[3] = static_cast<uint8_t>(command);
  out[4] = static_cast<uint8_t>(count >> 24);
  out[5] = static_cast<uint8_t>(count >> 16);
  out[6] = static_cast<uint8_t>(count >> 8);
  out[7] = static_cast<uint8_t>(count);
}

bool parse_rdt_record(const uint8_t* d, size_t size, RawSample& out, uint32_t& rdt_sequence, double cpf,
                      double cpt) {
  if (size != 36) return false;
  rdt_sequence = be32(d);
  out.sensor_seq = be32(d + 4);
  out.status = static_cast<int32_t>(be32(d + 8));
  out.flags = out.status != 0 ? flags::kSensorError : 0;
  for (int i = 0; i < 6; ++i) {
    const int32_t counts = static_cast<int32_t>(be32(d + 12 + 4 * i));
    out.gauges[i] = counts;
    out.wrench[i] = counts / (i < 3 ? cpf : cpt);
  }
  return true;
}

RdtStream::RdtStream(RdtParams params) : params_(std::move(params)) {
  if (params_.host.empty()) throw InputError("rdt: no host given (rdt:192.168.1.1)");
  if (params_.port < 1 || params_.port > 65535) throw InputError("rdt: port must be 1..65535");
  if (!(params_.counts_per_force > 0 && params_.counts_per_torque > 0)) {
    throw InputError("rdt: counts per force and torque must be > 0");
  }
}

RdtStream::~RdtStream() { close(); }

void RdtStream::open() {
  addrinfo hints{};
  hints.ai_family = AF_INET;
  hints.ai_socktype = SOCK_DGRAM;
  addrinfo* res = nullptr;
  const int rc = getaddrinfo(params_.host.c_str(), std::to_string(params_.port).c_str(), &hints, &res);
  if (rc != 0) throw IoError(describe() + ": cannot resolve the host: " + gai_strerror(rc));
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd_ < 0 || ::connect(fd_, res->ai_addr, res->ai_addrlen) != 0) {
    const int err = errno;
    freeaddrinfo(res);
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
    throw IoError(describe() + ": cannot open a UDP socket: " + std::strerror(err));
  }
  freeaddrinfo(res);
  restart_stream();
}

void RdtStream::restart_stream() {
  if (fd_ < 0) return;
  uint8_t req[8];
  format_rdt_request(0x0002, 0, req);
  if (::send(fd_, req, sizeof req, 0) != static_cast<ssize_t>(sizeof req)) {
    errors++;
    last_error = describe() + ": start request failed: " + std::strerror(errno);
  }
}

void RdtStream::close() {
  if (fd_ < 0) return;
  uint8_t req[8];
  format_rdt_request(0x0000, 0, req);
  (void)!::send(fd_, req, sizeof req, 0);
  ::close(fd_);
  fd_ = -1;
}

int RdtStream::receive(RawSample* out, int max, int64_t timeout_us, int wake_fd) {
  if (fd_ < 0) {
    wait_readable(-1, wake_fd, timeout_us);
    return 0;
  }
  if (!(wait_readable(fd_, wake_fd, timeout_us) & 1)) return 0;
  int n = 0;
  uint8_t buf[512];
  while (n < max) {
    const ssize_t got = ::recv(fd_, buf, sizeof buf, MSG_DONTWAIT);
    if (got < 0) {
      if (errno != EAGAIN && errno != EINTR) {
        errors++;  // e.g. ECONNREFUSED: nothing listens at the sensor's address
        last_error = describe() + ": " + std::strerror(errno);
      }
      break;
    }
    datagrams++;
    uint32_t seq = 0;
    RawSample s;
    if (!parse_rdt_record(buf, static_cast<size_t>(got), s, seq, params_.counts_per_force,
                          params_.counts_per_torque)) {
      malformed++;
      last_error = describe() + ": a datagram of " + std::to_string(got) + " bytes (36 expected)";
      continue;
    }
    if (have_sequence_ && seq != last_sequence_ + 1) {
      if (seq > last_sequence_) sequence_gaps += seq - last_sequence_ - 1;
    }
    have_sequence_ = true;
    last_sequence_ = seq;
    s.host_utime = wall_utime();
    out[n++] = s;
  }
  return n;
}

}  // namespace cfid::drivers
