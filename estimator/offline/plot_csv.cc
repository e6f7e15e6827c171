#include "estimator/offline/plot_csv.h"

#include <cmath>
#include <cstdio>

namespace cfid::offline {

std::string format_plot_csv(const model::Model& model, const decode::BeliefTrace& trace,
                            const std::vector<decode::DecodedStep>& steps,
                            const std::vector<LabelSample>& labels) {
  std::string csv;
  for (int c = 0; c < model.n_cf(); ++c) csv += "# cf " + std::to_string(c) + " " + model.cfs[c].name + "\n";
  csv += "# dim " + std::to_string(model.task.dim) + "\n# task " + model.task.name + "\n";
  csv += "t,fx,fy,fz,tx,ty,tz,p_none";
  for (int c = 0; c < model.n_cf(); ++c) csv += ",p" + std::to_string(c);
  csv += ",identified,label\n";
  size_t si = 0, li = 0;
  char buf[64];
  for (size_t k = 0; k < trace.size(); ++k) {
    const double t = trace.t[k];
    std::snprintf(buf, sizeof buf, "%.4f", t);
    csv += buf;
    for (int i = 0; i < 6; ++i) {
      std::snprintf(buf, sizeof buf, ",%.5g", trace.wrench[k][i]);
      csv += buf;
    }
    std::snprintf(buf, sizeof buf, ",%.4g", trace.p_none[k]);
    csv += buf;
    for (int c = 0; c < trace.n_cf; ++c) {
      std::snprintf(buf, sizeof buf, ",%.4g", trace.belief(k)[c]);
      csv += buf;
    }
    while (si < steps.size() && steps[si].t_end < t) ++si;
    const int ident = si < steps.size() && steps[si].t_start <= t ? steps[si].cf : -1;
    // The label nearest in time, when within half a label period (sample times jitter).
    int label = -2;
    while (li + 1 < labels.size() && std::abs(labels[li + 1].t - t) <= std::abs(labels[li].t - t)) ++li;
    if (!labels.empty()) {
      const double period = labels.size() > 1 ? (labels.back().t - labels.front().t) / (labels.size() - 1) : 1e-3;
      if (std::abs(labels[li].t - t) <= 0.5 * period + 1e-9)
        label = labels[li].cf == "none" ? -1 : model.find_cf(labels[li].cf);
    }
    csv += "," + std::to_string(ident) + "," + std::to_string(label) + "\n";
  }
  return csv;
}

}  // namespace cfid::offline
