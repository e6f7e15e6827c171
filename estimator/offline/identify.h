// Offline identification, the code path of `cfid identify` and `cfid eval`: the model and the
// estimator config read and checked up front, then the same filter the cfid-estimator
// process runs, over a whole demonstration, with the per-sample beliefs for the decoders.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "common/motion.h"
#include "common/wrench.h"
#include "estimator/decode/decoder.h"
#include "estimator/filter/filter_params.h"
#include "estimator/filter/filter.h"
#include "estimator/model/model.h"
#include "estimator/model/progress.h"

namespace cfid::offline {

// What the offline commands need before the filter runs.
struct IdentifyConfig {
  std::string model_path;   // a .cfm, or
  std::string task_path;    // a task file, built with the model builder and cached
  std::string cache_dir;    // "" : model::default_model_cache_dir()
  std::string config_path;  // estimator.yaml ("" : built-in defaults)
  long particles = -1;      // >= 1 overrides the config
  long long seed = -1;      // >= 0 overrides the config
  // "section.key=value" over the config's keys (`--set`, config::parse_overrides).
  std::vector<std::string> overrides;
  // A task's model is built with the similarity index when this is set or the config's
  // decoder is the paper's (the only one that reads it; model_builder.h SimilarityMode).
  bool need_similarity = false;
};
struct IdentifySetup {
  model::Model model;
  filter::FilterParams filter;
  decode::DecoderParams decoder;
};
// Throws cfid::InputError naming the input (a missing file, a bad key, both or neither of
// model and task given). `progress` gets the model builder's summary lines, `stage` its
// progress within stages (estimator/model/progress.h), when a task's model is built.
IdentifySetup load_identify_setup(const IdentifyConfig& config,
                                  const std::function<void(const std::string&)>& progress = {},
                                  const model::StageFn& stage = {});

// The demonstration's sample rate (1 / the median interval of its times; 0 for fewer than
// two samples or no positive interval).
double sample_rate_of(const std::vector<WrenchSample>& samples);
// `params` with sample_rate_hz set from the samples when it is 0 (config `auto`).
filter::FilterParams at_input_rate(const filter::FilterParams& params,
                                   const std::vector<WrenchSample>& samples);

// One filter step per sample, from the filter's current state (call filter.reset() first
// for a fresh run). With `motion` (B's pose in the base frame on the wrench's clock), each
// step gets the latest pose at its time (within kMotionClockSlack after it), unless that pose
// is older than kMotionMaxAge: a stream that stops or lags leaves the wrench alone.
constexpr double kMotionClockSlack = 0.0005;  // s: the files' times are rounded to 1 ms
constexpr double kMotionMaxAge = 0.01;        // s
// `progress` (optional) gets (samples done, samples in all): 0 at the start, then about every
// half percent, and the end.
using SampleProgressFn = std::function<void(long done, long total)>;
decode::BeliefTrace run_filter(filter::Filter& filter, const std::vector<WrenchSample>& samples,
                               const std::vector<MotionSample>* motion = nullptr,
                               const SampleProgressFn& progress = {});

// Beliefs CSV: t,p_none,<one column per CF, named by index: p0,p1,...>, with a comment line
// per CF naming it ("# p3 = B.e0/A.e2 + B.e3/A.e3").
std::string format_beliefs_csv(const decode::BeliefTrace& trace, const model::Model& model);

}  // namespace cfid::offline
