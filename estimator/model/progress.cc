#include "estimator/model/progress.h"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace cfid::model {

std::string format_duration(double seconds) {
  char buf[32];
  seconds = std::max(0.0, seconds);
  if (seconds < 60) {
    std::snprintf(buf, sizeof buf, "%.0f s", std::ceil(seconds));
  } else {
    const long s = std::lround(seconds);
    std::snprintf(buf, sizeof buf, "%ld min %02ld s", s / 60, s % 60);
  }
  return buf;
}

double seconds_left(double elapsed, long done, long total) {
  if (done <= 0) return -1;
  return elapsed / static_cast<double>(done) * static_cast<double>(std::max(0L, total - done));
}

ProgressPrinter::ProgressPrinter(std::FILE* out, bool terminal, Clock clock, double after,
                                 double line_every)
    : out_(out), terminal_(terminal), clock_(std::move(clock)), after_(after), line_every_(line_every) {
  if (!clock_) {
    clock_ = [] {
      return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
    };
  }
}

void ProgressPrinter::operator()(const std::string& stage, long done, long total) {
  const double now = clock_();
  if (stage != stage_ || done == 0) {
    if (drawn_ && terminal_) std::fprintf(out_, "\r\033[K");
    stage_ = stage;
    start_ = now;
    last_ = -1e300;
    last_share_ = -1;
    drawn_ = false;
  }
  const bool end = total > 0 && done >= total;
  if (end) {
    if (drawn_ && terminal_) {
      std::fprintf(out_, "\r\033[K");
      std::fflush(out_);
    }
    drawn_ = false;
    stage_.clear();
    return;
  }
  const double elapsed = now - start_;
  if (elapsed < after_ || total <= 0) return;
  const double share = std::clamp(static_cast<double>(done) / static_cast<double>(total), 0.0, 1.0);
  if (terminal_) {
    if (now - last_ < 0.1) return;
  } else if (now - last_ < line_every_ || (share < last_share_ + 0.1 && now - last_ < 6 * line_every_)) {
    return;
  }
  last_ = now;
  last_share_ = share;
  // Under 1 % done the rate so far says little (a stage's set-up, a first slow item).
  const double left_s = share >= 0.01 ? seconds_left(elapsed, done, total) : -1;
  const std::string left =
      left_s >= 0 ? "about " + format_duration(left_s) + " left" : "estimating the time left";
  if (terminal_) {
    constexpr int kWidth = 30;
    const int filled = static_cast<int>(std::lround(share * kWidth));
    std::string bar(static_cast<size_t>(filled), '#');
    bar.append(static_cast<size_t>(kWidth - filled), '-');
    std::fprintf(out_, "\r\033[K%s [%s] %3.0f%%, %s", stage.c_str(), bar.c_str(), 100 * share,
                 left.c_str());
    drawn_ = true;
  } else {
    std::fprintf(out_, "%s: %.0f%%, %s\n", stage.c_str(), 100 * share, left.c_str());
  }
  std::fflush(out_);
}

}  // namespace cfid::model
