// The estimator's configuration file (config/estimator.yaml), which cfid-estimator and the
// offline commands (`cfid identify`, `cfid eval`) share. Its sections:
//   filter:   the particle filter (estimator/filter/filter_params.h)
//   decoder:  the sequence decoders (estimator/decode/decoder.h)
//   process:  cfid-estimator's threads, rings and channels (estimator/process/process_params.h,
//             read by the process alone)
// A missing section means its defaults; any other top-level key is refused.
#pragma once

#include <string>
#include <vector>

#include "estimator/decode/decoder.h"
#include "estimator/filter/filter_params.h"

namespace cfid::config {

struct EstimatorConfig {
  filter::FilterParams filter;
  decode::DecoderParams decoder;
};

// Reads and validates filter: and decoder:, with `overrides` ("section.key=value", the value
// in YAML) put over the file's keys first, so that they are checked as the file's own. Throws
// cfid::InputError naming the file, the line and the key.
EstimatorConfig load_estimator_config(const std::string& path,
                                      const std::vector<std::string>& overrides = {});
EstimatorConfig parse_estimator_config(const std::string& yaml_text, const std::string& name,
                                       const std::vector<std::string>& overrides = {});
// `base` with decoder overrides ("KEY=VALUE", keys of decoder:) put over it; throws
// cfid::InputError naming the bad key or value.
decode::DecoderParams decoder_with(const decode::DecoderParams& base,
                                   const std::vector<std::string>& overrides);
// Splits `--set`'s text (pairs separated by blanks) into overrides; throws cfid::InputError for
// a pair without '=' or a section of filter: or decoder:.
std::vector<std::string> parse_overrides(const std::string& text);

}  // namespace cfid::config
