// Shared by the libFuzzer harnesses: a property check that traps (libFuzzer then saves the
// input as a crash), and a reader of the fuzzer's bytes for harnesses that take several
// values from one input.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>

#define CFID_FUZZ_CHECK(cond)                                                        \
  do {                                                                               \
    if (!(cond)) {                                                                   \
      std::fprintf(stderr, "fuzz property violated: %s (%s:%d)\n", #cond, __FILE__,  \
                   __LINE__);                                                        \
      __builtin_trap();                                                              \
    }                                                                                \
  } while (0)

namespace cfid::fuzz {

// Takes bytes off the front of the input; past the end it yields zeros.
class Bytes {
 public:
  Bytes(const uint8_t* data, size_t size) : p_(data), n_(size) {}
  uint8_t u8() { return n_ ? (--n_, *p_++) : 0; }
  uint16_t u16() { return static_cast<uint16_t>(u8() | (u8() << 8)); }
  uint32_t u32() { return u16() | (static_cast<uint32_t>(u16()) << 16); }
  int64_t i64() { return static_cast<int64_t>(u32() | (static_cast<uint64_t>(u32()) << 32)); }
  void take(void* out, size_t k) {
    const size_t m = k < n_ ? k : n_;
    std::memcpy(out, p_, m);
    std::memset(static_cast<uint8_t*>(out) + m, 0, k - m);
    p_ += m;
    n_ -= m;
  }
  std::string rest() {
    std::string s(reinterpret_cast<const char*>(p_), n_);
    p_ += n_;
    n_ = 0;
    return s;
  }
  size_t left() const { return n_; }

 private:
  const uint8_t* p_;
  size_t n_;
};

}  // namespace cfid::fuzz
