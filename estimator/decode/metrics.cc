#include "estimator/decode/metrics.h"

#include <algorithm>
#include <cmath>

#include "common/errors.h"
#include "common/yaml_params.h"

namespace cfid::decode {

Truth truth_from_labels(const std::vector<LabelSample>& labels, double min_run_s) {
  Truth t;
  std::vector<TruthSegment> runs;
  for (size_t k = 0; k < labels.size(); ++k) {
    const auto& l = labels[k];
    if (!runs.empty() && runs.back().cf == l.cf && k > 0 && labels[k - 1].cf == l.cf) {
      runs.back().t_end = l.t;
    } else {
      runs.push_back({l.cf, l.t, l.t});
    }
  }
  const double dt = labels.size() > 1 ? (labels.back().t - labels.front().t) / (labels.size() - 1) : 1e-3;
  for (const auto& r : runs) {
    if (r.cf == "none" || r.t_end - r.t_start + dt < min_run_s) continue;
    if (!t.segments.empty() && t.segments.back().cf == r.cf) t.segments.back().t_end = r.t_end;
    else t.segments.push_back(r);
  }
  for (const auto& s : t.segments) t.sequence.push_back(s.cf);
  return t;
}

Truth read_truth_json(const std::string& path) {
  const YAML::Node doc = cfid::yaml::load_file(path);
  Truth t;
  if (!doc.IsMap() || !doc["sequence"] || !doc["sequence"].IsSequence())
    throw InputError(path + ": expected a 'sequence' list (cfid-truth/1)");
  for (const auto& s : doc["sequence"]) t.sequence.push_back(s.as<std::string>());
  if (doc["segments"] && doc["segments"].IsSequence()) {
    for (const auto& s : doc["segments"]) {
      TruthSegment seg;
      seg.cf = cfid::yaml::get_string(s, "cf", path, "segments");
      seg.t_start = cfid::yaml::get_double(s, "t_start", path, "segments");
      seg.t_end = cfid::yaml::get_double(s, "t_end", path, "segments");
      t.segments.push_back(seg);
    }
  }
  return t;
}

int edit_distance(const std::vector<std::string>& a, const std::vector<std::string>& b) {
  std::vector<int> prev(b.size() + 1), cur(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) prev[j] = static_cast<int>(j);
  for (size_t i = 1; i <= a.size(); ++i) {
    cur[0] = static_cast<int>(i);
    for (size_t j = 1; j <= b.size(); ++j)
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
    prev.swap(cur);
  }
  return prev[b.size()];
}

Scores score_plan(const std::vector<DecodedStep>& steps, const model::Model& model,
                  const std::vector<LabelSample>& labels, const Truth& truth) {
  Scores s;
  int right = 0;
  size_t i = 0;
  for (const auto& l : labels) {
    if (l.cf == "none") continue;
    ++s.frames;
    while (i < steps.size() && steps[i].t_end < l.t) ++i;
    const bool inside = i < steps.size() && steps[i].t_start <= l.t && l.t <= steps[i].t_end;
    const std::string predicted = inside ? model.cfs[steps[i].cf].name : "none";
    right += predicted == l.cf ? 1 : 0;
  }
  s.frame_accuracy = s.frames ? static_cast<double>(right) / s.frames : 1.0;
  std::vector<std::string> seq;
  for (const auto& st : steps) seq.push_back(model.cfs[st.cf].name);
  s.exact_sequence = seq == truth.sequence;
  s.edit_distance = edit_distance(seq, truth.sequence);
  std::vector<double> predicted_edges;
  for (const auto& st : steps) {
    predicted_edges.push_back(st.t_start);
    predicted_edges.push_back(st.t_end);
  }
  double sum = 0;
  for (size_t k = 0; k < truth.segments.size(); ++k) {
    for (double edge : {truth.segments[k].t_start, truth.segments[k].t_end}) {
      if (predicted_edges.empty()) continue;
      double best = 1e300;
      for (double e : predicted_edges) best = std::min(best, std::abs(e - edge));
      sum += best;
      ++s.boundaries;
    }
  }
  s.boundary_error_s = s.boundaries ? sum / s.boundaries : 0;
  return s;
}

}  // namespace cfid::decode
