// Shared by the process tests: a small model with facets, LCM message collection.
#pragma once

#include <lcm/lcm-cpp.hpp>

#include <chrono>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

#include <cfid/cf_belief_t.hpp>
#include <cfid/cf_model_t.hpp>
#include <cfid/cf_path_t.hpp>
#include <cfid/cf_status_t.hpp>
#include <cfid/wrench_t.hpp>

#include "common/wrench.h"
#include "estimator/model/cone_facets.h"
#include "estimator/model/model.h"
#include "tests/support/sim_test_models.h"

namespace cfid::test {

// The 2D corner model of the simulator tests, with every cone in facet form too.
inline model::Model corner_model_with_facets() {
  model::Model m = corner_model_2d();
  for (auto& cf : m.cfs) {
    for (auto& p : cf.poses) model::compute_facets(p.cone);
    Eigen::MatrixXd all(3, 0);
    for (auto& p : cf.poses) {
      Eigen::MatrixXd g(3, all.cols() + p.cone.generators.cols());
      g << all, p.cone.generators;
      all = g;
    }
    cf.resulting_cone.generators = model::extreme_generators(all);
    model::compute_facets(cf.resulting_cone);
  }
  return m;
}

inline cfid::wrench_t make_wrench(int64_t seq, const Wrench& w, int64_t utime = 0) {
  cfid::wrench_t msg{};
  msg.utime = utime ? utime : 1000 * seq;
  msg.seq = seq;
  for (int k = 0; k < 3; ++k) msg.force[k] = w[k], msg.torque[k] = w[3 + k];
  msg.status = cfid::wrench_t::BIASED | cfid::wrench_t::COMPENSATED;
  return msg;
}

// Collects every estimator message seen on an LCM instance (handlers run on whichever thread
// calls handle()).
class Collector {
 public:
  explicit Collector(lcm::LCM& lcm) {
    lcm.subscribe("CF_BELIEF", &Collector::on_belief, this)->setQueueCapacity(100000);
    lcm.subscribe("CF_STATUS", &Collector::on_status, this)->setQueueCapacity(1000);
    lcm.subscribe("CF_MODEL", &Collector::on_model, this)->setQueueCapacity(1000);
    lcm.subscribe("CF_PATH", &Collector::on_path, this)->setQueueCapacity(10000);
  }
  std::vector<cfid::cf_belief_t> beliefs() { return locked(beliefs_); }
  std::vector<cfid::cf_status_t> statuses() { return locked(statuses_); }
  std::vector<cfid::cf_model_t> models() { return locked(models_); }
  std::vector<cfid::cf_path_t> paths() { return locked(paths_); }

  // Waits up to `timeout_s` for `pred` (checked whenever a message arrives, and every 10 ms).
  bool wait_for(const std::function<bool()>& pred, double timeout_s) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    std::unique_lock<std::mutex> lock(mutex_);
    while (true) {
      lock.unlock();
      if (pred()) return true;
      lock.lock();
      if (std::chrono::steady_clock::now() >= deadline) return false;
      cv_.wait_for(lock, std::chrono::milliseconds(10));
    }
  }

 private:
  template <typename T>
  std::vector<T> locked(const std::vector<T>& v) {
    std::lock_guard<std::mutex> lock(mutex_);
    return v;
  }
  template <typename T>
  void add(std::vector<T>& v, const T* msg) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      v.push_back(*msg);
    }
    cv_.notify_all();
  }
  void on_belief(const lcm::ReceiveBuffer*, const std::string&, const cfid::cf_belief_t* m) { add(beliefs_, m); }
  void on_status(const lcm::ReceiveBuffer*, const std::string&, const cfid::cf_status_t* m) { add(statuses_, m); }
  void on_model(const lcm::ReceiveBuffer*, const std::string&, const cfid::cf_model_t* m) { add(models_, m); }
  void on_path(const lcm::ReceiveBuffer*, const std::string&, const cfid::cf_path_t* m) { add(paths_, m); }

  std::mutex mutex_;
  std::condition_variable cv_;
  std::vector<cfid::cf_belief_t> beliefs_;
  std::vector<cfid::cf_status_t> statuses_;
  std::vector<cfid::cf_model_t> models_;
  std::vector<cfid::cf_path_t> paths_;
};

}  // namespace cfid::test
