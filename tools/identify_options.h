// The options `cfid identify` and `cfid eval` share, and the offline set-up they give: the model
// (or a task, built and cached), the estimator config, particles and seed.
#pragma once

#include "common/cli/args.h"
#include "estimator/offline/identify.h"

namespace cfid::tools {

// --model, --task, --cache-dir, --config, --particles, --seed, --set.
void add_identify_options(cli::ArgParser& parser);
// Throws cfid::InputError for a negative --seed.
offline::IdentifyConfig identify_config(const cli::ArgParser& parser);

}  // namespace cfid::tools
