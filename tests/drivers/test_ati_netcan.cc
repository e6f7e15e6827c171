// The ATI Net CAN OEM protocol layer: recorded frames (candump) replayed through the
// decoder, malformed ones included; start-up reads against the emulator; status words.
#include <catch2/catch.hpp>

#include <cstring>

#include "common/errors.h"
#include <deque>

#include "drivers/sensor/ati_netcan.h"
#include "drivers/sensor/wrench_flags.h"
#include "drivers/transport/candump.h"
#include "tests/support/test_paths.h"

using namespace cfid::drivers;
using cfid::Wrench;

namespace {
// Identity matrix, CpF 100, CpT 1000: force = gauge / 100, torque = gauge / 1000 (by hand).
AtiCalibration simple_calibration() {
  AtiCalibration c;
  c.matrix.setIdentity();
  c.counts_per_force = 100;
  c.counts_per_torque = 1000;
  return c;
}

std::vector<RawSample> replay(const std::string& path, AtiNetCanDecoder& d, CandumpTransport& t) {
  t.open();
  std::vector<RawSample> out;
  CanFrame frames[8];
  RawSample s[2];
  while (!t.finished()) {
    int n = t.receive(frames, 8, 0, -1);
    for (int i = 0; i < n; ++i) {
      int k = d.on_frame(frames[i], s);
      for (int j = 0; j < k; ++j) out.push_back(s[j]);
    }
  }
  return out;
}
}  // namespace

TEST_CASE("candump lines parse, malformed ones are recognised") {
  auto l = parse_candump_line("(1700000000.123456) can0 123#DEADBEEF");
  REQUIRE(l.kind == CandumpLine::kFrame);
  CHECK(l.frame.id == 0x123);
  CHECK(l.frame.dlc == 4);
  CHECK(l.frame.data[0] == 0xDE);
  CHECK(l.frame.data[3] == 0xEF);
  CHECK(l.frame.device_utime == 1700000000123456LL);
  CHECK(l.interface == "can0");
  CHECK(parse_candump_line("(1.0) can0 12345678#01").frame.extended);
  CHECK(parse_candump_line("(1.0) can0 123#R").frame.remote);
  // A remote frame keeps its DLC through the writer (found by fuzz_candump).
  const CandumpLine r3 = parse_candump_line("(1.0) can0 123#R3");
  REQUIRE(r3.kind == CandumpLine::kFrame);
  CHECK(r3.frame.dlc == 3);
  CHECK(format_candump_line(r3.frame, "can0") == "(1.000000) can0 123#R3");
  CHECK(parse_candump_line(format_candump_line(r3.frame, "can0")).frame.dlc == 3);
  CHECK(parse_candump_line("(1.0) can0 20000040#0000000000000000").kind == CandumpLine::kErrorFrame);
  CHECK(parse_candump_line("").kind == CandumpLine::kBlank);
  for (const char* bad : {"garbage", "(1.0) can0", "(1.0) can0 123DEAD", "(1.0) can0 12#00",
                          "(1.0) can0 123#0", "(1.0) can0 123#GG", "(x) can0 123#00",
                          "(1.0) can0 123##100", "(1.0) can0 123#000102030405060708",
                          // times whose microseconds overflow int64 (found by fuzz_candump)
                          "(170000000700000000.123456) can0 123#DEADBEEF", "(inf) can0 123#00",
                          "(1e300) can0 123#00", "(10000000000.5) can0 123#00"}) {
    INFO(bad);
    CHECK(parse_candump_line(bad).kind == CandumpLine::kMalformed);
  }
  // Round trip of the writer through the parser.
  CanFrame f;
  f.id = 0x7F1;
  f.dlc = 2;
  f.data[0] = 0xAB;
  f.data[1] = 0x01;
  f.device_utime = 12000001;
  auto back = parse_candump_line(format_candump_line(f, "can1"));
  CHECK(back.frame.id == 0x7F1);
  CHECK(back.frame.data[0] == 0xAB);
  CHECK(back.frame.device_utime == 12000001);
}

