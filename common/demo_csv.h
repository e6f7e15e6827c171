// Demonstration CSV files (docs/formats.md): t,fx,fy,fz,tx,ty,tz; and their labels, t,cf.
#pragma once

#include <string>
#include <vector>

#include "common/wrench.h"

namespace cfid {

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
