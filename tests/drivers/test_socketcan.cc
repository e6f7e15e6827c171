// SocketCAN's failure paths, both reachable on this machine: the real socket() call (this
// kernel has no PF_CAN, so it must say so plainly), and "no such interface" through an
// injected ioctl that fails with ENODEV as the kernel does for a missing can0.
#include <catch2/catch.hpp>

#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>
#include <vector>

#include "common/errors.h"
#include "drivers/transport/socketcan.h"

using namespace cfid::drivers;

namespace {
bool kernel_has_can() {
  int fd = ::socket(PF_CAN, SOCK_RAW, 1 /* CAN_RAW */);
  if (fd >= 0) ::close(fd);
  return fd >= 0;
}
std::string open_error(SocketCanTransport& t) {
  try {
    t.open();
  } catch (const cfid::IoError& e) {
    return e.what();
  }
  return "";
}
int fake_socket(int, int, int) { return ::socket(AF_UNIX, SOCK_DGRAM, 0); }
int enodev_ioctl(int, unsigned long, void*) {
  errno = ENODEV;
  return -1;
}
int eafnosupport_socket(int, int, int) {
  errno = EAFNOSUPPORT;
  return -1;
}
int ok_ioctl(int, unsigned long, void* arg) {
  static_cast<ifreq*>(arg)->ifr_ifindex = 3;
  return 0;
}
int any_bind(int, const void*, unsigned) { return 0; }
std::vector<can_filter> g_filters;  // what the transport set with CAN_RAW_FILTER
int recording_setsockopt(int, int level, int name, const void* value, unsigned len) {
  if (level == SOL_CAN_RAW && name == CAN_RAW_FILTER) {
    const auto* f = static_cast<const can_filter*>(value);
    g_filters.assign(f, f + len / sizeof(can_filter));
  }
  return 0;
}
// The kernel's rule (net/can/af_can.c): a frame passes a filter when
// (frame id & mask) == (filter id & mask), the flags being part of the id.
bool passes(const std::vector<can_filter>& filters, uint32_t frame_id) {
  if (filters.empty()) return true;
  for (const can_filter& f : filters)
    if ((frame_id & f.can_mask) == (f.can_id & f.can_mask)) return true;
  return false;
}
}  // namespace

TEST_CASE("socketcan: the receive filter lets the sensor's 16 IDs through and nothing else") {
  SocketCanParams p;
  p.interface = "can0";
  p.receive_id = 0x1A << 4;
  p.receive_mask = 0x7F0;
  SocketCanApi api = SocketCanApi::system();
  api.socket_fn = fake_socket;
  api.ioctl_fn = ok_ioctl;
  api.bind_fn = any_bind;
  api.setsockopt_fn = recording_setsockopt;
  g_filters.clear();
  SocketCanTransport t(p, api);
  t.open();
  REQUIRE(g_filters.size() == 1);
  for (uint32_t id = 0; id <= CAN_SFF_MASK; ++id) {
    INFO(id);
    CHECK(passes(g_filters, id) == ((id >> 4) == 0x1A));
    CHECK_FALSE(passes(g_filters, id | CAN_RTR_FLAG));  // remote frames
  }
  CHECK_FALSE(passes(g_filters, (0x1A << 4) | CAN_EFF_FLAG));  // an extended frame
  t.close();

  SocketCanParams all = p;
  all.receive_mask = 0;
  g_filters.clear();
  SocketCanTransport u(all, api);
  u.open();
  CHECK(g_filters.empty());  // no filter set: every frame
}

TEST_CASE("socketcan: no CAN support in this kernel, said plainly") {
  SocketCanParams p;
  p.interface = "can0";
  if (kernel_has_can()) {
    WARN("this kernel has CAN support: checking the message through an injected socket()");
    SocketCanApi api = SocketCanApi::system();
    api.socket_fn = eafnosupport_socket;
    SocketCanTransport t(p, api);
    const std::string e = open_error(t);
    CHECK(e.find("socketcan:can0: no CAN support in this kernel") == 0);
  } else {
    SocketCanTransport t(p);  // the real system calls
    const std::string e = open_error(t);
    INFO(e);
    CHECK(e.find("socketcan:can0: no CAN support in this kernel") == 0);
    CHECK(!t.connected());
  }
}