TEST_CASE("a recorded session replays through the protocol layer with every fault counted") {
  const std::string path = cfid::test::source_dir() + "/tests/drivers/data/ati_session.log";
  AtiNetCanDecoder d(0);
  d.set_calibration(simple_calibration());
  CandumpParams p;
  p.path = path;
  p.speed = 0;
  CandumpTransport t(p);
  const std::vector<RawSample> s = replay(path, d, t);

  REQUIRE(s.size() == 6);
  // 1: status 0, SG0..5 = 1, 4, 2, 5, 3, 6
  CHECK(s[0].gauges == std::array<int32_t, 6>{1, 4, 2, 5, 3, 6});
  CHECK(s[0].flags == 0);
  CHECK(s[0].wrench[0] == Approx(0.01));
  CHECK(s[0].wrench[1] == Approx(0.04));
  CHECK(s[0].wrench[5] == Approx(0.006));
  // 2: status 0x8001 (watchdog reset + error), SG2 = 32767 and SG4 = -32768 saturated
  CHECK(s[1].gauges == std::array<int32_t, 6>{-1, -2, 32767, -3, -32768, -4});
  CHECK(s[1].status == 0x8001);
  CHECK(s[1].flags == (flags::kSaturated | flags::kSensorError));
  // 3: the first frame had DLC 7 (dropped): the second comes alone and cannot be paired;
  // never a mix of two answers: sample 2 held, flagged INCOMPLETE
  CHECK(s[2].gauges == s[1].gauges);
  CHECK((s[2].flags & flags::kIncomplete));
  // 4: a first frame (10, 11, 12) whose second never came before the next first frame: the
  // last complete sample held again
  CHECK(s[3].gauges == s[1].gauges);
  CHECK((s[3].flags & flags::kIncomplete));
  // 5: complete again
  CHECK(s[4].gauges == std::array<int32_t, 6>{20, 30, 21, 31, 22, 32});
  CHECK(s[4].flags == 0);
  CHECK(s[4].sensor_utime == 1700000000004200LL);
  // 6: after the trouble (stray IDs, unknown opcode, error frame, wrong DLCs, FD) still decodes
  CHECK(s[5].gauges == std::array<int32_t, 6>{-1, -4, -2, -5, -3, -6});
  CHECK(s[5].wrench[3] == Approx(-0.005));

  const SensorCounters& c = d.counters();
  CHECK(c.samples == 6);
  CHECK(c.wrong_dlc == 3);        // 000# DLC 7, 001# DLC 5, 001# DLC 2
  CHECK(c.stray_ids == 3);        // 123#, extended 12345678#, remote 001#R
  CHECK(c.unknown_opcodes == 1);  // 00A#0011 (002#00 is a row-read request: ignored)
  CHECK(c.incomplete == 2);
  CHECK(c.frames_lost == 2);    // the DLC-7 first frame's, and the second frame after (10, 11, 12)
  CHECK(c.frames_late == 0);
  CHECK(c.saturated == 3);      // samples 2, 3 and 4 (3 and 4 hold 2)
  CHECK(c.status_errors == 3);  // likewise: they hold 2's status word
  CHECK(t.counters().malformed == 2);  // the text line and the CAN FD line
  CHECK(t.counters().errors == 1);     // the bus-off error frame
}

TEST_CASE("polls without answers give STALE copies, half answers INCOMPLETE ones") {
  AtiNetCanDecoder d(3);
  d.set_calibration(simple_calibration());
  RawSample s[2];
  CHECK(d.on_poll(1, s) == 0);  // nothing to hold yet
  CanFrame a, b;
  AtiNetCanEmulator::gauge_frames(3, {100, 200, 300, 400, 500, 600}, 0, a, b);
  CHECK(a.id == 0x30);
  CHECK(b.id == 0x31);
  CHECK(d.on_frame(a, s) == 0);
  REQUIRE(d.on_frame(b, s) == 1);
  CHECK(s[0].flags == 0);
  CHECK(d.on_poll(2, s) == 0);  // answered: nothing to report
  REQUIRE(d.on_poll(3, s) == 1);  // this poll got nothing
  CHECK(s[0].flags == flags::kStale);
  CHECK(s[0].gauges == std::array<int32_t, 6>{100, 200, 300, 400, 500, 600});
  CHECK(d.on_frame(a, s) == 0);
  CHECK(d.on_poll(4, s) == 0);    // the second frame may still come: waited for
  REQUIRE(d.on_poll(5, s) == 1);  // it never came
  CHECK(s[0].flags == flags::kIncomplete);
  CHECK(s[0].gauges == std::array<int32_t, 6>{100, 200, 300, 400, 500, 600});
  CHECK(d.counters().stale == 1);
  CHECK(d.counters().incomplete == 1);
  CHECK(d.counters().frames_lost == 3);  // poll 2's two frames (never answered), poll 3's second
  // a frame of base 0 on a bus where the sensor is base 3: stray
  CanFrame other = a;
  other.id = 0x00;
  CHECK(d.on_frame(other, s) == 0);
  CHECK(d.counters().stray_ids == 1);
}

