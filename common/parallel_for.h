// Runs fn(i, t) for every i in [0, count) on `threads` threads (the calling thread is t = 0),
// t the thread's index for per-thread scratch; i is dealt round-robin (i % threads == t), so
// each i writes only its own slots. The first exception (by thread) is rethrown here after
// every thread has finished.
#pragma once

#include <algorithm>
#include <atomic>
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

namespace cfid {

// Runs fn(order[k], t) for every k on `threads` threads, each thread taking the next item as
// it finishes one: for items of very unequal cost (put the costly ones first). Which thread
// runs an item is not fixed, so fn must write only the item's own slots (or per-thread t
// scratch). After the first exception no new item starts; it is rethrown here.
inline void parallel_for_queued(const std::vector<int>& order, int threads,
                                const std::function<void(int, int)>& fn) {
  if (threads < 1) threads = 1;
  std::atomic<size_t> next{0};
  std::atomic<bool> failed{false};
  std::vector<std::exception_ptr> errors(static_cast<size_t>(threads));
  auto run = [&](int t) {
    try {
      for (size_t k = next++; k < order.size() && !failed; k = next++) fn(order[k], t);
    } catch (...) {
      errors[static_cast<size_t>(t)] = std::current_exception();
      failed = true;
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(run, t);
  run(0);
  for (auto& th : pool) th.join();
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
}

// Threads for the model builder's parallel stages: the machine's cores, at most 4.
inline int build_threads() {
  const unsigned hw = std::thread::hardware_concurrency();
  return static_cast<int>(std::max(1u, std::min(4u, hw)));
}

}  // namespace cfid
