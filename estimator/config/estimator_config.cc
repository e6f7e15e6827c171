#include "estimator/config/estimator_config.h"

#include <sstream>

#include "common/atomic_file.h"
#include "common/errors.h"
#include "common/yaml_params.h"
#include "estimator/decode/decoder_yaml.h"
#include "estimator/filter/filter_params_yaml.h"

namespace cfid::config {

std::vector<std::string> parse_overrides(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream ss(text);
  std::string pair;
  while (ss >> pair) {
    const size_t eq = pair.find('='), dot = pair.find('.');
    if (eq == std::string::npos || dot == std::string::npos || dot > eq || dot + 1 == eq ||
        (pair.compare(0, dot, "filter") != 0 && pair.compare(0, dot, "decoder") != 0))
      throw InputError("--set: '" + pair +
                       "': expected filter.KEY=VALUE or decoder.KEY=VALUE (e.g. "
                       "decoder.transition_penalty=300)");
    out.push_back(pair);
  }
  return out;
}

EstimatorConfig parse_estimator_config(const std::string& text, const std::string& name,
                                       const std::vector<std::string>& overrides) {
  YAML::Node doc = yaml::load_string(text, name);
  EstimatorConfig c;
  if ((!doc || doc.IsNull()) && !overrides.empty()) doc = YAML::Node(YAML::NodeType::Map);
  if (!doc || doc.IsNull()) return c;
  if (!doc.IsMap()) throw InputError(name + ": expected a map with filter, decoder, process");
  for (const auto& pair : overrides) {
    const size_t eq = pair.find('='), dot = pair.find('.');
    const std::string section = pair.substr(0, dot), key = pair.substr(dot + 1, eq - dot - 1);
    if (!doc[section]) doc[section] = YAML::Node(YAML::NodeType::Map);
    doc[section][key] = YAML::Load(pair.substr(eq + 1));
  }
  yaml::check_keys(doc, name, "", {"filter", "decoder", "process"});
  // Each section's parser takes the whole document and reads its own key.
  if (doc["filter"]) c.filter = filter::parse_filter_params(doc, name);
  if (doc["decoder"]) c.decoder = decode::parse_decoder_params(doc, name);
  filter::validate(c.filter, name + ": filter");
  decode::validate(c.decoder, name + ": decoder");
  return c;
}

decode::DecoderParams decoder_with(const decode::DecoderParams& base,
                                   const std::vector<std::string>& overrides) {
  if (overrides.empty()) return base;
  YAML::Node doc(YAML::NodeType::Map);
  YAML::Node d(YAML::NodeType::Map);
  d["method"] = decode::to_string(base.method);
  d["min_step_s"] = base.min_step_s;
  d["transition_penalty"] = base.transition_penalty;
  d["paper_penalty"] = base.paper_penalty;
  d["belief_floor"] = base.belief_floor;
  d["goal_end_penalty"] = base.goal_end_penalty;
  d["lag_s"] = base.lag_s;
  d["max_steps"] = base.max_steps;
  for (const auto& kv : overrides) {
    const size_t eq = kv.find('=');
    d[kv.substr(0, eq)] = YAML::Load(kv.substr(eq + 1));
  }
  doc["decoder"] = d;
  decode::DecoderParams p = decode::parse_decoder_params(doc, "--decoder-grid");
  p.sample_rate_hz = base.sample_rate_hz;  // the input's, not a key
  return p;
}

EstimatorConfig load_estimator_config(const std::string& path,
                                      const std::vector<std::string>& overrides) {
  return parse_estimator_config(read_file(path), path, overrides);
}

}  // namespace cfid::config
