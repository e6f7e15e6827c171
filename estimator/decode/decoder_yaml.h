// The YAML reader of the decoders' parameters (decoder.h), apart so that the public header
// stays free of yaml-cpp; included by the estimator config loader (estimator/config) and the
// tests that hand it a parsed document.
#pragma once

#include <string>

#include <yaml-cpp/yaml.h>

#include "estimator/decode/decoder.h"

namespace cfid::decode {

// Reads `decoder:` (or the whole map when it has no such key); unknown keys refused.
DecoderParams parse_decoder_params(const YAML::Node& node, const std::string& file);

}  // namespace cfid::decode
