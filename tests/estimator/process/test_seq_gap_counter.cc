#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdint>
#include <random>
#include <set>
#include <vector>

#include "estimator/process/seq_gap_counter.h"

using cfid::process::SeqGapCounter;

TEST_CASE("seq gaps: a clean stream loses nothing, a gap counts every seq skipped") {
  SeqGapCounter c;
  CHECK(c.empty());
  for (int64_t s = 1; s <= 100; ++s) c.add(s);
  CHECK(c.lost() == 0);
  CHECK(c.first() == 1);
  CHECK(c.last() == 100);
  c.add(104);  // 101, 102, 103 missing
  CHECK(c.lost() == 3);
  c.add(1000);
  CHECK(c.lost() == 3 + 895);
  c.add(1000 + static_cast<int64_t>(SeqGapCounter::kMaxGap));
  CHECK(c.lost() == 3 + 895 + SeqGapCounter::kMaxGap - 1);
  CHECK(c.restarts() == 0);
}

TEST_CASE("seq gaps: a late seq is taken back off the loss, a repeated one is a duplicate") {
  SeqGapCounter c;
  for (int64_t s : {1, 2, 4, 5, 3}) c.add(s);
  CHECK(c.lost() == 0);
  CHECK(c.duplicates() == 0);
  c.add(4);
  CHECK(c.duplicates() == 1);
  CHECK(c.lost() == 0);
  // A seq before the stream's first (the stream was joined after its predecessor was sent):
  SeqGapCounter d;
  for (int64_t s : {10, 11, 7}) d.add(s);
  CHECK(d.first() == 7);
  CHECK(d.lost() == 2);  // 8, 9
}

TEST_CASE("seq gaps: a restarted count starts a new stream, not a loss") {
  SeqGapCounter c;
  for (int64_t s = 1; s <= 500; ++s) c.add(s);
  for (int64_t s = 1; s <= 10; ++s) c.add(s);
  CHECK(c.lost() == 0);
  CHECK(c.restarts() == 1);
  CHECK(c.first() == 1);
  CHECK(c.last() == 10);
  c.add(12);
  CHECK(c.lost() == 1);
}

TEST_CASE("seq gaps: a jump beyond kMaxGap or a hostile seq starts a new stream, lost nothing") {
  SeqGapCounter c;
  for (int64_t s = 1; s <= 100; ++s) c.add(s);
  c.add(100 + static_cast<int64_t>(SeqGapCounter::kMaxGap) + 1);
  CHECK(c.restarts() == 1);
  for (int64_t s : {INT64_MIN, INT64_MAX, int64_t{0}, INT64_MIN, int64_t{-5}}) c.add(s);
  CHECK(c.lost() == 0);
  CHECK(c.restarts() == 6);
  c.add(-3);
  CHECK(c.lost() == 1);  // -4
}

// The property: for a stream with random losses, reorders within the window and duplicates,
// lost() is the number of seqs in [first, last] that never arrived, computed from the set.
TEST_CASE("seq gaps: lost() matches the seqs missing from the set received (random streams)") {
  std::mt19937 rng(13);
  for (int trial = 0; trial < 200; ++trial) {
    const int n = 50 + static_cast<int>(rng() % 3000);
    const double p_loss = (rng() % 4) * 0.05;  // 0 .. 15 %
    std::vector<int64_t> sent;
    const int64_t start = 1 + static_cast<int64_t>(rng() % 1000);
    for (int64_t s = start; s < start + n; ++s)
      if (std::uniform_real_distribution<double>(0, 1)(rng) >= p_loss) sent.push_back(s);
    // Swaps of neighbours a few places apart (less than the window) and a few duplicates.
    for (size_t i = 0; i + 8 < sent.size(); i += 1 + rng() % 40)
      std::swap(sent[i], sent[i + 1 + rng() % 7]);
    for (int k = 0; k < 3 && sent.size() > 10; ++k) {
      const size_t i = 5 + rng() % (sent.size() - 5);
      sent.insert(sent.begin() + static_cast<long>(i), sent[i - 2]);
    }
    if (sent.empty()) continue;
    SeqGapCounter c;
    for (int64_t s : sent) c.add(s);
    const std::set<int64_t> got(sent.begin(), sent.end());
    const int64_t lo = *got.begin(), hi = *got.rbegin();
    INFO("trial " << trial << ", " << sent.size() << " received");
    REQUIRE(c.restarts() == 0);
    CHECK(c.first() == lo);
    CHECK(c.last() == hi);
    CHECK(c.lost() == static_cast<uint64_t>(hi - lo + 1) - got.size());
    CHECK(c.duplicates() == sent.size() - got.size());
  }
}
