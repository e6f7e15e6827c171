#include "estimator/process/doorbell.h"

#include <linux/futex.h>
#include <sys/syscall.h>
#include <time.h>
#include <unistd.h>

namespace cfid::process {

namespace {
long futex(std::atomic<uint32_t>* addr, int op, uint32_t value, const timespec* timeout) {
  static_assert(sizeof(std::atomic<uint32_t>) == sizeof(uint32_t), "futex needs a plain word");
  return syscall(SYS_futex, reinterpret_cast<uint32_t*>(addr), op, value, timeout, nullptr, 0);
}
}  // namespace

// ring and wait are a store-buffering pair (ring: count, then waiters; wait: waiters, then
// count): sequentially consistent, so that at least one side sees the other's store (with
// acquire/release both may read the old values, and the wake-up is lost until the timeout).
void Doorbell::ring() {
  count_.fetch_add(1, std::memory_order_seq_cst);
  if (waiters_.load(std::memory_order_seq_cst) > 0) futex(&count_, FUTEX_WAKE_PRIVATE, 1, nullptr);
}

void Doorbell::wait(uint32_t seen, int64_t timeout_ns) {
  if (timeout_ns <= 0) return;
  waiters_.fetch_add(1, std::memory_order_seq_cst);
  if (count_.load(std::memory_order_seq_cst) == seen) {
    timespec ts;
    ts.tv_sec = static_cast<time_t>(timeout_ns / 1000000000);
    ts.tv_nsec = static_cast<long>(timeout_ns % 1000000000);
    futex(&count_, FUTEX_WAIT_PRIVATE, seen, &ts);
  }
  waiters_.fetch_sub(1, std::memory_order_seq_cst);
}

}  // namespace cfid::process