TEST_CASE("socketcan: a missing interface is 'no such interface'") {
  SocketCanParams p;
  p.interface = "can7";
  SocketCanApi api = SocketCanApi::system();
  api.socket_fn = fake_socket;
  api.ioctl_fn = enodev_ioctl;
  SocketCanTransport t(p, api);
  const std::string e = open_error(t);
  INFO(e);
  CHECK(e.find("socketcan:can7: no such interface 'can7'") == 0);
  CHECK(!t.connected());
  if (kernel_has_can()) {  // where the kernel can, the real path says the same
    SocketCanParams q;
    q.interface = "cfidnosuch0";
    SocketCanTransport real(q);
    CHECK(open_error(real).find("no such interface") != std::string::npos);
  }
}

TEST_CASE("socketcan: bad interface names are input errors") {
  SocketCanParams p;
  p.interface = "";
  CHECK_THROWS_AS(SocketCanTransport(p), cfid::InputError);
  p.interface = "a_much_too_long_name0";
  CHECK_THROWS_AS(SocketCanTransport(p), cfid::InputError);
}

// The frame path, on a socketpair standing in for the CAN socket (the kernel's struct
// can_frame goes over it unchanged): frames both ways, error frames (bus-off, restart,
// controller overflow) counted, a short read counted as malformed.
namespace {
int g_peer = -1;
int pair_socket(int, int, int) {
  int sv[2];
  if (::socketpair(AF_UNIX, SOCK_SEQPACKET | SOCK_NONBLOCK, 0, sv) != 0) return -1;
  g_peer = sv[1];
  return sv[0];
}
int index_ioctl(int, unsigned long, void* arg) {
  static_cast<ifreq*>(arg)->ifr_ifindex = 3;
  return 0;
}
int ok_bind(int, const void* addr, unsigned len) {
  const auto* a = static_cast<const sockaddr_can*>(addr);
  return (len == sizeof(sockaddr_can) && a->can_family == AF_CAN && a->can_ifindex == 3) ? 0 : -1;
}
int ok_setsockopt(int, int, int, const void*, unsigned) { return 0; }
void put(const can_frame& f) { REQUIRE(::write(g_peer, &f, sizeof f) == static_cast<ssize_t>(sizeof f)); }
}  // namespace

TEST_CASE("socketcan: frames, error frames and malformed reads on a stand-in socket") {
  SocketCanApi api{pair_socket, index_ioctl, ok_bind, ok_setsockopt};
  SocketCanParams p;
  p.interface = "can0";
  SocketCanTransport t(p, api);
  t.open();
  REQUIRE(t.connected());

  CanFrame out;
  out.id = 0x20;
  out.dlc = 0;
  REQUIRE(t.send(out));
  can_frame sent{};
  REQUIRE(::read(g_peer, &sent, sizeof sent) == static_cast<ssize_t>(sizeof sent));
  CHECK(sent.can_id == 0x20);
  CHECK(sent.can_dlc == 0);

  can_frame a{};
  a.can_id = 0x21;
  a.can_dlc = 6;
  const uint8_t data[6] = {1, 2, 3, 4, 5, 6};
  std::memcpy(a.data, data, 6);
  put(a);
  can_frame busoff{};
  busoff.can_id = CAN_ERR_FLAG | CAN_ERR_BUSOFF;
  busoff.can_dlc = CAN_ERR_DLC;
  put(busoff);
  can_frame restarted{};
  restarted.can_id = CAN_ERR_FLAG | CAN_ERR_RESTARTED;
  restarted.can_dlc = CAN_ERR_DLC;
  put(restarted);
  can_frame overflow{};
  overflow.can_id = CAN_ERR_FLAG | CAN_ERR_CRTL;
  overflow.can_dlc = CAN_ERR_DLC;
  overflow.data[1] = CAN_ERR_CRTL_RX_OVERFLOW;
  put(overflow);
  can_frame ext{};
  ext.can_id = CAN_EFF_FLAG | 0x1234567;
  ext.can_dlc = 1;
  put(ext);
  const char junk[5] = {1, 2, 3, 4, 5};
  REQUIRE(::write(g_peer, junk, 5) == 5);

  CanFrame got[8];
  const int n = t.receive(got, 8, 100000, -1);
  REQUIRE(n == 2);
  CHECK(got[0].id == 0x21);
  CHECK(got[0].dlc == 6);
  CHECK(got[0].data[5] == 6);
  CHECK(!got[0].extended);
  CHECK(got[1].extended);
  CHECK(got[1].id == 0x1234567);
  const TransportCounters& c = t.counters();
  CHECK(c.bus_off == 1);
  CHECK(c.restarts == 1);
  CHECK(c.frames_dropped == 1);
  CHECK(c.errors == 3);
  CHECK(c.malformed == 1);
  CHECK(c.frames_received == 2);
  CHECK(t.last_error().find("controller overflow") != std::string::npos);
  ::close(g_peer);
}
