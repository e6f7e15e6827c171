// A lock-free single-producer single-consumer ring of fixed capacity (no allocation after
// construction). One thread pushes, one thread pops; a full ring refuses the push and counts
// an overflow, so that the producer (the LCM receive thread) never blocks and the consumer
// (the filter thread) never waits on a lock.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "common/demand.h"

namespace cfid::process {

template <typename T>
class SpscRing {
 public:
  // Holds up to `capacity` elements (>= 1).
  explicit SpscRing(size_t capacity) : slots_(capacity + 1), capacity_(capacity) {
    CFID_DEMAND(capacity >= 1);
  }
  SpscRing(const SpscRing&) = delete;
  SpscRing& operator=(const SpscRing&) = delete;

  // Producer side. False (and one more overflow) when full.
  bool push(const T& value) {
    const size_t head = head_.load(std::memory_order_relaxed);
    const size_t next = advance(head);
    if (next == tail_.load(std::memory_order_acquire)) {
      overflows_.fetch_add(1, std::memory_order_relaxed);
      return false;
    }
    slots_[head] = value;
    head_.store(next, std::memory_order_release);
    return true;
  }

  // Consumer side. False when empty.
  bool pop(T& out) {
    const size_t tail = tail_.load(std::memory_order_relaxed);
    if (tail == head_.load(std::memory_order_acquire)) return false;
    out = slots_[tail];
    tail_.store(advance(tail), std::memory_order_release);
    return true;
  }

  // Either side (a snapshot).
  size_t size() const {
    const size_t head = head_.load(std::memory_order_acquire);
    const size_t tail = tail_.load(std::memory_order_acquire);
    return head >= tail ? head - tail : head + slots_.size() - tail;
  }
  bool empty() const { return size() == 0; }
  size_t capacity() const { return capacity_; }
  uint64_t overflows() const { return overflows_.load(std::memory_order_relaxed); }
  size_t bytes() const { return slots_.size() * sizeof(T) + sizeof(*this); }

 private:
  size_t advance(size_t i) const { return i + 1 == slots_.size() ? 0 : i + 1; }

  std::vector<T> slots_;  // one spare slot tells full from empty
  const size_t capacity_;
  alignas(64) std::atomic<size_t> head_{0};  // next slot to write (producer)
  alignas(64) std::atomic<size_t> tail_{0};  // next slot to read (consumer)
  alignas(64) std::atomic<uint64_t> overflows_{0};
};

// Fixed-size byte messages for one channel each, single producer (the filter thread encodes
// into the slot in place) and single consumer (the publisher thread). Sized once.
class MessageRing {
 public:
  MessageRing(size_t slots, size_t slot_bytes)
      : bytes_(slots * slot_bytes), meta_(slots), slot_bytes_(slot_bytes), n_(slots) {
    CFID_DEMAND(slots >= 2 && slot_bytes >= 1);
  }
  MessageRing(const MessageRing&) = delete;
  MessageRing& operator=(const MessageRing&) = delete;

  size_t slot_bytes() const { return slot_bytes_; }
  size_t slots() const { return n_; }
  size_t bytes() const { return bytes_.size() + meta_.size() * sizeof(Meta) + sizeof(*this); }
  uint64_t overflows() const { return overflows_.load(std::memory_order_relaxed); }

  // Producer: the slot to encode into, or nullptr (and an overflow) when the ring is full.
  uint8_t* begin_write() {
    const size_t head = head_.load(std::memory_order_relaxed);
    if (advance(head) == tail_.load(std::memory_order_acquire)) {
      overflows_.fetch_add(1, std::memory_order_relaxed);
      return nullptr;
    }
    return bytes_.data() + head * slot_bytes_;
  }
  // Producer: publishes the slot returned by begin_write().
  void commit(int channel, size_t length) {
    CFID_DEMAND(length <= slot_bytes_);
    const size_t head = head_.load(std::memory_order_relaxed);
    meta_[head] = {channel, length};
    head_.store(advance(head), std::memory_order_release);
  }

  // Consumer: the oldest message, or false when empty; release() it after use.
  bool peek(int& channel, const uint8_t*& data, size_t& length) const {
    const size_t tail = tail_.load(std::memory_order_relaxed);
    if (tail == head_.load(std::memory_order_acquire)) return false;
    channel = meta_[tail].channel;
    length = meta_[tail].length;
    data = bytes_.data() + tail * slot_bytes_;
    return true;
  }
  void release() {
    const size_t tail = tail_.load(std::memory_order_relaxed);
    tail_.store(advance(tail), std::memory_order_release);
  }
  bool empty() const {
    return tail_.load(std::memory_order_acquire) == head_.load(std::memory_order_acquire);
  }
  bool full() const {
    return advance(head_.load(std::memory_order_acquire)) == tail_.load(std::memory_order_acquire);
  }

 private:
  struct Meta {
    int channel = 0;
    size_t length = 0;
  };
  size_t advance(size_t i) const { return i + 1 == n_ ? 0 : i + 1; }

  std::vector<uint8_t> bytes_;
  std::vector<Meta> meta_;
  const size_t slot_bytes_, n_;
  alignas(64) std::atomic<size_t> head_{0};
  alignas(64) std::atomic<size_t> tail_{0};
  alignas(64) std::atomic<uint64_t> overflows_{0};
};

}  // namespace cfid::process
