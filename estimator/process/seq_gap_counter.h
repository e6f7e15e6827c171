// Counts the FT_WRENCH samples that never arrived, from the driver's seq numbers (consecutive
// per sample, lcmtypes/cfid_wrench_t.lcm): what udpm lost between the driver and this process.
#pragma once

#include <cstdint>

namespace cfid::process {

class SeqGapCounter {
 public:
  // How far back a seq below the newest still counts as the same stream: a datagram that
  // arrives late (counted lost when its successor came) is taken back off the loss, a repeated
  // one is counted as a duplicate. Further back, it is a new stream (a restarted driver counts
  // from 1 again), whose first seq is not compared with the old one's last.
  static constexpr int64_t kWindow = 64;

  // A jump ahead by more than this is no loss (over 17 minutes at 1 kHz): a new stream, e.g. a
  // second driver or a malformed seq, so that one bad message cannot inflate the count.
  static constexpr uint64_t kMaxGap = uint64_t{1} << 20;

  // Takes the seq of one wrench received (in arrival order).
  void add(int64_t seq);

  // Seqs between first() and last() that did not arrive: lost() + received == last - first + 1
  // for a stream without duplicates.
  uint64_t lost() const { return lost_; }
  uint64_t duplicates() const { return duplicates_; }  // a seq of the window received again
  uint64_t restarts() const { return restarts_; }      // new streams after the first
  bool empty() const { return !have_; }
  int64_t first() const { return first_; }            // the current stream's first seq
  int64_t last() const { return last_; }              // its newest seq

 private:
  bool have_ = false;
  int64_t first_ = 0;
  int64_t last_ = 0;
  uint64_t seen_ = 0;  // bit i: seq last_ - i arrived (i < kWindow)
  uint64_t lost_ = 0;
  uint64_t duplicates_ = 0;
  uint64_t restarts_ = 0;
};

}  // namespace cfid::process
