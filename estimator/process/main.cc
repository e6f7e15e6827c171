// cfid-estimator: the online contact formation estimator (LCM in, LCM out).
//   cfid-estimator --model M.cfm --config estimator.yaml [--lcm-url URL] [--realtime] [--check]
#include <signal.h>

#include <atomic>
#include <cstdio>
#include <memory>

#include "common/errors.h"
#include "common/yaml_params.h"
#include "estimator/decode/decoder.h"
#include "estimator/filter/filter_params.h"
#include "estimator/model/model_file.h"
#include "estimator/process/decoder_path.h"
#include "estimator/process/estimator.h"
#include "estimator/process/process_params.h"
#include "tools/args.h"

namespace {

std::atomic<bool> g_stop{false};
static_assert(std::atomic<bool>::is_always_lock_free, "the signal handler needs a lock-free flag");

extern "C" void on_signal(int) { g_stop.store(true); }

void install_signal_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;  // no SA_RESTART: waits return early
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

constexpr const char* kProgram = "cfid-estimator";

int run(int argc, char** argv) {
  using namespace cfid;
  tools::ArgParser parser(
      kProgram,
      "cfid-estimator --model M.cfm --config estimator.yaml [--lcm-url URL] [--realtime] [--check]\n\n"
      "Subscribes FT_WRENCH; one filter step per wrench; publishes CF_BELIEF per step, CF_PATH\n"
      "when the decoded path changes, CF_MODEL at start and 1 Hz, CF_STATUS at 10 Hz\n"
      "(../shared/spec/lcm-channels.md). SIGINT / SIGTERM: finish the step, flush CF_PATH\n"
      "(all steps final), exit 0. Refuses to start (exit 1) when the memory it needs exceeds\n"
      "filter.memory_budget.");
  parser.option("model", "model file (.cfm)");
  parser.option("config", "estimator configuration (filter:, decoder:, process:)");
  parser.option("lcm-url", "LCM URL (default: $LCM_DEFAULT_URL, else " +
                               std::string(process::kDefaultLcmUrl) + ")");
  parser.flag("realtime", "SCHED_FIFO, mlockall and CPU affinity (needs privileges)");
  parser.flag("check", "load and check everything, print the memory plan, and exit");
  if (!parser.parse(std::vector<std::string>(argv + 1, argv + argc))) return kExitOk;
  // Before the (slow, for 3D models) loading: a SIGTERM during start-up still ends in a clean
  // exit 0 once the loop sees the flag.
  install_signal_handlers();
  if (!parser.has("model")) throw InputError(std::string(kProgram) + ": --model is required");
  if (!parser.has("config")) throw InputError(std::string(kProgram) + ": --config is required");

  // The whole configuration is checked before anything starts.
  const std::string config = parser.get("config");
  const YAML::Node doc = yaml::load_file(config);
  process::check_config_sections(doc, config);
  // A missing section means its defaults (the parsers take a document without the section
  // key as the section itself, so an absent section gets an empty node).
  const YAML::Node empty;
  const bool is_map = doc && doc.IsMap();
  const filter::FilterParams filter_params =
      filter::parse_filter_params(is_map && doc["filter"] ? doc : empty, config);
  filter::validate(filter_params, config + ": filter");
  const decode::DecoderParams decoder_params =
      decode::parse_decoder_params(is_map && doc["decoder"] ? doc : empty, config);
  decode::validate(decoder_params, config + ": decoder");
  const process::ProcessParams params = process::parse_process_params(doc, config);
  const model::Model model = model::load_model(parser.get("model"));
  // CF_PATH: the online fixed-lag smoother (decoder.lag_s after a step ends, it is final).
  std::unique_ptr<process::PathSource> path =
      std::make_unique<process::FixedLagPath>(model, decoder_params);

  const process::MemoryPlan plan =
      process::plan_memory(model, filter_params, params, path ? path->bytes() : 0);
  std::printf("%s: model %s (%s, %d CFs), %d particles\n%s: %s\n", kProgram, model.hash.substr(0, 12).c_str(),
              model.task.name.c_str(), model.n_cf(), filter_params.particles, kProgram,
              plan.describe().c_str());
  std::fflush(stdout);
  process::check_budget(plan);  // BudgetError: exit 1, saying by how much
  if (parser.has("check")) return kExitOk;

  const std::string url = process::resolve_lcm_url(parser.get("lcm-url"));
  lcm::LCM lcm(url);
  if (!lcm.good())
    throw IoError("LCM: cannot open '" + url + "' (udpm needs a multicast route, e.g. "
                  "`ip route add 224.0.0.0/4 dev lo`)");
  process::Estimator estimator(model, filter_params, params, lcm, std::move(path));
  std::printf("%s: running on %s (%s)\n", kProgram, url.c_str(),
              parser.has("realtime") ? "realtime" : "unprivileged");
  std::fflush(stdout);
  const process::RunReport r = estimator.run(g_stop, parser.has("realtime"));
  std::printf("%s: stopped: %llu wrenches received, %llu steps, %llu invalid, %llu undecodable, "
              "%llu ring overflows, %llu deadline misses, %llu messages published (%llu dropped, "
              "%llu publish errors), %llu queued at stop\n",
              kProgram, (unsigned long long)r.wrenches_received, (unsigned long long)r.steps,
              (unsigned long long)r.invalid_inputs, (unsigned long long)r.decode_errors,
              (unsigned long long)r.queue_overflows, (unsigned long long)r.deadline_misses,
              (unsigned long long)r.messages_published, (unsigned long long)r.messages_dropped,
              (unsigned long long)r.publish_errors, (unsigned long long)r.dropped_at_stop);
  if (r.io_failed) throw IoError(r.error);
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  return cfid::tools::run_guarded(kProgram, [&] { return run(argc, argv); });
}
