#include "plan/plan_file.h"

#include <cstdio>
#include <ctime>

#include "common/atomic_file.h"
#include "common/errors.h"
#include "common/yaml_params.h"

namespace cfid::plan {

namespace {

// A YAML double-quoted scalar; control bytes as \xNN escapes, so that no string can break
// the file's lines (the reader gets them back, and check_plan refuses them).
std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    const unsigned char u = static_cast<unsigned char>(c);
    if (u < 0x20 || u == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", u);
      out += buf;
      continue;
    }
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

// Times keep microseconds whatever the clock's origin (a live clock is seconds since the epoch).
std::string time_num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6f", v);
  return buf;
}

std::string num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

std::string row_list(const Eigen::MatrixXd& m, const std::string& indent) {
  if (m.rows() == 0) return "[]\n";
  std::string out = "\n";
  for (int i = 0; i < m.rows(); ++i) {
    out += indent + "- [";
    for (int j = 0; j < m.cols(); ++j) out += (j ? ", " : "") + num(m(i, j));
    out += "]\n";
  }
  return out;
}

Eigen::MatrixXd read_rows(const YAML::Node& n, const std::string& name, const std::string& what,
                          int dim) {
  if (!n) return Eigen::MatrixXd(0, dim);
  if (!n.IsSequence()) throw InputError(cfid::yaml::where(name, n) + ": '" + what + "': expected a list");
  Eigen::MatrixXd m(static_cast<int>(n.size()), dim);
  for (size_t i = 0; i < n.size(); ++i) {
    const YAML::Node r = n[i];
    if (!r.IsSequence() || static_cast<int>(r.size()) != dim)
      throw InputError(cfid::yaml::where(name, r) + ": '" + what + "': rows of " +
                       std::to_string(dim) + " numbers expected");
    for (int j = 0; j < dim; ++j) m(static_cast<int>(i), j) = cfid::yaml::as_double(r[j], name, what);
  }
  return m;
}

}  // namespace

std::string utc_now_iso8601() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

std::string format_plan(const Plan& p) {
  std::string out = "format: cfid-plan/1\n";
  out += "task: " + quoted(p.task) + "\n";
  out += "model: " + quoted(p.model_hash) + "\n";
  out += "source: " + quoted(p.source) + "\n";
  out += "created: " + p.created + "\n";
  out += "method: " + quoted(p.method) + "\n";
  if (!p.truncated.empty()) out += "truncated: " + quoted(p.truncated) + "\n";
  if (p.steps.empty()) return out + "steps: []\n";
  out += "steps:\n";
  for (const auto& s : p.steps) {
    out += "  - cf: " + quoted(s.cf) + "\n";
    out += "    contacts: [";
    for (size_t i = 0; i < s.contacts.size(); ++i) out += (i ? ", " : "") + quoted(s.contacts[i]);
    out += "]\n";
    out += "    t_start: " + time_num(s.t_start) + "\n";
    out += "    t_end: " + time_num(s.t_end) + "\n";
    if (!s.gaps.empty()) {
      out += "    gaps: [";
      for (size_t i = 0; i < s.gaps.size(); ++i)
        out += (i ? ", [" : "[") + time_num(s.gaps[i].first) + ", " + time_num(s.gaps[i].second) + "]";
      out += "]\n";
    }
    out += "    confidence: " + num(s.confidence) + "\n";
    out += "    wrench_mean: [";
    for (int i = 0; i < 6; ++i) out += (i ? ", " : "") + num(s.wrench_mean[i]);
    out += "]\n";
    if (s.guard.cf_index >= 0) {
      out += "    guard:\n";
      out += "      cf_index: " + std::to_string(s.guard.cf_index) + "\n";
      out += "      dim: " + std::to_string(s.guard.dim) + "\n";
      if (s.guard.facets_in_model) {
        out += "      facets_in_model: true\n";
      } else {
        out += "      facets: " + row_list(s.guard.facets, "        ");
        out += "      complement: " + row_list(s.guard.complement, "        ");
      }
    }
  }
  return out;
}

void write_plan(const Plan& plan, const std::string& path) {
  write_file_atomically(path, format_plan(plan));
}

