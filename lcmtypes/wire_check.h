// Bounded checks of LCM messages before they are decoded, for every cfid type.
//
// LCM 1.3.1's generated C++ decoders trust the lengths and counts in a message: a string
// length <= 0 throws from std::string::assign, a negative count throws from resize, and a
// count of 2^31 allocates gigabytes before the decoder notices the message is short. Every
// message a cfid process or command receives from outside passes `check_wire<T>` first, which
// walks the encoding of T without allocating: the fingerprint, every string length (> 0,
// within the remaining bytes, NUL-terminated), every count (>= 0, with the remaining bytes
// able to hold that many elements) and the total size (exactly the message's size). Only then
// is the message decoded, and decode_checked never lets an exception out.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include <cfid/cf_belief_t.hpp>
#include <cfid/cf_model_t.hpp>
#include <cfid/cf_path_t.hpp>
#include <cfid/cf_progress_t.hpp>
#include <cfid/cf_status_t.hpp>
#include <cfid/ft_command_t.hpp>
#include <cfid/ft_raw_t.hpp>
#include <cfid/ft_status_t.hpp>
#include <cfid/object_pose_t.hpp>
#include <cfid/robot_state_t.hpp>
#include <cfid/wrench_t.hpp>

namespace cfid::wire {

// "" when `data` (size bytes) is a well-formed encoding of T, else what is wrong and at which
// byte ("model_hash: string length 0 at byte 12 (must be > 0)").
template <typename T>
std::string check_wire(const void* data, size_t size);

template <> std::string check_wire<cfid::wrench_t>(const void* data, size_t size);
template <> std::string check_wire<cfid::ft_raw_t>(const void* data, size_t size);
template <> std::string check_wire<cfid::ft_command_t>(const void* data, size_t size);
template <> std::string check_wire<cfid::robot_state_t>(const void* data, size_t size);
template <> std::string check_wire<cfid::object_pose_t>(const void* data, size_t size);
template <> std::string check_wire<cfid::ft_status_t>(const void* data, size_t size);
template <> std::string check_wire<cfid::cf_belief_t>(const void* data, size_t size);
template <> std::string check_wire<cfid::cf_model_t>(const void* data, size_t size);
template <> std::string check_wire<cfid::cf_path_t>(const void* data, size_t size);
template <> std::string check_wire<cfid::cf_status_t>(const void* data, size_t size);
template <> std::string check_wire<cfid::cf_progress_t>(const void* data, size_t size);

// A message's utime may lie at most this far ahead of its receipt (LCM's recv_utime, or a
// log event's timestamp): further is a sender's clock, or a hostile time, not a sample's.
constexpr int64_t kMaxAheadUs = 60'000'000;

// Why a message's utime cannot be the time of a sample: "utime is negative" (before 1970:
// no clock gives it, and differences of such times overflow), "utime is more than 60 s ahead
// of its receipt"; nullptr when it can. No overflow for any two values.
inline const char* utime_problem(int64_t utime, int64_t receipt) {
  if (utime < 0) return "utime is negative";
  int64_t ahead = 0;
  if (__builtin_sub_overflow(utime, receipt, &ahead) || ahead > kMaxAheadUs)
    return "utime is more than 60 s ahead of its receipt";
  return nullptr;
}

// Checks, then decodes into `out`. False (with *why set, naming the type) for a message that
// fails the check or the decoder ("cfid.cf_path_t: ..."); never throws, never allocates beyond the message's size.
template <typename T>
bool decode_checked(const void* data, size_t size, T& out, std::string* why = nullptr) {
  std::string problem = check_wire<T>(data, size);
  if (problem.empty()) {
    try {
      const int n = out.decode(data, 0, static_cast<int>(size));
      if (n < 0 || static_cast<size_t>(n) != size) problem = "the decoder refused it";
    } catch (const std::exception& e) {
      problem = std::string("the decoder failed: ") + e.what();
    }
  }
  if (problem.empty()) return true;
  if (why) *why = std::string("cfid.") + T::getTypeName() + ": " + problem;
  return false;
}

}  // namespace cfid::wire
