// Progress of the model builder's stages, for a bar with an estimate of the time left.
#pragma once

#include <atomic>
#include <functional>
#include <mutex>
#include <string>

namespace cfid::model {

// (stage, done, total): done 0 when the stage starts, as work finishes, and done == total when
// it ends. Work is counted in units of roughly equal cost (items weighted by their size), so
// that done / total is the share of the time. Calls come from one thread at a time (any of
// the builder's threads).
using StageFn = std::function<void(const std::string& stage, long done, long total)>;

// Counts a stage's finished work from any thread and passes them on to a StageFn, one call at
// a time (a call is skipped while another thread is in one; the end is never skipped).
class StageCounter {
 public:
  StageCounter(const StageFn& fn, std::string stage, long total)
      : fn_(fn), stage_(std::move(stage)), total_(total) {
    if (fn_) fn_(stage_, 0, total_);
  }
  ~StageCounter() {
    if (!fn_) return;
    std::lock_guard<std::mutex> lock(mutex_);
    fn_(stage_, total_, total_);
  }
  StageCounter(const StageCounter&) = delete;
  StageCounter& operator=(const StageCounter&) = delete;
  void add(long n = 1) {
    const long done = done_ += n;
    if (!fn_ || done >= total_) return;
    std::unique_lock<std::mutex> lock(mutex_, std::try_to_lock);
    if (lock.owns_lock()) fn_(stage_, done, total_);
  }

 private:
  const StageFn& fn_;
  std::string stage_;
  long total_;
  std::atomic<long> done_{0};
  std::mutex mutex_;
};

}  // namespace cfid::model

#include <cstdio>

namespace cfid::model {

// Shows StageFn progress to a person: on a terminal one bar line (stage, bar, percentage, time
// left) redrawn in place at most every 0.1 s and cleared when the stage ends; otherwise a plain
// line ("cones: 27%, about 8 s left") once 10 % more is done or 6 times `line_every` has
// passed, but never within `line_every` seconds of the last (a log gets about ten lines a
// stage). Either only once the stage has run for `after` seconds, so short stages show
// nothing. The time left is seconds_left(), once 1 % is done.
class ProgressPrinter {
 public:
  using Clock = std::function<double()>;  // seconds, monotonic
  ProgressPrinter(std::FILE* out, bool terminal, Clock clock = {}, double after = 1.0,
                  double line_every = 5.0);
  void operator()(const std::string& stage, long done, long total);

 private:
  std::FILE* out_;
  bool terminal_;
  Clock clock_;
  double after_, line_every_;
  std::string stage_;
  double start_ = 0, last_ = -1e300, last_share_ = -1;
  bool drawn_ = false;
};

// The time left of a stage that has done `done` of `total` units in `elapsed` seconds, at the
// rate so far: elapsed / done * (total - done); negative when nothing is done yet.
double seconds_left(double elapsed, long done, long total);

// "12 s", "3 min 05 s".
std::string format_duration(double seconds);

}  // namespace cfid::model
