#include "estimator/process/seq_gap_counter.h"

namespace cfid::process {

static_assert(SeqGapCounter::kWindow == 64, "seen_ holds one bit per seq of the window");

void SeqGapCounter::add(int64_t seq) {
  // The difference of two int64 may overflow for a hostile seq; unsigned arithmetic wraps
  // instead of being undefined.
  const uint64_t ahead = static_cast<uint64_t>(seq) - static_cast<uint64_t>(last_);
  if (have_ && seq > last_ && ahead <= kMaxGap) {
    // Ahead: every seq in between is lost (until it turns up late).
    lost_ += ahead - 1;
    seen_ = ahead >= static_cast<uint64_t>(kWindow) ? 1 : (seen_ << ahead) | 1;
    last_ = seq;
    return;
  }
  if (have_ && seq <= last_ &&
      static_cast<uint64_t>(last_) - static_cast<uint64_t>(seq) < static_cast<uint64_t>(kWindow)) {
    const uint64_t bit = uint64_t{1} << (static_cast<uint64_t>(last_) - static_cast<uint64_t>(seq));
    if (seen_ & bit) {
      ++duplicates_;
    } else {
      seen_ |= bit;
      if (seq >= first_) {
        --lost_;  // counted lost when a later seq came first
      } else {
        // Before the stream's first: the stream starts here, and what lies between is lost.
        lost_ += static_cast<uint64_t>(first_) - static_cast<uint64_t>(seq) - 1;
        first_ = seq;
      }
    }
    return;
  }
  if (have_) ++restarts_;
  have_ = true;
  first_ = seq;
  last_ = seq;
  seen_ = 1;
}

}  // namespace cfid::process
