// Demonstrations from LCM logs: what lcm::LogFile writes (cfid.wrench_t on FT_WRENCH) reads
// back as the same samples; other channels and undecodable events are skipped and counted.
// And the estimator config: both of its sections from one file.
#include <catch2/catch.hpp>

#include <lcm/lcm-cpp.hpp>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <cfid/wrench_t.hpp>

#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "common/errors.h"
#include "estimator/config/estimator_config.h"
#include "estimator/decode/decoder.h"
#include "estimator/decode/decoder_yaml.h"
#include "estimator/filter/filter_params.h"
#include "estimator/filter/filter_params_yaml.h"
#include "estimator/offline/demo_input.h"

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
  cfid::offline::DemoReadReport report;
  const auto samples = cfid::offline::read_demo(path, "FT_WRENCH", &report);
  std::remove(path.c_str());
  CHECK(report.events == 49);
  CHECK(report.decode_errors == 1);
  REQUIRE(samples.size() == 48);
  CHECK(samples[0].t == Approx(0.0));
  CHECK(samples[1].t == Approx(0.001));
  CHECK(samples[5].w[0] == Approx(5));
  CHECK(samples[5].w[5] == Approx(0.01 * 3));
  CHECK_THROWS_AS(cfid::offline::read_demo("/nonexistent/x.lcmlog"), cfid::InputError);
}

TEST_CASE("read_demo: hostile times first in the log do not shut out the rest") {
  const std::string path = "/tmp/cfid-test-times-" + std::to_string(::getpid()) + ".lcmlog";
  const int64_t t0 = 1000000000;
  // -2^63, 2^63 - 1 and an hour ahead of the log's time, then the driver's wrenches, one of
  // them repeated.
  const std::vector<int64_t> utimes = {INT64_MIN, INT64_MAX, t0 + 3600000000LL, t0, t0 + 1000, t0 + 1000, t0 + 2000};
  {
    lcm::LogFile log(path, "w");
    REQUIRE(log.good());
    for (size_t k = 0; k < utimes.size(); ++k) {
      cfid::wrench_t msg{};
      msg.utime = utimes[k];
      msg.seq = static_cast<int64_t>(k);
      std::vector<uint8_t> buf(msg.getEncodedSize());
      msg.encode(buf.data(), 0, static_cast<int>(buf.size()));
      lcm::LogEvent e;
      e.eventnum = static_cast<int64_t>(k);
      e.timestamp = t0 + 1000 * static_cast<int64_t>(k);
      e.channel = "FT_WRENCH";
      e.datalen = static_cast<int32_t>(buf.size());
      e.data = buf.data();
      REQUIRE(log.writeEvent(&e) == 0);
    }
  }
  cfid::offline::DemoReadReport report;
  const auto samples = cfid::offline::read_demo(path, "FT_WRENCH", &report);
  std::remove(path.c_str());
  CHECK(report.out_of_order == 4);
  REQUIRE(samples.size() == 3);
  CHECK(samples[0].t == Approx(0.0));
  CHECK(samples[2].t == Approx(0.002));
  REQUIRE(report.problems.size() == 4);
  CHECK(report.problems[0].find("event 1 (FT_WRENCH): utime is negative") != std::string::npos);
  CHECK(report.problems[1].find("event 2 (FT_WRENCH): utime is more than 60 s ahead") != std::string::npos);
}

TEST_CASE("one config file feeds both the filter and the decoder sections") {
  // Each section's loader must leave the document alone (a yaml-cpp node assigned to while it
  // aliases the document overwrites it), so that the other section is still there.
  const std::string path = "/tmp/cfid-test-config-" + std::to_string(::getpid()) + ".yaml";
  {
    std::ofstream out(path);
    out << "filter:\n  particles: 77\n  pose_move: 0.03\ndecoder:\n  method: fixed-lag\n"
           "  transition_penalty: 123\n  lag_s: 0.25\n";
  }
  cfid::filter::FilterParams fp = cfid::filter::load_filter_params(path);
  cfid::decode::DecoderParams dp = cfid::decode::load_decoder_params(path);
  CHECK(fp.particles == 77);
  CHECK(fp.pose_move == Approx(0.03));
  CHECK(dp.method == cfid::decode::Method::kFixedLag);
  CHECK(dp.transition_penalty == Approx(123));
  CHECK(dp.lag_s == Approx(0.25));
  // The same document through both parsers, in either order.
  const YAML::Node doc = YAML::LoadFile(path);
  const auto f1 = cfid::filter::parse_filter_params(doc, path);
  const auto d1 = cfid::decode::parse_decoder_params(doc, path);
  const auto f2 = cfid::filter::parse_filter_params(doc, path);
  CHECK(f1.particles == 77);
  CHECK(d1.transition_penalty == Approx(123));
  CHECK(f2.particles == 77);
  // And through the estimator config's one loader, which cfid-estimator and the offline
  // commands share.
  const cfid::config::EstimatorConfig c = cfid::config::load_estimator_config(path);
  CHECK(c.filter.particles == 77);
  CHECK(c.decoder.method == cfid::decode::Method::kFixedLag);
  CHECK(c.decoder.lag_s == Approx(0.25));
  ::unlink(path.c_str());
}
