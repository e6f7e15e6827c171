#include "common/demo_csv.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

#include "common/atomic_file.h"
#include "common/errors.h"

namespace cfid {

namespace {

std::vector<std::string> split(const std::string& line, char sep) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream ss(line);
  while (std::getline(ss, cell, sep)) out.push_back(cell);
  if (!line.empty() && line.back() == sep) out.emplace_back();
  return out;
}

std::string trim(const std::string& s) {
  size_t a = s.find_first_not_of(" \t\r");
  if (a == std::string::npos) return "";
  size_t b = s.find_last_not_of(" \t\r");
  return s.substr(a, b - a + 1);
}

// Iterates the non-comment, non-blank lines of `text` with their 1-based numbers.
template <typename F>
void for_each_line(const std::string& text, F f) {
  size_t pos = 0;
  int number = 0;
  while (pos <= text.size()) {
    size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    ++number;
    std::string line = trim(text.substr(pos, end - pos));
    if (!line.empty() && line[0] != '#') f(line, number);
    if (end == text.size()) break;
    pos = end + 1;
  }
}

double parse_number(const std::string& cell, const std::string& where, const std::string& column) {
  std::string c = trim(cell);
  if (c.empty()) throw InputError(where + ": column '" + column + "' is empty");
  char* end = nullptr;
  errno = 0;
  double v = std::strtod(c.c_str(), &end);
  if (end != c.c_str() + c.size()) {
    throw InputError(where + ": column '" + column + "': '" + c + "' is not a number");
  }
  if (!std::isfinite(v)) {
    throw InputError(where + ": column '" + column + "': '" + c + "' is not finite");
  }
  return v;
}

}  // namespace

namespace {

// The rows of a CSV file with a header naming (at least) `columns`, in any order: per row the
// values of those columns, in that order. The first column is the time and must increase.
std::vector<std::vector<double>> parse_columns(const std::string& text, const std::string& name,
                                               const std::vector<std::string>& columns,
                                               std::vector<int>* line_numbers = nullptr) {
  std::vector<std::vector<double>> out;
  std::vector<int> index(columns.size(), -1);
  bool have_header = false;
  size_t n_header = 0;
  std::string previous_t;
  for_each_line(text, [&](const std::string& line, int number) {
    const std::string where = name + ":" + std::to_string(number);
    auto cells = split(line, ',');
    if (!have_header) {
      for (size_t i = 0; i < cells.size(); ++i) {
        std::string c = trim(cells[i]);
        for (size_t k = 0; k < columns.size(); ++k)
          if (c == columns[k] && index[k] < 0) index[k] = static_cast<int>(i);
      }
      std::string all;
      for (const auto& c : columns) all += (all.empty() ? "" : ",") + c;
      for (size_t k = 0; k < columns.size(); ++k) {
        if (index[k] < 0) {
          throw InputError(where + ": header lacks column '" + columns[k] + "' (needs " + all + ")");
        }
      }
      n_header = cells.size();
      have_header = true;
      return;
    }
    if (cells.size() < n_header) {
      throw InputError(where + ": " + std::to_string(cells.size()) + " cells, header has " +
                       std::to_string(n_header));
    }
    std::vector<double> row(columns.size());
    for (size_t k = 0; k < columns.size(); ++k) row[k] = parse_number(cells[index[k]], where, columns[k]);
    if (!out.empty() && !(row[0] > out.back()[0])) {
      throw InputError(where + ": time " + trim(cells[index[0]]) + " does not increase (previous " +
                       previous_t + ")");
    }
    previous_t = trim(cells[index[0]]);
    out.push_back(std::move(row));
    if (line_numbers) line_numbers->push_back(number);
  });
  if (!have_header) throw InputError(name + ": empty file (no header row)");
  if (out.empty()) throw InputError(name + ": no samples after the header");
  return out;
}

}  // namespace

std::vector<WrenchSample> parse_demo_csv(const std::string& text, const std::string& name) {
  const auto rows = parse_columns(text, name, {"t", "fx", "fy", "fz", "tx", "ty", "tz"});
  std::vector<WrenchSample> out(rows.size());
  for (size_t i = 0; i < rows.size(); ++i) {
    out[i].t = rows[i][0];
    for (int k = 0; k < 6; ++k) out[i].w[k] = rows[i][k + 1];
  }
  return out;
}

