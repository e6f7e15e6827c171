// Runs fn(i, t) for every i in [0, count) on `threads` threads (the calling thread is t = 0),
// t the thread's index for per-thread scratch; i is dealt round-robin (i % threads == t), so
// each i writes only its own slots. The first exception (by thread) is rethrown here after
// every thread has finished.
#pragma once

#include <exception>
#include <functional>
#include <thread>
#include <vector>

namespace cfid {

inline void parallel_for(int count, int threads, const std::function<void(int, int)>& fn) {
  if (threads < 1) threads = 1;
  std::vector<std::exception_ptr> errors(static_cast<size_t>(threads));
  auto run = [&](int t) {
    try {
      for (int i = t; i < count; i += threads) fn(i, t);
    } catch (...) {
      errors[static_cast<size_t>(t)] = std::current_exception();
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(run, t);
  run(0);
  for (auto& th : pool) th.join();
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
}

}  // namespace cfid
