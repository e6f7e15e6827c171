#include "estimator/model/model_show.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace cfid::model {

namespace {

std::string num(double v, const char* format = "%.4g") {
  if (!std::isfinite(v)) return "null";
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

std::string json_matrix(const Eigen::MatrixXd& m) {
  std::string out = "[";
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    out += r ? ",\n    [" : "\n    [";
    for (Eigen::Index c = 0; c < m.cols(); ++c) out += (c ? ", " : "") + num(m(r, c), "%.6g");
    out += "]";
  }
  return out + (m.rows() ? "\n  ]" : "]");
}

double entry(const Eigen::MatrixXd& m, int r, int c) {
  return (r < m.rows() && c < m.cols()) ? m(r, c) : NAN;
}

}  // namespace

std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (unsigned char ch : s) {
    switch (ch) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      case '\r': out += "\\r"; break;
      default:
        if (ch < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", ch);
          out += buf;
        } else {
          out += static_cast<char>(ch);
        }
    }
  }
  return out + "\"";
}

std::string model_summary(const Model& m) {
  std::string out;
  char buf[512];
  std::snprintf(buf, sizeof buf, "model %s\ntask %s (dim %d), mu %.3g, n_fc %d, %d CFs\n",
                m.hash.c_str(), m.task.name.c_str(), m.task.dim, m.task.friction,
                m.task.cone_sides, m.n_cf());
  out += buf;
  size_t edges = 0;
  for (const auto& cf : m.cfs) edges += cf.neighbours.size();
  std::snprintf(buf, sizeof buf, "graph: %zu edges (+ \"none\" linked to every CF)\n\n", edges / 2);
  out += buf;
  for (int i = 0; i < m.n_cf(); ++i) {
    const auto& cf = m.cfs[i];
    size_t facets = 0, points = 0;
    for (const auto& p : cf.poses) {
      facets = std::max<size_t>(facets, p.cone.facets.rows());
      points += p.contacts.size();
    }
    if (m.task.dim == 2) {
      std::snprintf(buf, sizeof buf, "CF%-3d %s\n      poses %zu, contact points %zu, phi_res %.1f deg, max facets %zu\n",
                    i, cf.name.c_str(), cf.poses.size(), points, cf.phi_res * 180 / M_PI, facets);
    } else {
      std::snprintf(buf, sizeof buf, "CF%-3d %s\n      poses %zu, contact points %zu, Omega_res/Omega %.2f, max facets %zu\n",
                    i, cf.name.c_str(), cf.poses.size(), points, cf.omega_ratio, facets);
    }
    out += buf;
    for (int j : cf.neighbours) {
      std::snprintf(buf, sizeof buf, "      -> CF%-3d gamma_f %.2f  gamma %.2f  (IoU %.2f)  %s\n", j,
                    entry(m.gamma_f, i, j), entry(m.gamma, i, j), entry(m.gamma_iou, i, j),
                    m.cfs[j].name.c_str());
      out += buf;
    }
  }
  if (!m.task.goal.empty()) {
    int g = m.find_cf(m.task.goal);
    out += "\ngoal: " + m.task.goal + (g >= 0 ? " (CF" + std::to_string(g) + ")" : " (not reachable within pose_limits)") + "\n";
  }
  return out;
}

std::string model_dot(const Model& m, bool use_torque) {
  const Eigen::MatrixXd& g = use_torque ? m.gamma : m.gamma_f;
  std::string out = "graph cf_graph {\n  graph [label=" +
                    json_string(m.task.name + ": CF graph, edges shaded by " +
                                (use_torque ? "gamma (force-torque)" : "gamma_f (force only)") +
                                "; \"none\" links to every CF") +
                    ", labelloc=t, fontsize=12, overlap=false, splines=true];\n"
                    "  node [shape=box, style=rounded, fontsize=10];\n";
  for (int i = 0; i < m.n_cf(); ++i) {
    std::string label = "CF" + std::to_string(i) + "\n";
    for (const auto& c : m.cfs[i].contacts) label += c + "\n";
    label.pop_back();
    bool goal = m.cfs[i].name == m.task.goal;
    out += "  cf" + std::to_string(i) + " [label=" + json_string(label) +
           (goal ? ", penwidth=2, color=\"#1a7f37\"" : "") + "];\n";
  }
  for (int i = 0; i < m.n_cf(); ++i) {
    for (int j : m.cfs[i].neighbours) {
      if (j < i) continue;
      double gij = entry(g, i, j), gji = entry(g, j, i);
      double s = std::isfinite(gij) && std::isfinite(gji) ? 0.5 * (gij + gji) : 0.0;
      s = std::min(1.0, std::max(0.0, s));
      int grey = static_cast<int>(std::lround(220 * (1 - s)));  // darker = more similar
      char colour[16];
      std::snprintf(colour, sizeof colour, "#%02x%02x%02x", grey, grey, grey);
      std::string label = num(gij, "%.2f");
      if (std::fabs(gij - gji) > 0.005) label += " / " + num(gji, "%.2f");
      out += "  cf" + std::to_string(i) + " -- cf" + std::to_string(j) + " [color=\"" + colour +
             "\", penwidth=" + num(1 + 4 * s, "%.2f") + ", label=" + json_string(label) +
             ", fontsize=8];\n";
    }
  }
  return out + "}\n";
}

std::string model_json(const Model& m) {
  std::string out = "{\n  \"format\": \"cfid-model-json/1\",\n";
  out += "  \"hash\": " + json_string(m.hash) + ",\n";
  out += "  \"task\": " + json_string(m.task.name) + ",\n";
  out += "  \"dim\": " + std::to_string(m.task.dim) + ",\n";
  out += "  \"goal\": " + json_string(m.task.goal) + ",\n";
  out += "  \"cfs\": [";
  for (int i = 0; i < m.n_cf(); ++i) {
    const auto& cf = m.cfs[i];
    out += i ? ",\n    {" : "\n    {";
    out += "\"index\": " + std::to_string(i) + ", \"name\": " + json_string(cf.name) + ", \"contacts\": [";
    for (size_t k = 0; k < cf.contacts.size(); ++k) out += (k ? ", " : "") + json_string(cf.contacts[k]);
    out += "], \"neighbours\": [";
    for (size_t k = 0; k < cf.neighbours.size(); ++k) out += (k ? ", " : "") + std::to_string(cf.neighbours[k]);
    out += "], \"poses\": " + std::to_string(cf.poses.size());
    out += ", \"phi_res\": " + num(cf.phi_res, "%.6g");
    out += ", \"omega_ratio\": " + num(cf.omega_ratio, "%.6g") + "}";
  }
  out += m.n_cf() ? "\n  ],\n" : "],\n";
  out += "  \"gamma_f\": " + json_matrix(m.gamma_f) + ",\n";
  out += "  \"gamma\": " + json_matrix(m.gamma) + ",\n";
  out += "  \"gamma_iou\": " + json_matrix(m.gamma_iou) + "\n}\n";
  return out;
}

}  // namespace cfid::model
