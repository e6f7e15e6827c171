// slcan: the line parser on its own, then SlcanTransport over a pseudo-terminal against a
// small adapter written here (set-up commands, frames both ways, BEL, the device going away
// and coming back under the same path).
#include <catch2/catch.hpp>

#include <fcntl.h>
#include <poll.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "common/errors.h"
#include "drivers/transport/slcan.h"

using namespace cfid::drivers;

TEST_CASE("slcan parser: frames, replies, BEL and junk") {
  SlcanParser p;
  std::vector<SlcanEvent> ev;
  const std::string stream = "t1238DEADBEEF00112233\r\rz\r\aT1ABCDEF02A55A\rr7FF0\rR000000014\rV1013\r"
                             "t12\rx123\rt1239\rt800" "0\rt1238001122334455667788\r";
  // Fed one byte at a time: the result must not depend on how reads split the stream.
  for (char c : stream) p.feed(&c, 1, ev);
  REQUIRE(ev.size() == 13);
  CHECK(ev[0].kind == SlcanEvent::kFrame);
  CHECK(ev[0].frame.id == 0x123);
  CHECK(ev[0].frame.dlc == 8);
  CHECK(ev[0].frame.data[0] == 0xDE);
  CHECK(ev[0].frame.data[7] == 0x33);
  CHECK(ev[1].kind == SlcanEvent::kOk);
  CHECK(ev[2].kind == SlcanEvent::kAck);
  CHECK(ev[3].kind == SlcanEvent::kBell);
  CHECK(ev[4].kind == SlcanEvent::kFrame);
  CHECK(ev[4].frame.extended);
  CHECK(ev[4].frame.id == 0x1ABCDEF0);
  CHECK(ev[4].frame.dlc == 2);
  CHECK(ev[4].frame.data[1] == 0x5A);
  CHECK(ev[5].frame.remote);
  CHECK(ev[5].frame.id == 0x7FF);
  CHECK(ev[6].frame.remote);
  CHECK(ev[6].frame.extended);
  CHECK(ev[6].frame.dlc == 4);
  CHECK(ev[7].kind == SlcanEvent::kInfo);
  CHECK(ev[7].text == "V1013");
  for (int i = 8; i < 12; ++i) {
    INFO(i << ": " << ev[i].text);
    CHECK(ev[i].kind == SlcanEvent::kMalformed);  // short, unknown, DLC 9, ID 0x800
  }
  CHECK(ev[12].kind == SlcanEvent::kMalformed);  // DLC 8 with 9 bytes

  // Timestamps (Z1): 4 hex digits of ms after the data.
  ev.clear();
  const std::string stamped = "t00121234EA5F\r";
  p.feed(stamped.data(), stamped.size(), ev);
  REQUIRE(ev.size() == 1);
  REQUIRE(ev[0].kind == SlcanEvent::kFrame);
  CHECK(ev[0].frame.device_utime == 0xEA5F * 1000);
  ev.clear();
  const std::string too_late = "t00121234EA60\r";  // 60000 ms: out of range
  p.feed(too_late.data(), too_late.size(), ev);
  CHECK(ev[0].kind == SlcanEvent::kMalformed);

  // An endless line is cut, reported once, and parsing resumes.
  ev.clear();
  std::string junk(500, 'x');
  junk += "\rt0010\r\n";
  p.feed(junk.data(), junk.size(), ev);
  REQUIRE(ev.size() == 2);
  CHECK(ev[0].kind == SlcanEvent::kMalformed);
  CHECK(ev[1].kind == SlcanEvent::kFrame);
}

