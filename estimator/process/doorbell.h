// Wakes a waiting thread without locks: a futex on a counter. The producer rings after each
// push; the consumer reads the counter, finds its queue empty, and waits until the counter
// moves (or a timeout). No lost wake-ups: the wait returns at once if the counter changed.
#pragma once

#include <atomic>
#include <cstdint>

namespace cfid::process {

class Doorbell {
 public:
  uint32_t value() const { return count_.load(std::memory_order_acquire); }
  // Wakes the waiter, if any (a syscall only when someone waits).
  void ring();
  // Waits until value() != seen, at most timeout_ns; spurious returns are allowed.
  void wait(uint32_t seen, int64_t timeout_ns);

 private:
  std::atomic<uint32_t> count_{0};
  std::atomic<uint32_t> waiters_{0};
};

}  // namespace cfid::process