TEST_CASE("status words decode to the manual's names") {
  CHECK(ati::describe_status(0) == "ok");
  CHECK(ati::describe_status(0x8001) == "watchdog reset");
  CHECK(ati::describe_status(0x8000 | (1 << 5) | (1 << 11)) == "supply too low, temperature too high");
  CHECK(ati::describe_status(1 << 14) == "CAN bus error");
  CHECK(ati::describe_status(0x8000) == "error (no detail bit)");
  CHECK(ati::force_unit_to_newton(2) == 1.0);
  CHECK(ati::force_unit_to_newton(1) == Approx(4.44822).epsilon(1e-5));
  CHECK(ati::torque_unit_to_newton_metre(1) == Approx(0.112985).epsilon(1e-5));
  CHECK(ati::force_unit_to_newton(9) == 0);
}

namespace {
// A bus with the emulator on the far side: what is sent is answered at once.
class EmulatedBus : public CanTransport {
 public:
  EmulatedBus(const AtiCalibration& c, AtiNetCanEmulator::Identity id) : emu_(c, id) {}
  void open() override {}
  void close() override {}
  bool send(const CanFrame& f) override {
    if (silent_opcode_ >= 0 && (f.id & 0xF) == static_cast<uint32_t>(silent_opcode_)) return true;
    CanFrame out[3];
    int n = emu_.respond(f, load, 0, out);
    for (int i = 0; i < n; ++i) q_.push_back(out[i]);
    // noise on the bus: another node's frame between the answers
    CanFrame other;
    other.id = 0x7E0;
    other.dlc = 1;
    q_.push_back(other);
    return true;
  }
  int receive(CanFrame* out, int max, int64_t, int) override {
    int n = 0;
    while (n < max && !q_.empty()) {
      out[n++] = q_.front();
      q_.pop_front();
    }
    return n;
  }
  bool connected() const override { return true; }
  std::string describe() const override { return "test:bus"; }
  Wrench load = Wrench::Zero();
  int silent_opcode_ = -1;

 private:
  AtiNetCanEmulator emu_;
  std::deque<CanFrame> q_;
};
}  // namespace

TEST_CASE("start-up reads recover serial, firmware, counts and the calibration matrix") {
  AtiCalibration c = simulated_calibration();
  c.matrix(2, 3) = 0.1234567f;  // a value that float32 carries inexactly: must equal its float
  AtiNetCanEmulator::Identity id;
  id.serial = "FT24680";
  id.firmware_major = 2;
  id.firmware_minor = 1;
  id.firmware_build = 517;
  id.base_id = 5;
  EmulatedBus bus(c, id);
  AtiReadOptions o;
  o.base_id = 5;
  AtiDeviceInfo info = read_ati_device_info(bus, o);
  CHECK(info.serial == "FT24680");
  CHECK(info.firmware == "2.1.517");
  CHECK(info.describe() == "ATI Net CAN OEM, serial FT24680, firmware 2.1.517");
  REQUIRE(info.calibration_read);
  CHECK(info.calibration.counts_per_force == 1000000);
  for (int r = 0; r < 6; ++r)
    for (int k = 0; k < 6; ++k) CHECK(info.calibration.matrix(r, k) == static_cast<double>(static_cast<float>(c.matrix(r, k))));

  // Emulated loads come back through gauges to within the gauge resolution.
  AtiNetCanDecoder d(5);
  d.set_calibration(info.calibration);
  Wrench load;
  load << 12.5, -3.25, 40.0, 0.75, -1.5, 0.2;
  bus.load = load;
  bus.send(d.gauge_request());
  CanFrame f[8];
  RawSample s[2];
  int n = bus.receive(f, 8, 0, -1);
  int got = 0;
  for (int i = 0; i < n; ++i) got += d.on_frame(f[i], s);
  REQUIRE(got == 1);
  for (int i = 0; i < 3; ++i) CHECK(std::abs(s[0].wrench[i] - load[i]) < 0.02);
  for (int i = 3; i < 6; ++i) CHECK(std::abs(s[0].wrench[i] - load[i]) < 0.001);
  CHECK(d.counters().stray_ids == 1);  // the other node's frame

  // A sensor that never answers the counts read: the error names the request.
  bus.silent_opcode_ = ati::kCountsPerUnit;
  o.timeout_ms = 5;
  o.retries = 2;
  try {
    read_ati_device_info(bus, o);
    FAIL("expected an IoError");
  } catch (const cfid::IoError& e) {
    CHECK(std::string(e.what()).find("read counts per unit") != std::string::npos);
    CHECK(std::string(e.what()).find("0x05") != std::string::npos);
  }
}