std::vector<MotionSample> parse_motion_csv(const std::string& text, const std::string& name) {
  std::vector<int> lines;
  const auto rows =
      parse_columns(text, name, {"t", "px", "py", "pz", "qw", "qx", "qy", "qz"}, &lines);
  std::vector<MotionSample> out(rows.size());
  for (size_t i = 0; i < rows.size(); ++i) {
    const auto& r = rows[i];
    Eigen::Quaterniond q(r[4], r[5], r[6], r[7]);
    const double norm = q.norm();
    // A unit quaternion as a file prints it (7 digits) is unit to ~1e-6; far from it, the
    // columns are not a rotation.
    if (!(std::abs(norm - 1) < 1e-3)) {
      throw InputError(name + ":" + std::to_string(lines[i]) +
                       ": the quaternion (qw, qx, qy, qz) has norm " + std::to_string(norm) +
                       ", not 1");
    }
    out[i].t = r[0];
    out[i].p = Eigen::Vector3d(r[1], r[2], r[3]);
    out[i].q = q.normalized();
  }
  return out;
}

std::vector<MotionSample> read_motion_csv(const std::string& path) {
  return parse_motion_csv(read_file(path), path);
}

std::string format_motion_csv(const std::vector<MotionSample>& samples) {
  std::string out;
  out.reserve(samples.size() * 96 + 32);
  out += "t,px,py,pz,qw,qx,qy,qz\n";
  char buf[256];
  for (const auto& s : samples) {
    std::snprintf(buf, sizeof buf, "%.4f,%.7f,%.7f,%.7f,%.8f,%.8f,%.8f,%.8f\n", s.t, s.p[0],
                  s.p[1], s.p[2], s.q.w(), s.q.x(), s.q.y(), s.q.z());
    out += buf;
  }
  return out;
}

std::vector<WrenchSample> read_demo_csv(const std::string& path) {
  return parse_demo_csv(read_file(path), path);
}

std::string format_demo_csv(const std::vector<WrenchSample>& samples, const std::string& comment) {
  std::string out;
  out.reserve(samples.size() * 64 + 64);
  if (!comment.empty()) {
    std::istringstream ss(comment);
    std::string line;
    while (std::getline(ss, line)) out += "# " + line + "\n";
  }
  out += "t,fx,fy,fz,tx,ty,tz\n";
  char buf[256];
  for (const auto& s : samples) {
    std::snprintf(buf, sizeof buf, "%.4f,%.5f,%.5f,%.5f,%.6f,%.6f,%.6f\n", s.t, s.w[0], s.w[1],
                  s.w[2], s.w[3], s.w[4], s.w[5]);
    out += buf;
  }
  return out;
}

std::vector<LabelSample> read_labels_csv(const std::string& path) {
  std::vector<LabelSample> out;
  bool have_header = false;
  for_each_line(read_file(path), [&](const std::string& line, int number) {
    const std::string where = path + ":" + std::to_string(number);
    if (!have_header) {
      if (line != "t,cf") throw InputError(where + ": expected header 't,cf'");
      have_header = true;
      return;
    }
    size_t comma = line.find(',');
    if (comma == std::string::npos) throw InputError(where + ": expected 't,cf'");
    LabelSample s;
    s.t = parse_number(line.substr(0, comma), where, "t");
    s.cf = trim(line.substr(comma + 1));
    if (s.cf.size() >= 2 && s.cf.front() == '"' && s.cf.back() == '"')
      s.cf = s.cf.substr(1, s.cf.size() - 2);
    if (s.cf.empty()) throw InputError(where + ": empty CF name");
    out.push_back(s);
  });
  if (!have_header) throw InputError(path + ": empty file (no header row)");
  return out;
}

std::string format_labels_csv(const std::vector<LabelSample>& labels) {
  std::string out = "t,cf\n";
  char buf[64];
  for (const auto& l : labels) {
    std::snprintf(buf, sizeof buf, "%.4f,", l.t);
    out += buf;
    out += l.cf;
    out += "\n";
  }
  return out;
}

}  // namespace cfid
