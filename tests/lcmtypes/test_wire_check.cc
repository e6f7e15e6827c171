// lcmtypes/wire_check.h: every well-formed message of every type passes and decodes; every
// truncation, extension, bad length and bad count is refused without an exception or a large
// allocation; random corruption never reaches a throwing decoder.
#include <catch2/catch.hpp>

#include <cstring>
#include <random>
#include <vector>

#include "lcmtypes/wire_check.h"

using namespace cfid;

namespace {

template <typename T>
std::vector<uint8_t> bytes_of(const T& m) {
  std::vector<uint8_t> b(static_cast<size_t>(m.getEncodedSize()));
  REQUIRE(m.encode(b.data(), 0, static_cast<int>(b.size())) == static_cast<int>(b.size()));
  return b;
}

void put_be32(std::vector<uint8_t>& b, size_t at, int32_t v) {
  const uint32_t u = static_cast<uint32_t>(v);
  for (int i = 0; i < 4; ++i) b[at + i] = static_cast<uint8_t>(u >> (24 - 8 * i));
}

cfid::cf_path_t sample_path() {
  cfid::cf_path_t p{};
  p.utime = 123;
  p.model_hash = "abcdef";
  p.decoder = "fixed-lag";
  p.t_now = 2;
  p.n_steps = 2;
  p.steps.resize(2);
  p.steps[1].cf = 1;
  return p;
}

cfid::cf_model_t sample_model() {
  cfid::cf_model_t m{};
  m.model_hash = "abc";
  m.task = "t";
  m.dim = 2;
  m.n_cf = 3;
  m.cf_names = {"a", "bb", "ccc"};
  m.n_edges = 2;
  m.edge_from = {0, 1};
  m.edge_to = {1, 2};
  return m;
}

cfid::cf_belief_t sample_belief() {
  cfid::cf_belief_t b{};
  b.model_hash = "h";
  b.n_cf = 4;
  b.probability = {0.1f, 0.2f, 0.3f, 0.4f};
  return b;
}

cfid::cf_status_t sample_status() {
  cfid::cf_status_t s{};
  s.model_hash = "h";
  s.last_error = "none";
  return s;
}

cfid::cf_progress_t sample_progress() {
  cfid::cf_progress_t p{};
  p.model_hash = "h";
  p.plan_source = "demo.csv";
  p.n_steps = 3;
  p.step = 1;
  p.step_cf = "B.v0/A.e2";
  p.left_step = -1;
  return p;
}

cfid::ft_status_t sample_ft_status() {
  cfid::ft_status_t s{};
  s.transport = "sim:x";
  s.sensor = "sensor";
  s.last_error = "";
  return s;
}

// Passes whole; every shorter and one longer size is refused; random corruption never throws
// out of decode_checked and whatever passes the check decodes.
template <typename T>
void check_type(const T& sample) {
  const std::vector<uint8_t> good = bytes_of(sample);
  INFO(T::getTypeName());
  CHECK(wire::check_wire<T>(good.data(), good.size()) == "");
  T out;
  CHECK(wire::decode_checked(good.data(), good.size(), out));
  CHECK(bytes_of(out) == good);
  for (size_t n = 0; n < good.size(); ++n) {
    std::string why;
    CHECK_FALSE(wire::decode_checked(good.data(), n, out, &why));
    CHECK(why.find(std::string("cfid.") + T::getTypeName() + ": ") == 0);
  }
  std::vector<uint8_t> longer = good;
  longer.push_back(0);
  CHECK_FALSE(wire::decode_checked(longer.data(), longer.size(), out));
  std::mt19937 rng(7);
  for (int trial = 0; trial < 3000; ++trial) {
    std::vector<uint8_t> b = good;
    const int flips = 1 + static_cast<int>(rng() % 4);
    for (int k = 0; k < flips; ++k) {
      // Mostly the bytes after the fingerprint (where the lengths are), sometimes anywhere.
      const size_t at = b.size() > 8 && rng() % 4 ? 8 + rng() % (b.size() - 8) : rng() % b.size();
      b[at] = static_cast<uint8_t>(rng());
    }
    T decoded;
    bool ok = false;
    REQUIRE_NOTHROW(ok = wire::decode_checked(b.data(), b.size(), decoded));
    if (wire::check_wire<T>(b.data(), b.size()).empty()) CHECK(ok);
  }
}

}  // namespace

TEST_CASE("every type: whole messages pass, truncated, extended and corrupted ones are refused") {
  check_type(cfid::wrench_t{});
  check_type(cfid::ft_raw_t{});
  check_type(cfid::ft_command_t{});
  check_type(cfid::robot_state_t{});
  check_type(cfid::object_pose_t{});
  check_type(sample_ft_status());
  check_type(sample_belief());
  check_type(sample_model());
  check_type(sample_path());
  check_type(sample_status());
  check_type(sample_progress());
}

