// Demonstrations from LCM logs: what lcm::LogFile writes (cfid.wrench_t on FT_WRENCH) reads
// back as the same samples; other channels and undecodable events are skipped and counted.
#include <catch2/catch.hpp>

#include <lcm/lcm-cpp.hpp>
#include <unistd.h>

#include <cfid/wrench_t.hpp>

#include <cstdio>
#include <string>
#include <vector>

#include "common/errors.h"
#include "estimator/decode/identify.h"

TEST_CASE("read_demo reads FT_WRENCH events of an LCM log") {
  const std::string path = "/tmp/cfid-test-" + std::to_string(::getpid()) + ".lcmlog";
  {
    lcm::LogFile log(path, "w");
    REQUIRE(log.good());
    for (int k = 0; k < 50; ++k) {
      cfid::wrench_t msg{};
      msg.utime = 1000000000 + 1000 * k;
      msg.seq = k;
      for (int i = 0; i < 3; ++i) {
        msg.force[i] = k + i;
        msg.torque[i] = 0.01 * (k - i);
      }
      std::vector<uint8_t> buf(msg.getEncodedSize());
      msg.encode(buf.data(), 0, static_cast<int>(buf.size()));
      lcm::LogEvent e;
      e.eventnum = k;
      e.timestamp = msg.utime;
      e.channel = k == 10 ? "OTHER" : "FT_WRENCH";
      e.datalen = k == 20 ? 3 : static_cast<int32_t>(buf.size());  // event 20: truncated
      e.data = buf.data();
      REQUIRE(log.writeEvent(&e) == 0);
    }
  }
  cfid::decode::DemoReadReport report;
  const auto samples = cfid::decode::read_demo(path, "FT_WRENCH", &report);
  std::remove(path.c_str());
  CHECK(report.events == 49);
  CHECK(report.decode_errors == 1);
  REQUIRE(samples.size() == 48);
  CHECK(samples[0].t == Approx(0.0));
  CHECK(samples[1].t == Approx(0.001));
  CHECK(samples[5].w[0] == Approx(5));
  CHECK(samples[5].w[5] == Approx(0.01 * 3));
  CHECK_THROWS_AS(cfid::decode::read_demo("/nonexistent/x.lcmlog"), cfid::InputError);
}