TEST_CASE("slcan frame commands are what the Lawicel protocol says") {
  CanFrame f;
  f.id = 0x0;
  f.dlc = 0;
  CHECK(SlcanParser::format_frame_command(f) == "t0000\r");
  f.id = 0x7A2;
  f.dlc = 3;
  f.data = {0x01, 0xAB, 0xFF};
  CHECK(SlcanParser::format_frame_command(f) == "t7A2301ABFF\r");
  f.extended = true;
  f.id = 0x12345;
  CHECK(SlcanParser::format_frame_command(f) == "T00012345301ABFF\r");
  CHECK(slcan_bitrate_command(1000000) == "S8");
  CHECK(slcan_bitrate_command(125000) == "S4");
  CHECK(slcan_bitrate_command(123).empty());
}

namespace {
// A Lawicel adapter on the master side of a pty, with its slave reachable through a
// symlink so that it can "unplug" and come back under the same name.
class FakeAdapter {
 public:
  explicit FakeAdapter(std::string link) : link_(std::move(link)) { plug(); }
  ~FakeAdapter() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
    if (master_ >= 0) ::close(master_);
    ::unlink(link_.c_str());
  }
  void plug() {
    int slave = -1;
    char name[256];
    REQUIRE(openpty(&master_, &slave, name, nullptr, nullptr) == 0);
    termios t;
    tcgetattr(slave, &t);
    cfmakeraw(&t);
    tcsetattr(slave, TCSANOW, &t);
    ::close(slave);  // the driver opens it by name
    ::unlink(link_.c_str());
    REQUIRE(::symlink(name, link_.c_str()) == 0);
    stop_ = false;
    thread_ = std::thread([this] { serve(); });
  }
  void unplug() {
    stop_ = true;
    thread_.join();
    ::close(master_);
    master_ = -1;
    ::unlink(link_.c_str());
  }
  std::vector<std::string> lines() {
    std::lock_guard<std::mutex> g(m_);
    return lines_;
  }
  std::atomic<bool> refuse_bitrate{false};
  std::atomic<bool> answer_with_bell{false};

 private:
  void reply(const std::string& s) { (void)!::write(master_, s.data(), s.size()); }
  void serve() {
    std::string line;
    while (!stop_) {
      pollfd p{master_, POLLIN, 0};
      if (::poll(&p, 1, 10) <= 0 || !(p.revents & POLLIN)) continue;
      char buf[256];
      ssize_t n = ::read(master_, buf, sizeof buf);
      if (n <= 0) continue;
      for (ssize_t i = 0; i < n; ++i) {
        if (buf[i] != '\r') {
          line.push_back(buf[i]);
          continue;
        }
        {
          std::lock_guard<std::mutex> g(m_);
          lines_.push_back(line);
        }
        if (line.empty()) {
          reply("\r");
        } else if (line[0] == 'S') {
          reply(refuse_bitrate ? "\a" : "\r");
        } else if (line == "V") {
          reply("V1013\r");
        } else if (line[0] == 't') {
          // an ATI-style answer to any frame: opcode 0 DLC 8, then 1 DLC 6
          if (answer_with_bell) {
            reply("\a");
          } else {
            reply("z\r");
            reply("t00080001000200030004\r" "t00160005000600FF\r");
          }
        } else {
          reply("\r");
        }
        line.clear();
      }
    }
  }
  std::string link_;
  int master_ = -1;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  std::mutex m_;
  std::vector<std::string> lines_;
};

std::string temp_link(const char* tag) {
  return "/tmp/cfid-test-slcan-" + std::to_string(::getpid()) + "-" + tag;
}

int receive_for(SlcanTransport& t, std::vector<CanFrame>& got, int64_t us) {
  const int64_t end = monotonic_us() + us;
  CanFrame f[16];
  while (monotonic_us() < end) {
    int n = t.receive(f, 16, 10000, -1);
    for (int i = 0; i < n; ++i) got.push_back(f[i]);
  }
  return static_cast<int>(got.size());
}
}  // namespace

