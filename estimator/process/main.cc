// cfid-estimator: the online contact formation estimator (LCM in, LCM out).
//   cfid-estimator --model M.cfm --config estimator.yaml [--lcm-url URL] [--realtime] [--check]
#include <cstdio>
#include <memory>

#include "common/cli/args.h"
#include "common/cli/lcm_url.h"
#include "common/cli/process_main.h"
#include "common/cli/run_guarded.h"
#include "common/errors.h"
#include "estimator/config/estimator_config.h"
#include "estimator/decode/fixed_lag.h"
#include "estimator/model/model_file.h"
#include "estimator/process/estimator.h"
#include "estimator/process/process_params.h"

namespace {

constexpr const char* kProgram = "cfid-estimator";

int run(int argc, char** argv) {
  using namespace cfid;
  cli::ArgParser parser(
      kProgram,
      "cfid-estimator --model M.cfm --config estimator.yaml [--lcm-url URL] [--realtime] [--check]\n\n"
      "Subscribes FT_WRENCH; one filter step per wrench; publishes CF_BELIEF per step, CF_PATH\n"
      "when the decoded path changes, CF_MODEL at start and 1 Hz, CF_STATUS at 10 Hz\n"
      "(docs/formats.md). SIGINT / SIGTERM: finish the step, flush CF_PATH\n"
      "(all steps final), exit 0. Refuses to start (exit 1) when the memory it needs exceeds\n"
      "filter.memory_budget.");
  parser.option("model", "model file (.cfm)");
  parser.option("config", "estimator configuration (filter:, decoder:, process:)");
  parser.option("lcm-url", "LCM URL (default: $LCM_DEFAULT_URL, else " +
                               std::string(cli::kDefaultLcmUrl) + ")");
  parser.flag("allow-network", cli::kAllowNetworkHelp);
  parser.flag("realtime", "SCHED_FIFO, mlockall and CPU affinity (needs privileges)");
  parser.flag("check", "load and check everything, print the memory plan, and exit");
  if (!parser.parse(std::vector<std::string>(argv + 1, argv + argc))) return kExitOk;
  // Before the (slow, for 3D models) loading: a SIGTERM during start-up still ends in a clean
  // exit 0 once the loop sees the flag.
  cli::install_stop_signals();
  if (!parser.has("model")) throw InputError(std::string(kProgram) + ": --model is required");
  if (!parser.has("config")) throw InputError(std::string(kProgram) + ": --config is required");

  // The whole configuration is checked before anything starts.
  const std::string config_path = parser.get("config");
  const config::EstimatorConfig config = config::load_estimator_config(config_path);
  const process::ProcessParams params = process::load_process_params(config_path);
  // filter.sample_rate_hz auto: the input's nominal rate; the fixed-lag decoder counts its
  // lag and minimum step in samples of the same rate.
  filter::FilterParams filter_params = config.filter;
  if (filter_params.sample_rate_hz == 0) filter_params.sample_rate_hz = params.nominal_rate_hz;
  decode::DecoderParams decoder_params = config.decoder;
  decoder_params.sample_rate_hz = filter_params.sample_rate_hz;
  const model::Model model = model::load_model(parser.get("model"));
  // CF_PATH: the online fixed-lag smoother (decoder.lag_s after a step ends, it is final).
  auto decoder = std::make_unique<decode::FixedLagDecoder>(model, decoder_params);

  const process::MemoryPlan plan =
      process::plan_memory(model, filter_params, params, decoder->bytes());
  std::printf("%s: model %s (%s, %d CFs), %d particles\n%s: %s\n", kProgram, model.hash.substr(0, 12).c_str(),
              model.task.name.c_str(), model.n_cf(), filter_params.particles, kProgram,
              plan.describe().c_str());
  std::fflush(stdout);
  process::check_budget(plan);  // BudgetError: exit 1, saying by how much
  if (parser.has("check")) return kExitOk;

  const std::string url = cli::resolve_lcm_url(parser.get("lcm-url"));
  cli::require_local_lcm_url(url, parser.has("allow-network"));
  lcm::LCM lcm(url);
  if (!lcm.good())
    throw IoError("LCM: cannot open '" + url + "' (udpm needs a multicast route, e.g. "
                  "`ip route add 224.0.0.0/4 dev lo`)");
  process::Estimator estimator(model, filter_params, params, lcm, std::move(decoder));
  std::printf("%s: running on %s (%s)\n", kProgram, url.c_str(),
              parser.has("realtime") ? "realtime" : "unprivileged");
  std::fflush(stdout);
  const process::RunReport r = estimator.run(cli::stop_flag(), parser.has("realtime"));
  std::printf("%s: stopped: %llu wrenches received, %llu lost (seq %lld..%lld, %llu duplicates, "
              "%llu restarts), %llu steps, %llu invalid (%llu out of order, "
              "%llu implausible), %llu undecodable, "
              "%llu ring overflows, %llu deadline misses, %llu messages published (%llu dropped, "
              "%llu publish errors), %llu backlog dropped, %llu drained at stop, %llu dropped at stop, "
              "%llu poses (%llu with their wrench)\n",
              kProgram, (unsigned long long)r.wrenches_received, (unsigned long long)r.wrenches_lost,
              (long long)r.first_seq, (long long)r.last_seq, (unsigned long long)r.seq_duplicates,
              (unsigned long long)r.seq_restarts, (unsigned long long)r.steps,
              (unsigned long long)r.invalid_inputs, (unsigned long long)r.out_of_order,
              (unsigned long long)r.implausible, (unsigned long long)r.decode_errors,
              (unsigned long long)r.queue_overflows, (unsigned long long)r.deadline_misses,
              (unsigned long long)r.messages_published, (unsigned long long)r.messages_dropped,
              (unsigned long long)r.publish_errors, (unsigned long long)r.backlog_dropped,
              (unsigned long long)r.drained_at_stop, (unsigned long long)r.dropped_at_stop,
              (unsigned long long)r.poses_received, (unsigned long long)r.poses_used);
  if (r.io_failed) throw IoError(r.error);
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  return cfid::cli::run_guarded(kProgram, [&] { return run(argc, argv); });
}
