// A decoded step through the wire: to_wire, LCM's own encoder and decoder, from_wire.
#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "estimator/decode/path_wire.h"

using cfid::decode::DecodedStep;

TEST_CASE("a decoded step survives CF_PATH's encoding field by field", "[decode][wire]") {
  DecodedStep s;
  s.cf = 7;
  s.t_start = 12.25;
  s.t_end = 13.0625;
  s.confidence = 0.8125;
  for (int k = 0; k < 6; ++k) s.wrench_mean[k] = 0.5 * k - 1.25;
  s.is_final = false;
  s.samples = 812;  // an accumulator: not on the wire
  s.belief_sum = 660;

  cfid::cf_path_step_t wire{};
  cfid::decode::to_wire(s, wire);
  std::vector<uint8_t> bytes(static_cast<size_t>(wire.getEncodedSize()));
  REQUIRE(wire.encode(bytes.data(), 0, static_cast<int>(bytes.size())) == static_cast<int>(bytes.size()));
  cfid::cf_path_step_t back{};
  REQUIRE(back.decode(bytes.data(), 0, static_cast<int>(bytes.size())) == static_cast<int>(bytes.size()));

  const DecodedStep r = cfid::decode::from_wire(back);
  CHECK(r.cf == s.cf);
  CHECK(r.t_start == s.t_start);
  CHECK(r.t_end == s.t_end);
  CHECK(r.confidence == s.confidence);
  for (int k = 0; k < 6; ++k) CHECK(r.wrench_mean[k] == s.wrench_mean[k]);
  CHECK(r.is_final == s.is_final);
  CHECK(r.samples == 0);
  CHECK(r.belief_sum == 0);

  s.is_final = true;
  cfid::decode::to_wire(s, wire);
  CHECK(cfid::decode::from_wire(wire).is_final);
}
