// The YAML reader of the filter's parameters (filter_params.h), apart so that the public
// header stays free of yaml-cpp; included by the estimator config loader (estimator/config)
// and the tests that hand it a parsed document.
#pragma once

#include <string>

#include <yaml-cpp/yaml.h>

#include "estimator/filter/filter_params.h"

namespace cfid::filter {

// Reads the `filter:` map of a YAML document (or the whole document when it has no `filter:`
// key); `file` names the source in messages. Unknown keys are InputError.
FilterParams parse_filter_params(const YAML::Node& node, const std::string& file);

}  // namespace cfid::filter
