#include "lcmtypes/wire_check.h"

#include <cstring>

#include <limits>

namespace cfid::wire {
namespace {

// Walks an LCM encoding front to back with bounds; the first problem sticks.
class Walker {
 public:
  Walker(const void* data, size_t size) : p_(static_cast<const uint8_t*>(data)), size_(size) {}

  bool ok() const { return problem_.empty(); }
  size_t remaining() const { return size_ - pos_; }

  void fingerprint(int64_t expected) {
    if (!ok()) return;
    if (remaining() < 8) return fail("message of " + std::to_string(size_) + " bytes is shorter than a fingerprint");
    if (static_cast<int64_t>(be64()) != expected) {
      pos_ -= 8;
      fail("fingerprint is not this type's");
    }
  }
  void skip(size_t bytes, const char* field) {
    if (!ok()) return;
    if (remaining() < bytes) return fail(std::string(field) + ": message ends at byte " + std::to_string(size_));
    pos_ += bytes;
  }
  // An int32 count; fills *count. Each element takes at least `min_element_bytes`.
  void count(const char* field, int32_t* count, size_t min_element_bytes) {
    *count = 0;
    if (!ok()) return;
    if (remaining() < 4) return fail(std::string(field) + ": message ends at byte " + std::to_string(size_));
    const size_t at = pos_;
    const int32_t n = static_cast<int32_t>(be32());
    if (n < 0) return fail_at(at, std::string(field) + ": count " + std::to_string(n) + " is negative");
    if (static_cast<uint64_t>(n) * min_element_bytes > remaining())
      return fail_at(at, std::string(field) + ": count " + std::to_string(n) + " needs more than the " +
                             std::to_string(remaining()) + " bytes left");
    *count = n;
  }
  void string(const char* field) {
    if (!ok()) return;
    if (remaining() < 4) return fail(std::string(field) + ": message ends at byte " + std::to_string(size_));
    const size_t at = pos_;
    const int32_t len = static_cast<int32_t>(be32());
    if (len <= 0) return fail_at(at, std::string(field) + ": string length " + std::to_string(len) + " (must be > 0)");
    if (static_cast<size_t>(len) > remaining())
      return fail_at(at, std::string(field) + ": string length " + std::to_string(len) + " exceeds the " +
                             std::to_string(remaining()) + " bytes left");
    if (p_[pos_ + static_cast<size_t>(len) - 1] != 0)
      return fail_at(at, std::string(field) + ": string is not NUL-terminated");
    // LCM's encoder writes strlen() + 1 bytes: a NUL inside the string cannot come from it, and
    // the decoded string would re-encode shorter than getEncodedSize() says.
    if (std::memchr(p_ + pos_, 0, static_cast<size_t>(len) - 1) != nullptr)
      return fail_at(at, std::string(field) + ": string holds a NUL before its end");
    pos_ += static_cast<size_t>(len);
  }
  void strings(const char* field, int32_t n) {
    for (int32_t i = 0; i < n && ok(); ++i) string(field);
  }
  std::string finish() {
    if (ok() && pos_ != size_)
      fail(std::to_string(size_ - pos_) + " bytes after the end of the encoding (message of " +
           std::to_string(size_) + " bytes, encoding of " + std::to_string(pos_) + ")");
    return problem_;
  }

 private:
  uint32_t be32() {
    uint32_t v = 0;
    for (int i = 0; i < 4; ++i) v = (v << 8) | p_[pos_++];
    return v;
  }
  uint64_t be64() {
    uint64_t v = 0;
    for (int i = 0; i < 8; ++i) v = (v << 8) | p_[pos_++];
    return v;
  }
  void fail(const std::string& what) { fail_at(pos_, what); }
  void fail_at(size_t at, const std::string& what) {
    if (problem_.empty()) problem_ = what + " (at byte " + std::to_string(at) + ")";
  }

