// SocketCAN's failure paths, both reachable on this machine: the real socket() call (this
// kernel has no PF_CAN, so it must say so plainly), and "no such interface" through an
// injected ioctl that fails with ENODEV as the kernel does for a missing can0.
#include <catch2/catch.hpp>

#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <string>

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
}  // namespace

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
