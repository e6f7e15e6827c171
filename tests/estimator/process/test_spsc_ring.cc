#include <catch2/catch.hpp>

#include <thread>

#include "estimator/process/doorbell.h"
#include "estimator/process/spsc_ring.h"

using cfid::process::Doorbell;
using cfid::process::MessageRing;
using cfid::process::SpscRing;

TEST_CASE("the ring holds its capacity, refuses more and counts the overflows") {
  SpscRing<int> ring(3);
  CHECK(ring.empty());
  CHECK(ring.push(1));
  CHECK(ring.push(2));
  CHECK(ring.push(3));
  CHECK_FALSE(ring.push(4));
  CHECK_FALSE(ring.push(5));
  CHECK(ring.overflows() == 2);
  CHECK(ring.size() == 3);
  int v = 0;
  REQUIRE(ring.pop(v));
  CHECK(v == 1);
  CHECK(ring.push(6));  // wraps around
  for (int expected : {2, 3, 6}) {
    REQUIRE(ring.pop(v));
    CHECK(v == expected);
  }
  CHECK_FALSE(ring.pop(v));
  CHECK(ring.size() == 0);
}

TEST_CASE("one producer and one consumer thread pass every element in order") {
  constexpr int kCount = 100000;
  SpscRing<int64_t> ring(64);
  Doorbell bell;
  std::thread producer([&] {
    for (int64_t i = 0; i < kCount;) {
      if (!ring.push(i)) {
        std::this_thread::yield();
      } else {
        ++i;
        bell.ring();
      }
    }
  });
  int64_t expected = 0;
  bool in_order = true;
  while (expected < kCount) {
    const uint32_t seen = bell.value();
    int64_t v;
    if (ring.pop(v)) {
      in_order = in_order && v == expected;
      ++expected;
    } else {
      bell.wait(seen, 1000000);
    }
  }
  producer.join();
  CHECK(in_order);
  CHECK(expected == kCount);
  CHECK(ring.overflows() > 0);  // a 64-slot ring is full now and then: refused, not lost in order
}

TEST_CASE("the doorbell wakes a waiter and times out without one") {
  Doorbell bell;
  const auto t0 = std::chrono::steady_clock::now();
  bell.wait(bell.value(), 20000000);  // nobody rings: about 20 ms
  const double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  CHECK(waited >= 0.015);
  CHECK(waited < 1.0);
  const uint32_t seen = bell.value();
  std::thread ringer([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    bell.ring();
  });
  const auto t1 = std::chrono::steady_clock::now();
  bell.wait(seen, 5000000000LL);  // rung after ~5 ms, long before the 5 s timeout
  const double woke = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
  ringer.join();
  CHECK(woke < 2.0);
  CHECK(bell.value() != seen);
  // Rung before the wait: returns at once.
  const uint32_t before = bell.value();
  bell.ring();
  const auto t2 = std::chrono::steady_clock::now();
  bell.wait(before, 5000000000LL);
  CHECK(std::chrono::duration<double>(std::chrono::steady_clock::now() - t2).count() < 0.5);
}

TEST_CASE("the message ring hands over encoded bytes per slot") {
  MessageRing ring(3, 16);
  uint8_t* slot = ring.begin_write();
  REQUIRE(slot);
  slot[0] = 42;
  ring.commit(7, 1);
  REQUIRE(ring.begin_write());
  ring.commit(8, 16);
  CHECK(ring.full());
  CHECK(ring.begin_write() == nullptr);
  CHECK(ring.overflows() == 1);
  int channel = 0;
  const uint8_t* data = nullptr;
  size_t length = 0;
  REQUIRE(ring.peek(channel, data, length));
  CHECK(channel == 7);
  CHECK(length == 1);
  CHECK(data[0] == 42);
  ring.release();
  REQUIRE(ring.peek(channel, data, length));
  CHECK(channel == 8);
  ring.release();
  CHECK(ring.empty());
}
