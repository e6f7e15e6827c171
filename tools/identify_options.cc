#include "tools/identify_options.h"

#include "common/errors.h"
#include "estimator/config/estimator_config.h"

namespace cfid::tools {

void add_identify_options(cli::ArgParser& p) {
  p.option("model", "model file (.cfm) from `cfid model build`");
  p.option("task", "task file: build the model on the fly (cached by content hash)");
  p.option("cache-dir", "model cache for tasks built on the fly (default $XDG_CACHE_HOME/cfid)");
  p.option("config", "estimator config (filter:, decoder:), e.g. config/estimator.yaml");
  p.option("particles", "number of particles (overrides the config)");
  p.option("seed", "filter seed (overrides the config)");
  p.option("set", "config keys to override: 'section.key=value' pairs separated by blanks");
}

offline::IdentifyConfig identify_config(const cli::ArgParser& p) {
  offline::IdentifyConfig c;
  c.model_path = p.get("model");
  c.task_path = p.get("task");
  c.cache_dir = p.get("cache-dir");
  c.config_path = p.get("config");
  if (p.has("particles")) c.particles = p.get_int("particles");
  if (p.has("set")) c.overrides = config::parse_overrides(p.get("set"));
  if (p.has("seed")) {
    c.seed = p.get_int("seed");
    if (c.seed < 0) throw InputError("--seed: must be >= 0");
  }
  return c;
}

}  // namespace cfid::tools
