// Build progress: the printer's bar and plain lines against a fake clock, and the counter
// from many threads.
#include <catch2/catch.hpp>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cmath>
#include <cstdlib>
#include <random>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "common/parallel_for.h"
#include "estimator/model/progress.h"

using namespace cfid::model;

namespace {

// Captures what a printer writes.
struct Capture {
  char* text = nullptr;
  size_t size = 0;
  std::FILE* file = open_memstream(&text, &size);
  ~Capture() {
    std::fclose(file);
    std::free(text);
  }
  std::string str() {
    std::fflush(file);
    return std::string(text, size);
  }
};

size_t count(const std::string& s, const std::string& what) {
  size_t n = 0;
  for (size_t at = s.find(what); at != std::string::npos; at = s.find(what, at + 1)) ++n;
  return n;
}

}  // namespace

TEST_CASE("plain progress lines: none in the first second, then every 5 s, time left by rate") {
  Capture out;
  double now = 100;
  ProgressPrinter p(out.file, false, [&] { return now; });
  p("cones", 0, 100);
  now += 0.5;
  p("cones", 10, 100);
  CHECK(out.str().empty());  // a stage shorter than a second shows nothing
  now = 102;                 // 2 s in, 20 of 100 done: 8 s left
  p("cones", 20, 100);
  CHECK(out.str() == "cones: 20%, about 8 s left\n");
  now = 104;
  p("cones", 40, 100);  // within 5 s of the last line: none
  CHECK(count(out.str(), "\n") == 1);
  now = 107.5;  // 7.5 s in, 75 done: 2.5 s left, rounded up
  p("cones", 75, 100);
  CHECK(out.str().find("cones: 75%, about 3 s left\n") != std::string::npos);
  p("cones", 100, 100);
  CHECK(count(out.str(), "\n") == 2);  // the end adds nothing (the summary line follows)
}

TEST_CASE("terminal bar: drawn in place, cleared at the end of the stage") {
  Capture out;
  double now = 0;
  ProgressPrinter p(out.file, true, [&] { return now; });
  p("similarity pairs", 0, 1000);
  now = 3;  // 3 s for half: 3 s left
  p("similarity pairs", 500, 1000);
  const std::string bar = out.str();
  CHECK(bar.rfind("\r\033[K", 0) == 0);
  CHECK(bar.find("[###############---------------]  50%, about 3 s left") != std::string::npos);
  CHECK(bar.find('\n') == std::string::npos);
  now = 3.05;  // redrawn at most every 0.1 s
  p("similarity pairs", 510, 1000);
  CHECK(out.str() == bar);
  p("similarity pairs", 1000, 1000);
  CHECK(out.str() == bar + "\r\033[K");
  // A short stage after it draws nothing.
  p("cones", 0, 10);
  p("cones", 10, 10);
  CHECK(out.str() == bar + "\r\033[K");
}

TEST_CASE("the time left of a linear run is the time it still needs") {
  // Any rate, any total, any moment: done units after done / rate seconds leave (total - done)
  // / rate seconds.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int k = 0; k < 1000; ++k) {
    const double rate = 0.5 + 1000 * u(rng);  // units per second
    const long total = 1 + static_cast<long>(1e6 * u(rng));
    const long done = static_cast<long>(total * u(rng));
    const double elapsed = done / rate;
    if (done == 0) {
      CHECK(seconds_left(elapsed, done, total) < 0);  // nothing to go by yet
      continue;
    }
    CHECK(seconds_left(elapsed, done, total) == Approx((total - done) / rate).epsilon(1e-9).margin(1e-9));
  }
  CHECK(seconds_left(10, 100, 100) == 0);
  CHECK(seconds_left(10, 50, 100) == Approx(10));
}

TEST_CASE("plain lines of a long linear stage: about one per 10 %, each with the true time left") {
  Capture out;
  double now = 0;
  ProgressPrinter p(out.file, false, [&] { return now; });
  const long total = 2000;  // 200 s at 10 units a second, updated every 0.1 s
  p("similarity pairs", 0, total);
  for (long done = 1; done < total; ++done) {
    now = done / 10.0;
    p("similarity pairs", done, total);
  }
  p("similarity pairs", total, total);
  const std::string text = out.str();
  const size_t lines = count(text, "\n");
  CHECK(lines >= 9);
  CHECK(lines <= 11);
  // Every line's time left is the run's remaining time, to the second it is rounded up to.
  // The first, a second in (0.5 % done), has no rate to go by yet.
  std::istringstream in(text);
  std::string line;
  REQUIRE(std::getline(in, line));
  CHECK(line == "similarity pairs: 0%, estimating the time left");
  const std::regex form(R"(similarity pairs: (\d+)%, about (?:(\d+) min )?(\d+) s left)");
  while (std::getline(in, line)) {
    std::smatch m;
    REQUIRE(std::regex_match(line, m, form));
    const int pct = std::stoi(m[1]);
    const int left = (m[2].matched ? 60 * std::stoi(m[2]) : 0) + std::stoi(m[3]);
    const double remaining = 200.0 * (100 - pct) / 100;
    CHECK(std::abs(left - remaining) <= 1.0 + 200 * 0.005);  // the share is rounded to 1 %
  }
}

TEST_CASE("durations read as seconds, then minutes") {
  CHECK(format_duration(0.2) == "1 s");
  CHECK(format_duration(59) == "59 s");
  CHECK(format_duration(125) == "2 min 05 s");
}

TEST_CASE("the stage counter adds work from many threads and always reports the end") {
  std::vector<long> seen;
  long last_total = 0;
  StageFn fn = [&](const std::string& stage, long done, long total) {
    CHECK(stage == "work");
    seen.push_back(done);
    last_total = total;
  };
  {
    StageCounter counter(fn, "work", 4000);
    std::vector<std::thread> threads;
    for (int t = 0; t < 4; ++t)
      threads.emplace_back([&] {
        for (int i = 0; i < 500; ++i) counter.add(2);
      });
    for (auto& t : threads) t.join();
  }
  REQUIRE(seen.size() >= 2);
  CHECK(seen.front() == 0);
  CHECK(seen.back() == 4000);
  CHECK(last_total == 4000);
  for (size_t i = 1; i + 1 < seen.size(); ++i) CHECK((seen[i] > 0 && seen[i] < 4000));
}

TEST_CASE("the builder's work queue runs every item once and rethrows the first error") {
  std::vector<int> order(1000);
  for (int i = 0; i < 1000; ++i) order[i] = 999 - i;
  std::vector<std::atomic<int>> runs(1000);
  std::vector<std::atomic<int>> by_thread(3);
  cfid::parallel_for_queued(order, 3, [&](int i, int t) {
    ++runs[i];
    ++by_thread[t];
  });
  for (int i = 0; i < 1000; ++i) CHECK(runs[i] == 1);
  CHECK(by_thread[0] + by_thread[1] + by_thread[2] == 1000);
  std::atomic<int> started{0};
  CHECK_THROWS_WITH(cfid::parallel_for_queued(order, 2,
                                              [&](int i, int) {
                                                ++started;
                                                if (i == 990) throw std::runtime_error("item 990");
                                                std::this_thread::sleep_for(std::chrono::microseconds(200));
                                              }),
                    "item 990");
  CHECK(started < 1000);  // no new item starts after the error
}