  const uint8_t* p_;
  size_t size_;
  size_t pos_ = 0;
  std::string problem_;
};

// Types without strings or variable arrays: the fingerprint and the exact size.
template <typename T>
std::string check_fixed(const void* data, size_t size) {
  Walker w(data, size);
  w.fingerprint(T::getHash());
  const T empty{};
  w.skip(static_cast<size_t>(empty.getEncodedSize()) - 8, "fields");
  return w.finish();
}

}  // namespace

template <> std::string check_wire<cfid::wrench_t>(const void* d, size_t n) { return check_fixed<cfid::wrench_t>(d, n); }
template <> std::string check_wire<cfid::ft_raw_t>(const void* d, size_t n) { return check_fixed<cfid::ft_raw_t>(d, n); }
template <> std::string check_wire<cfid::ft_command_t>(const void* d, size_t n) { return check_fixed<cfid::ft_command_t>(d, n); }
template <> std::string check_wire<cfid::robot_state_t>(const void* d, size_t n) { return check_fixed<cfid::robot_state_t>(d, n); }
template <> std::string check_wire<cfid::object_pose_t>(const void* d, size_t n) { return check_fixed<cfid::object_pose_t>(d, n); }

template <> std::string check_wire<cfid::ft_status_t>(const void* d, size_t n) {
  Walker w(d, n);
  w.fingerprint(cfid::ft_status_t::getHash());
  w.skip(8, "utime");
  w.string("transport");
  w.string("sensor");
  w.skip(8 + 8 * 7 + 4, "sample_rate_hz .. last_status_word");
  w.skip(6 * 8 + 1 + 1 + 8, "bias .. reconnects");
  w.string("last_error");
  w.skip(9 * 8, "stale_samples .. frames_late");
  return w.finish();
}

template <> std::string check_wire<cfid::cf_belief_t>(const void* d, size_t n) {
  Walker w(d, n);
  w.fingerprint(cfid::cf_belief_t::getHash());
  w.skip(16, "utime, wrench_seq");
  w.string("model_hash");
  int32_t n_cf = 0;
  w.count("n_cf", &n_cf, 4);
  w.skip(4 * static_cast<size_t>(n_cf), "probability");
  w.skip(4 + 4 + 4 + 4 + 1, "p_none .. stale");
  return w.finish();
}

template <> std::string check_wire<cfid::cf_model_t>(const void* d, size_t n) {
  Walker w(d, n);
  w.fingerprint(cfid::cf_model_t::getHash());
  w.skip(8, "utime");
  w.string("model_hash");
  w.string("task");
  w.skip(4, "dim");
  int32_t n_cf = 0, n_edges = 0;
  w.count("n_cf", &n_cf, 5);  // a string is at least its length and a NUL
  w.strings("cf_names", n_cf);
  w.count("n_edges", &n_edges, 8);
  w.skip(8 * static_cast<size_t>(n_edges), "edge_from, edge_to");
  return w.finish();
}

template <> std::string check_wire<cfid::cf_path_t>(const void* d, size_t n) {
  Walker w(d, n);
  w.fingerprint(cfid::cf_path_t::getHash());
  w.skip(8, "utime");
  w.string("model_hash");
  w.string("decoder");
  w.skip(8 + 8 + 1 + 8 + 8, "t_now .. first_step");
  const size_t step_bytes = static_cast<size_t>(cfid::cf_path_step_t{}._getEncodedSizeNoHash());
  int32_t n_steps = 0;
  w.count("n_steps", &n_steps, step_bytes);
  w.skip(step_bytes * static_cast<size_t>(n_steps), "steps");
  return w.finish();
}

template <> std::string check_wire<cfid::cf_progress_t>(const void* d, size_t n) {
  Walker w(d, n);
  w.fingerprint(cfid::cf_progress_t::getHash());
  w.skip(8 + 8, "utime, wrench_seq");
  w.string("model_hash");
  w.string("plan_source");
  w.skip(4 + 4, "n_steps, step");
  w.string("step_cf");
  w.skip(1 + 1 + 1 + 4 + 1 + 4 + 1 + 4 + 4, "state .. left_step");
  return w.finish();
}

template <> std::string check_wire<cfid::cf_status_t>(const void* d, size_t n) {
  Walker w(d, n);
  w.fingerprint(cfid::cf_status_t::getHash());
  w.skip(8, "utime");
  w.string("model_hash");
  w.skip(8 + 8 + 8 + 4 + 4 + 8 + 1 + 8 + 8 + 4 + 8 + 8 + 4 + 4, "input_rate_hz .. step_time_max_us");
  w.string("last_error");
  w.skip(8, "backlog_dropped");
  return w.finish();
}

}  // namespace cfid::wire
