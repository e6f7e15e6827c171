// Offline identification, the code path of `cfid identify` and `cfid eval`: read a
// demonstration (CSV or LCM log), run the same filter the cfid-estimator process runs
// over it, and collect the per-sample beliefs for the decoders.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "common/demo_csv.h"
#include "estimator/decode/decoder.h"
#include "estimator/filter/filter_params.h"
#include "estimator/filter/filter.h"

namespace cfid::decode {

struct DemoReadReport {
  size_t events = 0;          // LCM log: events on the channel
  size_t decode_errors = 0;   // LCM log: messages that failed to decode
  size_t out_of_order = 0;    // LCM log: samples whose time did not increase (skipped)
};

// `.lcmlog` (or a file starting with LCM's log magic): events of `channel` (cfid.wrench_t),
// t = utime relative to the first event, in s. Otherwise demo CSV (../shared/spec/demo-csv.md).
// Throws cfid::InputError for unreadable or empty input.
std::vector<WrenchSample> read_demo(const std::string& path, const std::string& channel = "FT_WRENCH",
                                    DemoReadReport* report = nullptr);

// One filter step per sample, from the filter's current state (call filter.reset() first
// for a fresh run).
BeliefTrace run_filter(filter::Filter& filter, const std::vector<WrenchSample>& samples);

// Beliefs CSV: t,p_none,<one column per CF, named by index: p0,p1,...>, with a comment line
// per CF naming it ("# p3 = B.e0/A.e2 + B.e3/A.e3").
std::string format_beliefs_csv(const BeliefTrace& trace, const model::Model& model);

// What the offline commands need before the filter runs, all read and checked up front.
struct IdentifyConfig {
  std::string model_path;   // a .cfm, or
  std::string task_path;    // a task file, built with the model builder and cached
  std::string cache_dir;    // "" : filter::default_model_cache_dir()
  std::string config_path;  // estimator.yaml ("" : built-in defaults)
  long particles = -1;      // >= 1 overrides the config
  long long seed = -1;      // >= 0 overrides the config
  // "section.key=value" pairs that override the config's keys (`--set`), e.g.
  // "decoder.transition_penalty=300"; checked like the file's own keys.
  std::vector<std::string> overrides;
};
// Splits `--set`'s text (pairs separated by spaces) into overrides; throws cfid::InputError
// for a pair without '=' or without a section.
std::vector<std::string> parse_overrides(const std::string& text);
struct IdentifySetup {
  model::Model model;
  filter::FilterParams filter;
  DecoderParams decoder;
};
// Throws cfid::InputError naming the input (a missing file, a bad key, both or neither of
// model and task given).
IdentifySetup load_identify_setup(const IdentifyConfig& config,
                                  const std::function<void(const std::string&)>& progress = {});

}  // namespace cfid::decode
