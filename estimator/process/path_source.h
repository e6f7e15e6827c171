// What CF_PATH carries: the steps of an online sequence decoder, seen through a small
// interface so that the process does not depend on one decoder's internals. The adapter for
// the decoders of estimator/decode lives in decoder_path.h.
#pragma once

#include <cstddef>

#include <Eigen/Core>

#include "common/demo_csv.h"

namespace cfid::process {

struct PathStep {
  int cf = -1;
  double t_start = 0, t_end = 0;
  double confidence = 0;
  Wrench wrench_mean = Wrench::Zero();
  bool is_final = false;
};

class PathSource {
 public:
  virtual ~PathSource() = default;
  virtual const char* name() const = 0;  // "fixed-lag"
  // One filter step; true when the path changed (a step added, changed or finalised).
  // Must not allocate: it runs on the filter thread.
  virtual bool push(double t, const Eigen::VectorXd& cf_belief, double p_none, bool in_contact,
                    const Wrench& z) = 0;
  // The demonstration ended: every step becomes final. True when the path changed.
  virtual bool finish() = 0;
  virtual int n_steps() const = 0;
  virtual PathStep step(int i) const = 0;
  virtual double t_last_contact() const = 0;
  virtual bool in_contact() const = 0;
  virtual size_t bytes() const = 0;  // memory held, for the budget
};

}  // namespace cfid::process
