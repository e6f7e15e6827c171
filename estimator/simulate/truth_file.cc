#include "estimator/simulate/truth_file.h"

#include <algorithm>
#include <cstdio>
#include <sstream>

namespace cfid::simulate {
namespace {

std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      out += buf;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

}  // namespace

std::string format_truth_json(const SimulatedDemo& demo, const model::Model& model,
                              const std::string& demo_name, const std::string& csv_name,
                              const std::string& labels_name) {
  constexpr double kMinRun = 0.03;  // as the physics demonstrations: shorter runs are left out
  std::vector<std::string> seq;
  for (const auto& s : demo.segments)
    if (s.t_end - s.t_start >= kMinRun && (seq.empty() || seq.back() != s.cf)) seq.push_back(s.cf);
  std::vector<std::string> label_cfs;
  for (const auto& l : demo.labels) label_cfs.push_back(l.cf);
  std::sort(label_cfs.begin(), label_cfs.end());
  label_cfs.erase(std::unique(label_cfs.begin(), label_cfs.end()), label_cfs.end());
  std::ostringstream o;
  char buf[64];
  auto num = [&](double v) {
    std::snprintf(buf, sizeof buf, "%.4f", v);
    return std::string(buf);
  };
  o << "{\n \"demo\": " << json_string(demo_name) << ",\n";
  o << " \"model_hash\": " << json_string(model.hash) << ",\n";
  o << " \"task\": " << json_string(model.task.name) << ",\n";
  o << " \"csv\": " << json_string(csv_name) << ",\n";
  o << " \"labels\": " << json_string(labels_name) << ",\n";
  o << " \"requested_sequence\": [";
  for (size_t i = 0; i < demo.sequence.size(); ++i)
    o << (i ? ", " : "") << json_string(demo.sequence[i]);
  o << "],\n \"sequence\": [";
  for (size_t i = 0; i < seq.size(); ++i) o << (i ? ",\n  " : "\n  ") << json_string(seq[i]);
  o << (seq.empty() ? "" : "\n ") << "],\n \"segments\": [";
  for (size_t i = 0; i < demo.segments.size(); ++i) {
    const auto& s = demo.segments[i];
    o << (i ? "," : "") << "\n  {\n   \"cf\": " << json_string(s.cf) << ",\n   \"t_start\": "
      << num(s.t_start) << ",\n   \"t_end\": " << num(s.t_end) << "\n  }";
  }
  o << (demo.segments.empty() ? "" : "\n ") << "],\n";
  o << " \"goal\": " << json_string(seq.empty() ? std::string() : seq.back()) << ",\n";
  o << " \"min_run_s\": " << kMinRun << ",\n";
  o << " \"duration_s\": " << num(demo.duration_s) << ",\n";
  o << " \"label_cfs\": [";
  for (size_t i = 0; i < label_cfs.size(); ++i)
    o << (i ? ",\n  " : "\n  ") << json_string(label_cfs[i]);
  o << "\n ],\n \"bias\": [";
  for (int i = 0; i < 6; ++i) {
    std::snprintf(buf, sizeof buf, "%.6f", demo.bias[i]);
    o << (i ? ", " : "") << buf;
  }
  o << "],\n \"format\": \"cfid-truth/1\"\n}\n";
  return o.str();
}

}  // namespace cfid::simulate
