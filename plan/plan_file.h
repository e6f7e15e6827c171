// Plan files (`cfid-plan/1`, docs/formats.md): the identified path through the CF graph as an
// assembly plan. Written atomically (common/atomic_file.h); read back by `cfid plan check`, an
// executor and the tests. The reader ignores keys it does not know. This library needs nothing
// of the estimator: an executor links it (and the model, for check.h) alone.
//
// Per-step guards for an executor (optional key `guard`), so that it can recognise arrival
// in a step's CF from a measured wrench alone. Choice: a reference into the model plus,
// when small enough, the CF's resulting cone inline:
//   guard:
//     cf_index: 3                 # index into the model named by `model:` (its content hash)
//     dim: 3                      # wrench dimension: 3 = (fx, fy, tz), 6 = (f, tau)
//     facets: [[...], ...]        # the resulting cone { w : facets w <= 0, complement w = 0 }
//     complement: [[...], ...]
// The inline cone is left out (`facets_in_model: true`) when it has more than
// kMaxInlineFacets facets; the executor then reads it from the model file by cf_index.
#pragma once

#include <Eigen/Core>

#include <string>
#include <vector>


namespace cfid::plan {

constexpr int kMaxInlineFacets = 256;

struct Guard {
  int cf_index = -1;
  int dim = 0;
  bool facets_in_model = false;
  Eigen::MatrixXd facets;      // k x dim
  Eigen::MatrixXd complement;  // e x dim
};

struct Step {
  std::string cf;
  std::vector<std::string> contacts;
  double t_start = 0, t_end = 0;
  double confidence = 0;
  Eigen::Matrix<double, 6, 1> wrench_mean = Eigen::Matrix<double, 6, 1>::Zero();
  // Optional key `gaps: [[t0, t1], ...]`: periods inside the step without contact or without
  // input (a stale sensor); the spec's "two consecutive steps never name the same CF" makes
  // one step of a CF held on both sides of such a gap.
  std::vector<std::pair<double, double>> gaps;
  Guard guard;  // cf_index < 0: none in the file
};

struct Plan {
  std::string task;
  std::string model_hash;
  std::string source;
  std::string created;  // ISO 8601 UTC
  std::string method;
  // Empty, or why the plan is not the whole demonstration ("the estimator run ended before
  // the demonstration did", "steps 1024..1030 of the path never reached the exporter"):
  // written as `truncated:`, absent otherwise.
  std::string truncated;
  std::vector<Step> steps;
};

// UTC now as 2026-12-13T21:40:00Z.
std::string utc_now_iso8601();

std::string format_plan(const Plan& plan);
// Atomic write; throws cfid::IoError naming the path.
void write_plan(const Plan& plan, const std::string& path);
// Throws cfid::InputError "PATH:LINE:COL: ..." for a malformed plan.
Plan parse_plan(const std::string& text, const std::string& name);
Plan read_plan(const std::string& path);

}  // namespace cfid::plan
