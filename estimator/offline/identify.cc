#include "estimator/offline/identify.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "common/errors.h"
#include "common/sample_rate.h"
#include "estimator/config/estimator_config.h"
#include "estimator/model/model_cache.h"
#include "estimator/model/model_file.h"

namespace cfid::offline {

IdentifySetup load_identify_setup(const IdentifyConfig& c,
                                  const std::function<void(const std::string&)>& progress,
                                  const model::StageFn& stage) {
  if (c.model_path.empty() == c.task_path.empty())
    throw InputError("give exactly one of --model M.cfm and --task TASK.yaml");
  IdentifySetup s;
  if (!c.config_path.empty() || !c.overrides.empty()) {
    const config::EstimatorConfig config =
        c.config_path.empty() ? config::parse_estimator_config("", "--set", c.overrides)
                              : config::load_estimator_config(c.config_path, c.overrides);
    s.filter = config.filter;
    s.decoder = config.decoder;
  }
  if (c.particles >= 0) {
    if (c.particles < 1 || c.particles > 100000000)
      throw InputError("--particles: must be in 1..100000000, got " + std::to_string(c.particles));
    s.filter.particles = static_cast<int>(c.particles);
  }
  if (c.seed >= 0) s.filter.seed = static_cast<uint64_t>(c.seed);
  filter::validate(s.filter, c.config_path.empty() ? "filter" : c.config_path);
  const bool similarity = c.need_similarity || s.decoder.method == decode::Method::kPaper;
  s.model = c.model_path.empty()
                ? model::load_or_build_model(c.task_path, c.cache_dir, progress, stage,
                                             similarity ? model::SimilarityMode::kOn
                                                        : model::SimilarityMode::kAuto)
                : model::load_model(c.model_path);
  if (similarity && s.model.gamma.size() == 0 && progress)
    progress("note: the model has no similarity index (cfid model build --similarity on); the "
             "paper decoder runs without its similarity reduction");
  return s;
}

double sample_rate_of(const std::vector<WrenchSample>& samples) {
  const double dt = median_interval(samples.size(), [&](size_t k) { return samples[k].t; });
  return dt > 0 && std::isfinite(dt) ? 1.0 / dt : 0;
}

filter::FilterParams at_input_rate(const filter::FilterParams& params,
                                   const std::vector<WrenchSample>& samples) {
  filter::FilterParams p = params;
  if (p.sample_rate_hz == 0) {
    const double rate = sample_rate_of(samples);
    // Outside the filter's range (a file with one sample, absurd times): the reference.
    p.sample_rate_hz = rate >= 1 && rate <= 1e6 ? rate : kReferenceRateHz;
  }
  return p;
}

decode::BeliefTrace run_filter(filter::Filter& filter, const std::vector<WrenchSample>& samples,
                               const std::vector<MotionSample>* motion,
                               const SampleProgressFn& progress) {
  decode::BeliefTrace trace;
  trace.n_cf = filter.states().n_cf();
  trace.t.reserve(samples.size());
  trace.p.reserve(samples.size() * trace.n_cf);
  const long total = static_cast<long>(samples.size());
  const long every = std::max(1L, total / 200);
  if (progress) progress(0, total);
  size_t next = 0;  // the first motion sample not yet passed
  for (long k = 0; k < total; ++k) {
    const WrenchSample& s = samples[static_cast<size_t>(k)];
    if (progress && k > 0 && k % every == 0) progress(k, total);
    const MotionSample* pose = nullptr;
    if (motion != nullptr) {
      while (next < motion->size() && (*motion)[next].t <= s.t + kMotionClockSlack) ++next;
      if (next > 0 && s.t - (*motion)[next - 1].t <= kMotionMaxAge) pose = &(*motion)[next - 1];
    }
    const filter::StepStatus st = filter.step(s.w, pose);
    trace.push(s.t, filter.cf_belief(), filter.p_none(), st.in_contact, s.w);
  }
  if (progress) progress(total, total);
  return trace;
}

std::string format_beliefs_csv(const decode::BeliefTrace& trace, const model::Model& model) {
  std::string out;
  for (int c = 0; c < model.n_cf(); ++c)
    out += "# p" + std::to_string(c) + " = " + model.cfs[c].name + "\n";
  out += "t,p_none";
  for (int c = 0; c < model.n_cf(); ++c) out += ",p" + std::to_string(c);
  out += "\n";
  char buf[48];
  for (size_t k = 0; k < trace.size(); ++k) {
    std::snprintf(buf, sizeof buf, "%.4f,%.5g", trace.t[k], trace.p_none[k]);
    out += buf;
    const double* p = trace.belief(k);
    for (int c = 0; c < trace.n_cf; ++c) {
      std::snprintf(buf, sizeof buf, ",%.5g", p[c]);
      out += buf;
    }
    out += "\n";
  }
  return out;
}

}  // namespace cfid::offline