Plan parse_plan(const std::string& text, const std::string& name) {
  const YAML::Node doc = cfid::yaml::load_string(text, name);
  if (!doc.IsMap()) throw InputError(name + ": a plan must be a YAML mapping");
  Plan p;
  const std::string format = cfid::yaml::get_string(doc, "format", name, "");
  if (format != "cfid-plan/1")
    throw InputError(cfid::yaml::where(name, doc["format"]) + ": unknown format '" + format +
                     "' (expected cfid-plan/1)");
  cfid::yaml::read(doc, "task", p.task, name, "");
  cfid::yaml::read(doc, "model", p.model_hash, name, "");
  cfid::yaml::read(doc, "source", p.source, name, "");
  cfid::yaml::read(doc, "created", p.created, name, "");
  cfid::yaml::read(doc, "method", p.method, name, "");
  cfid::yaml::read(doc, "truncated", p.truncated, name, "");
  const YAML::Node steps = doc["steps"];
  if (!steps) throw InputError(name + ": missing key 'steps'");
  if (!steps.IsSequence()) throw InputError(cfid::yaml::where(name, steps) + ": 'steps': expected a list");
  for (size_t i = 0; i < steps.size(); ++i) {
    const YAML::Node s = steps[i];
    const std::string ctx = "steps[" + std::to_string(i) + "]";
    if (!s.IsMap()) throw InputError(cfid::yaml::where(name, s) + ": '" + ctx + "': expected a mapping");
    Step f;
    f.cf = cfid::yaml::get_string(s, "cf", name, ctx);
    if (s["contacts"]) {
      if (!s["contacts"].IsSequence())
        throw InputError(cfid::yaml::where(name, s["contacts"]) + ": '" + ctx + ".contacts': expected a list");
      for (const auto& c : s["contacts"]) {
        if (!c.IsScalar())
          throw InputError(cfid::yaml::where(name, c) + ": '" + ctx + ".contacts': expected a list of names");
        f.contacts.push_back(c.as<std::string>());
      }
    }
    f.t_start = cfid::yaml::get_double(s, "t_start", name, ctx);
    f.t_end = cfid::yaml::get_double(s, "t_end", name, ctx);
    if (s["gaps"]) {
      const YAML::Node g = s["gaps"];
      if (!g.IsSequence())
        throw InputError(cfid::yaml::where(name, g) + ": '" + ctx + ".gaps': expected a list of [t0, t1]");
      for (size_t k = 0; k < g.size(); ++k) {
        if (!g[k].IsSequence() || g[k].size() != 2)
          throw InputError(cfid::yaml::where(name, g[k]) + ": '" + ctx + ".gaps[" + std::to_string(k) +
                           "]': expected [t0, t1]");
        double t0 = 0, t1 = 0;
        try {
          t0 = g[k][0].as<double>();
          t1 = g[k][1].as<double>();
        } catch (const YAML::Exception&) {
          throw InputError(cfid::yaml::where(name, g[k]) + ": '" + ctx + ".gaps[" + std::to_string(k) +
                           "]': expected two numbers");
        }
        f.gaps.emplace_back(t0, t1);
      }
    }
    cfid::yaml::read(s, "confidence", f.confidence, name, ctx);
    if (s["wrench_mean"]) {
      const auto w = cfid::yaml::get_doubles(s, "wrench_mean", name, ctx, 6);
      for (int k = 0; k < 6; ++k) f.wrench_mean[k] = w[k];
    }
    if (s["guard"]) {
      const YAML::Node g = s["guard"];
      const std::string gctx = ctx + ".guard";
      f.guard.cf_index = cfid::yaml::get_int(g, "cf_index", name, gctx);
      f.guard.dim = cfid::yaml::get_int(g, "dim", name, gctx);
      if (f.guard.dim != 3 && f.guard.dim != 6)
        throw InputError(cfid::yaml::where(name, g["dim"]) + ": '" + gctx + ".dim': must be 3 or 6");
      cfid::yaml::read(g, "facets_in_model", f.guard.facets_in_model, name, gctx);
      f.guard.facets = read_rows(g["facets"], name, gctx + ".facets", f.guard.dim);
      f.guard.complement = read_rows(g["complement"], name, gctx + ".complement", f.guard.dim);
    }
    p.steps.push_back(std::move(f));
  }
  return p;
}

Plan read_plan(const std::string& path) { return parse_plan(read_file(path), path); }

}  // namespace cfid::plan
