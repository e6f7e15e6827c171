// Demonstration CSV files (../shared/spec/demo-csv.md): t,fx,fy,fz,tx,ty,tz.
#pragma once

#include <Eigen/Core>

#include <string>
#include <vector>

namespace cfid {

using Wrench = Eigen::Matrix<double, 6, 1>;  // fx fy fz tx ty tz

struct WrenchSample {
  double t = 0;  // s
  Wrench w = Wrench::Zero();
};

// Reads a demonstration. Throws cfid::InputError "PATH:LINE: what is wrong" on a missing
// column, a non-numeric cell, NaN or infinity, a time that does not increase, an empty file.
std::vector<WrenchSample> read_demo_csv(const std::string& path);
std::vector<WrenchSample> parse_demo_csv(const std::string& text, const std::string& name);

// Formats samples as demo CSV (header, one row per sample, %.6g-class precision).
std::string format_demo_csv(const std::vector<WrenchSample>& samples,
                            const std::string& comment = "");

// Labels files: "t,cf" rows.
struct LabelSample {
  double t = 0;
  std::string cf;  // canonical CF name or "none"
};
std::vector<LabelSample> read_labels_csv(const std::string& path);
std::string format_labels_csv(const std::vector<LabelSample>& labels);

}  // namespace cfid
