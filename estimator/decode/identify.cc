#include "estimator/decode/identify.h"

#include <lcm/lcm-cpp.hpp>

#include <cfid/wrench_t.hpp>

#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

#include "common/errors.h"
#include "common/yaml_params.h"
#include "estimator/filter/model_cache.h"
#include "estimator/model/model_file.h"

namespace cfid::decode {

namespace {

bool looks_like_lcm_log(const std::string& path) {
  if (path.size() >= 7 && path.compare(path.size() - 7, 7, ".lcmlog") == 0) return true;
  std::ifstream in(path, std::ios::binary);
  unsigned char magic[4] = {0, 0, 0, 0};
  in.read(reinterpret_cast<char*>(magic), 4);
  return in.gcount() == 4 && magic[0] == 0xED && magic[1] == 0xA1 && magic[2] == 0xDA &&
         magic[3] == 0x01;
}

}  // namespace

std::vector<WrenchSample> read_demo(const std::string& path, const std::string& channel,
                                    DemoReadReport* report) {
  DemoReadReport local;
  DemoReadReport& r = report ? *report : local;
  if (!looks_like_lcm_log(path)) return read_demo_csv(path);
  {
    std::ifstream probe(path);
    if (!probe) throw InputError(path + ": cannot open file");
  }
  lcm::LogFile log(path, "r");
  if (!log.good()) throw InputError(path + ": cannot open as an LCM log");
  std::vector<WrenchSample> out;
  int64_t first = 0;
  bool have_first = false;
  while (const lcm::LogEvent* e = log.readNextEvent()) {
    if (e->channel != channel) continue;
    ++r.events;
    cfid::wrench_t msg;
    if (msg.decode(e->data, 0, e->datalen) < 0) {
      ++r.decode_errors;
      continue;
    }
    if (!have_first) {
      first = msg.utime;
      have_first = true;
    }
    WrenchSample s;
    s.t = static_cast<double>(msg.utime - first) * 1e-6;
    for (int i = 0; i < 3; ++i) {
      s.w[i] = msg.force[i];
      s.w[3 + i] = msg.torque[i];
    }
    if (!out.empty() && !(s.t > out.back().t)) {
      ++r.out_of_order;
      continue;
    }
    out.push_back(s);
  }
  if (out.empty())
    throw InputError(path + ": no decodable " + channel + " events (cfid.wrench_t) in the log");
  return out;
}

BeliefTrace run_filter(filter::Filter& filter, const std::vector<WrenchSample>& samples) {
  BeliefTrace trace;
  trace.n_cf = filter.states().n_cf();
  trace.t.reserve(samples.size());
  trace.p.reserve(samples.size() * trace.n_cf);
  for (const auto& s : samples) {
    const filter::StepStatus st = filter.step(s.w);
    trace.push(s.t, filter.cf_belief(), filter.p_none(), st.in_contact, s.w);
  }
  return trace;
}

std::string format_beliefs_csv(const BeliefTrace& trace, const model::Model& model) {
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

std::vector<std::string> parse_overrides(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream ss(text);
  std::string pair;
  while (ss >> pair) {
    const size_t eq = pair.find('='), dot = pair.find('.');
    if (eq == std::string::npos || dot == std::string::npos || dot > eq || dot == 0 || dot + 1 == eq)
      throw InputError("--set: '" + pair + "': expected section.key=value (e.g. decoder.transition_penalty=300)");
    out.push_back(pair);
  }
  return out;
}

IdentifySetup load_identify_setup(const IdentifyConfig& c,
                                  const std::function<void(const std::string&)>& progress) {
  if (c.model_path.empty() == c.task_path.empty())
    throw InputError("give exactly one of --model M.cfm and --task TASK.yaml");
  IdentifySetup s;
  if (!c.config_path.empty() || !c.overrides.empty()) {
    const std::string name = c.config_path.empty() ? "--set" : c.config_path;
    YAML::Node doc = c.config_path.empty() ? YAML::Node(YAML::NodeType::Map)
                                           : cfid::yaml::load_file(c.config_path);
    if (!doc.IsMap()) throw InputError(name + ": expected a mapping (filter:, decoder:)");
    for (const auto& pair : c.overrides) {
      const size_t eq = pair.find('='), dot = pair.find('.');
      const std::string section = pair.substr(0, dot), key = pair.substr(dot + 1, eq - dot - 1);
      if (section != "filter" && section != "decoder")
        throw InputError("--set: '" + pair + "': section must be filter or decoder");
      if (!doc[section]) doc[section] = YAML::Node(YAML::NodeType::Map);
      doc[section][key] = YAML::Load(pair.substr(eq + 1));
    }
    if (doc["filter"]) s.filter = filter::parse_filter_params(doc, name);
    if (doc["decoder"]) s.decoder = parse_decoder_params(doc, name);
  }
  if (c.particles >= 0) {
    if (c.particles < 1 || c.particles > 100000000)
      throw InputError("--particles: must be in 1..100000000, got " + std::to_string(c.particles));
    s.filter.particles = static_cast<int>(c.particles);
  }
  if (c.seed >= 0) s.filter.seed = static_cast<uint64_t>(c.seed);
  filter::validate(s.filter, c.config_path.empty() ? "filter" : c.config_path);
  validate(s.decoder, c.config_path.empty() ? "decoder" : c.config_path);
  s.model = c.model_path.empty() ? filter::load_or_build_model(c.task_path, c.cache_dir, progress)
                                 : model::load_model(c.model_path);
  return s;
}

}  // namespace cfid::decode