TEST_CASE("a string length of 0 or below is refused before the decoder throws on it") {
  std::vector<uint8_t> b = bytes_of(sample_path());
  const size_t hash_len_at = 8 + 8;  // fingerprint, utime
  for (int32_t len : {0, -1, -100000}) {
    put_be32(b, hash_len_at, len);
    cfid::cf_path_t raw;
    // What LCM 1.3.1's generated decoder does with it: std::string::assign(..., len - 1) throws.
    CHECK_THROWS(raw.decode(b.data(), 0, static_cast<int>(b.size())));
    const std::string why = wire::check_wire<cfid::cf_path_t>(b.data(), b.size());
    CHECK(why.find("model_hash: string length " + std::to_string(len)) == 0);
  }
}

TEST_CASE("a string with a NUL before its end is refused (found by fuzz_lcm)") {
  cfid::cf_path_t path = sample_path();
  path.model_hash = std::string("abc\0def", 7);
  std::vector<uint8_t> b(path.getEncodedSize());
  // LCM 1.3.1's encoder writes strlen() + 1 bytes of the string: fewer than its size says.
  CHECK(path.encode(b.data(), 0, static_cast<int>(b.size())) < static_cast<int>(b.size()));
  std::vector<uint8_t> whole = bytes_of(sample_path());
  const size_t hash_at = 8 + 8 + 4;  // fingerprint, utime, length
  REQUIRE(whole.size() > hash_at + 2);
  whole[hash_at + 1] = 0;
  CHECK(wire::check_wire<cfid::cf_path_t>(whole.data(), whole.size()).find("model_hash: string holds a NUL") == 0);
  cfid::cf_path_t out;
  CHECK_FALSE(wire::decode_checked(whole.data(), whole.size(), out));
}

TEST_CASE("negative and huge counts are refused without allocating for them") {
  const cfid::cf_path_t p = sample_path();
  std::vector<uint8_t> b = bytes_of(p);
  const size_t n_steps_at = 8 + 8 + 4 + p.model_hash.size() + 1 + 4 + p.decoder.size() + 1 + 8 + 8 + 1 + 8 + 8;  // .. in_contact, run_id, first_step
  for (int32_t n : {-1, INT32_MIN, 3, INT32_MAX, 1 << 30}) {
    put_be32(b, n_steps_at, n);
    cfid::cf_path_t out;
    std::string why;
    CHECK_FALSE(wire::decode_checked(b.data(), b.size(), out, &why));
    CHECK(why.find("n_steps: count " + std::to_string(n)) != std::string::npos);
    CHECK(out.steps.capacity() == 0);  // the decoder never ran
  }
  // cf_model_t: a count of names beyond what the bytes can hold.
  const cfid::cf_model_t m = sample_model();
  std::vector<uint8_t> mb = bytes_of(m);
  const size_t n_cf_at = 8 + 8 + 4 + m.model_hash.size() + 1 + 4 + m.task.size() + 1 + 4;
  put_be32(mb, n_cf_at, INT32_MAX);
  CHECK(wire::check_wire<cfid::cf_model_t>(mb.data(), mb.size()).find("n_cf: count") == 0);
}

TEST_CASE("a message of another type is refused by its fingerprint") {
  const std::vector<uint8_t> w = bytes_of(cfid::wrench_t{});
  cfid::ft_raw_t raw;
  std::string why;
  CHECK_FALSE(wire::decode_checked(w.data(), w.size(), raw, &why));
  CHECK(why.find("fingerprint") != std::string::npos);
}

TEST_CASE("utime_problem: negative, far ahead of the receipt, no overflow for any values") {
  using cfid::wire::utime_problem;
  const int64_t now = 1700000000000000;
  CHECK(utime_problem(now, now) == nullptr);
  CHECK(utime_problem(0, now) == nullptr);  // far behind: for the time order to refuse
  CHECK(utime_problem(now + cfid::wire::kMaxAheadUs, now) == nullptr);
  CHECK(std::string(utime_problem(now + cfid::wire::kMaxAheadUs + 1, now)) == "utime is more than 60 s ahead of its receipt");
  CHECK(std::string(utime_problem(-1, now)) == "utime is negative");
  CHECK(std::string(utime_problem(INT64_MIN, now)) == "utime is negative");
  CHECK(std::string(utime_problem(INT64_MAX, now)) == "utime is more than 60 s ahead of its receipt");
  CHECK(std::string(utime_problem(INT64_MAX, INT64_MIN)) == "utime is more than 60 s ahead of its receipt");
  CHECK(utime_problem(INT64_MAX, INT64_MAX) == nullptr);
}