TEST_CASE("frames are paired by reply: a late second frame completes its own reply, never a mixed sample") {
  // The independent slcan peer's finding: a reply's second frame after the next poll gave a
  // sample of one reply's first half and the previous reply's second half (INCOMPLETE), and
  // the next, complete sample INCOMPLETE too.
  AtiNetCanDecoder d(0);
  d.set_calibration(simple_calibration());
  RawSample s[2];
  std::vector<RawSample> got;
  auto frame = [&](const CanFrame& f) {
    const int n = d.on_frame(f, s);
    for (int i = 0; i < n; ++i) got.push_back(s[i]);
  };
  auto poll = [&](int64_t t) {
    const int n = d.on_poll(t, s);
    for (int i = 0; i < n; ++i) got.push_back(s[i]);
  };
  auto reply = [](int k, CanFrame& a, CanFrame& b) {
    AtiNetCanEmulator::gauge_frames(0, {10 * k, 10 * k + 1, 10 * k + 2, 10 * k + 3, 10 * k + 4, 10 * k + 5}, 0, a, b);
  };
  auto gauges = [](int k) {
    return std::array<int32_t, 6>{10 * k, 10 * k + 1, 10 * k + 2, 10 * k + 3, 10 * k + 4, 10 * k + 5};
  };
  CanFrame a, b;
  // Poll 1, answered in time.
  poll(1000);
  reply(1, a, b);
  frame(a);
  frame(b);
  // Poll 2: its first frame in time, its second only after poll 3 was sent.
  poll(2000);
  reply(2, a, b);
  frame(a);
  poll(3000);
  frame(b);  // late
  CanFrame a3, b3;
  reply(3, a3, b3);
  frame(a3);
  frame(b3);
  // Poll 4: no answer by poll 5, then the whole answer, late; then poll 5's.
  poll(4000);
  poll(5000);
  CanFrame a4, b4, a5, b5;
  reply(4, a4, b4);
  reply(5, a5, b5);
  frame(a4);
  frame(b4);
  frame(a5);
  frame(b5);
  poll(6000);

  std::vector<RawSample> fresh;
  for (const auto& r : got)
    if (r.flags == 0) fresh.push_back(r);
  REQUIRE(fresh.size() == 5);
  for (int k = 1; k <= 5; ++k) {
    INFO("reply " << k);
    CHECK(fresh[k - 1].gauges == gauges(k));
  }
  // The one flagged sample: poll 4 unanswered by poll 5, a STALE copy of reply 3, not a mix.
  REQUIRE(got.size() == 6);
  CHECK(got[3].flags == flags::kStale);
  CHECK(got[3].gauges == gauges(3));
  const SensorCounters& c = d.counters();
  CHECK(c.incomplete == 0);
  CHECK(c.frames_lost == 0);
  CHECK(c.frames_late == 3);  // reply 2's second frame, both of reply 4's
  CHECK(c.stale == 1);
}

TEST_CASE("a reply that never completes gives a held copy, counted lost, not late") {
  AtiNetCanDecoder d(0);
  d.set_calibration(simple_calibration());
  RawSample s[2];
  CanFrame a, b, a2, b2;
  AtiNetCanEmulator::gauge_frames(0, {1, 2, 3, 4, 5, 6}, 0, a, b);
  AtiNetCanEmulator::gauge_frames(0, {7, 8, 9, 10, 11, 12}, 0, a2, b2);
  CHECK(d.on_poll(1, s) == 0);
  CHECK(d.on_frame(a, s) == 0);
  REQUIRE(d.on_frame(b, s) == 1);
  // The next reply's second frame is lost; a third reply begins.
  CHECK(d.on_poll(2, s) == 0);
  CHECK(d.on_frame(a2, s) == 0);
  CHECK(d.on_poll(3, s) == 0);  // waited for one poll
  REQUIRE(d.on_frame(a, s) == 1);  // the next first frame: reply 2 is lost
  CHECK(s[0].flags == flags::kIncomplete);
  CHECK(s[0].gauges == std::array<int32_t, 6>{1, 2, 3, 4, 5, 6});
  REQUIRE(d.on_frame(b, s) == 1);
  CHECK(s[0].flags == 0);
  CHECK(d.counters().frames_lost == 1);
  CHECK(d.counters().frames_late == 0);  // reply 3 answers poll 3, once reply 2 is given up
  CHECK(d.counters().incomplete == 1);
  // A sensor that stops answering: STALE copies, and its frames counted lost once they are
  // more than two polls overdue.
  for (int t = 4; t < 10; ++t) {
    REQUIRE(d.on_poll(t, s) == (t == 4 ? 0 : 1));
    if (t > 4) CHECK(s[0].flags == flags::kStale);
  }
  CHECK(d.counters().stale == 5);
  CHECK(d.counters().frames_lost == 1 + 2 * 4);
}