TEST_CASE("slcan over a pty: set-up commands, frames both ways, BEL, close") {
  FakeAdapter adapter(temp_link("a"));
  SlcanParams p;
  p.device = temp_link("a");
  p.bitrate = 1000000;
  SlcanTransport t(p);
  t.open();
  CHECK(t.connected());
  CHECK(t.adapter_version() == "V1013");
  auto lines = adapter.lines();
  auto has = [&](const std::string& s) { return std::find(lines.begin(), lines.end(), s) != lines.end(); };
  CHECK(has("S8"));
  CHECK(has("O"));
  CHECK(has("C"));
  CHECK(std::find(lines.begin(), lines.end(), "S8") < std::find(lines.begin(), lines.end(), "O"));

  CanFrame req;
  REQUIRE(t.send(req));
  std::vector<CanFrame> got;
  receive_for(t, got, 200000);
  REQUIRE(got.size() == 2);
  CHECK(got[0].id == 0x000);
  CHECK(got[0].dlc == 8);
  CHECK(got[0].data[1] == 0x01);
  CHECK(got[1].id == 0x001);
  CHECK(got[1].dlc == 6);
  CHECK(got[1].data[5] == 0xFF);
  CHECK(got[0].host_utime > 0);
  CHECK(t.counters().frames_received == 2);

  adapter.answer_with_bell = true;
  REQUIRE(t.send(req));
  got.clear();
  receive_for(t, got, 100000);
  CHECK(got.empty());
  CHECK(t.counters().errors == 1);
  CHECK(t.last_error().find("BEL") != std::string::npos);

  t.close();
  CHECK(!t.connected());
  ::usleep(50000);  // let the adapter read it
  lines = adapter.lines();
  CHECK(lines.back() == "C");
}

TEST_CASE("slcan: a refused bit rate and a missing device are clear errors") {
  {
    FakeAdapter adapter(temp_link("b"));
    adapter.refuse_bitrate = true;
    SlcanParams p;
    p.device = temp_link("b");
    p.bitrate = 500000;
    SlcanTransport t(p);
    try {
      t.open();
      FAIL("expected IoError");
    } catch (const cfid::IoError& e) {
      CHECK(std::string(e.what()).find("refused 'S6'") != std::string::npos);
    }
  }
  SlcanParams p;
  p.device = "/dev/cfid-no-such-tty";
  SlcanTransport t(p);
  try {
    t.open();
    FAIL("expected IoError");
  } catch (const cfid::IoError& e) {
    CHECK(std::string(e.what()) == std::string("slcan:/dev/cfid-no-such-tty: no such device (No such file or directory)"));
  }
  p.bitrate = 33333;
  CHECK_THROWS_AS(SlcanTransport(p), cfid::InputError);
}

TEST_CASE("slcan: the device goes away and is reconnected with back-off") {
  FakeAdapter adapter(temp_link("c"));
  SlcanParams p;
  p.device = temp_link("c");
  p.reconnect_min_ms = 20;
  p.reconnect_max_ms = 80;
  SlcanTransport t(p);
  t.open();
  std::vector<CanFrame> got;
  REQUIRE(t.send(CanFrame{}));
  receive_for(t, got, 100000);
  REQUIRE(got.size() == 2);

  adapter.unplug();
  got.clear();
  receive_for(t, got, 300000);  // notices the hang-up, then retries and fails (no device)
  CHECK(!t.connected());
  CHECK(t.counters().reconnects == 0);
  CHECK(t.last_error().find("retry in") != std::string::npos);
  CHECK(!t.send(CanFrame{}));

  adapter.plug();
  receive_for(t, got, 400000);  // the back-off is at most 80 ms
  REQUIRE(t.connected());
  CHECK(t.counters().reconnects == 1);
  auto lines = adapter.lines();
  CHECK(std::count(lines.begin(), lines.end(), "O") >= 2);  // set up again after the return
  got.clear();
  REQUIRE(t.send(CanFrame{}));
  receive_for(t, got, 100000);
  CHECK(got.size() == 2);
}
