// One qhull run, for the cone facets (cone_facets.cc) and the convex hulls (convex_hull.cc):
// internal to estimator/model (qhull is a private dependency of cfid_model), so include it
// from .cc files only.
#pragma once

#include <cstdio>
#include <initializer_list>
#include <memory>
#include <string>
#include <vector>

extern "C" {
#include <libqhull_r/qhull_ra.h>
}

namespace cfid::model {

// One qhull run on row-major coordinates; frees qhull's memory when destroyed. qhull's messages
// go to a memory stream so that a failure can be reported in the exception.
class QhullRun {
 public:
  QhullRun(int dim, std::vector<double>& coords, const char* options);
  ~QhullRun();
  QhullRun(const QhullRun&) = delete;
  QhullRun& operator=(const QhullRun&) = delete;

  bool ok() const { return exit_code_ == 0; }
  qhT* get() { return qh_.get(); }
  // What went wrong (the first lines of qhull's messages), or the exit code.
  std::string message();

 private:
  std::unique_ptr<qhT> qh_;
  FILE* err_ = nullptr;
  char* err_text_ = nullptr;
  size_t err_size_ = 0;
  int exit_code_ = 0;
};

// Runs qhull with the first option set that succeeds (precision problems in 5-D and 6-D are
// usually cured by allowing wide merges, 'Q12', or by joggling the input, 'QJ'); nullptr when
// none does, `failure` then the first set's message.
std::unique_ptr<QhullRun> run_qhull(int dim, std::vector<double>& coords,
                                    std::initializer_list<const char*> option_sets,
                                    std::string& failure);

}  // namespace cfid::model
