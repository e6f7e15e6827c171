// cfid-exporter: subscribes CF_PATH and CF_MODEL and writes one plan file per demonstration,
// atomically, once its path is final. SIGUSR1 ends the current demonstration now;
// SIGINT/SIGTERM export what is pending and exit 0 (1 when plans could not be written: they
// stay in the estimator's re-published path, and a restarted exporter writes them). What it
// exported last is kept in out_dir/.cfid-exporter-<model hash>.state across restarts.
#include <lcm/lcm-cpp.hpp>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "common/cli/args.h"
#include "common/cli/lcm_url.h"
#include "common/cli/process_main.h"
#include "common/cli/run_guarded.h"
#include "common/errors.h"
#include "estimator/model/model_file.h"
#include "planner_export/exporter.h"

int main(int argc, char** argv) {
  using namespace cfid;
  return cli::run_guarded("cfid-exporter", [&]() -> int {
    cli::ArgParser p("cfid-exporter",
                       "cfid-exporter --model M.cfm [--out-dir DIR] [--end-after S] [--config exporter.yaml] [--lcm-url URL]");
    p.option("model", "the model file the estimator runs");
    p.option("config", "exporter params (YAML: out_dir, end_after_s)");
    p.option("out-dir", "where plans are written (overrides the config)");
    p.option("end-after", "seconds without contact that end a demonstration (overrides the config)");
    p.option("lcm-url", "LCM URL (default: $LCM_DEFAULT_URL or udpm://239.255.76.67:7667?ttl=0)");
    p.flag("allow-network", cli::kAllowNetworkHelp);
    p.flag("quiet", "print only the plans written");
    if (!p.parse(std::vector<std::string>(argv + 1, argv + argc))) return kExitOk;
    if (!p.has("model")) throw InputError("--model M.cfm is required");
    planner_export::ExporterParams params;
    if (p.has("config")) params = planner_export::load_exporter_params(p.get("config"));
    if (p.has("out-dir")) params.out_dir = p.get("out-dir");
    if (p.has("end-after")) params.end_after_s = p.get_double("end-after");
    planner_export::validate(params);
    const model::Model model = model::load_model(p.get("model"));
    params.state_file = planner_export::state_file_for(params.out_dir, model.hash);

    const std::string url = cli::resolve_lcm_url(p.get("lcm-url"));
    cli::require_local_lcm_url(url, p.has("allow-network"));
    lcm::LCM lcm(url);
    if (!lcm.good()) throw IoError("cannot open LCM at " + url);
    planner_export::Exporter exporter(model, params);
    for (const auto& t : exporter.removed_temporaries())
      std::fprintf(stderr, "cfid-exporter: removed %s, the temporary of a killed exporter\n", t.c_str());
    const bool quiet = p.has("quiet");

    // Raw handlers: every message is checked (lcmtypes/wire_check.h) before it is decoded.
    // Every plan written is printed once, whichever call wrote it.
    size_t printed = 0;
    auto print_written = [&] {
      for (; printed < exporter.written().size(); ++printed)
        std::printf("plan: %s\n", exporter.written()[printed].c_str());
      std::fflush(stdout);
    };
    struct Handler {
      planner_export::Exporter& exporter;
      void on_path(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
        exporter.on_path_message(rbuf->data, rbuf->data_size, rbuf->recv_utime, channel);
      }
      void on_model(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
        exporter.on_model_message(rbuf->data, rbuf->data_size, rbuf->recv_utime, channel);
      }
    } handler{exporter};
    lcm::Subscription* s1 = lcm.subscribe("CF_PATH", &Handler::on_path, &handler);
    lcm::Subscription* s2 = lcm.subscribe("CF_MODEL", &Handler::on_model, &handler);
    s1->setQueueCapacity(1000);
    s2->setQueueCapacity(100);

    cli::install_stop_signals(/*flush_on_sigusr1=*/true);
    if (!quiet)
      std::fprintf(stderr, "cfid-exporter: model %s (%s), plans into %s/, end after %.2f s without contact\n",
                   model.hash.substr(0, 12).c_str(), model.task.name.c_str(), params.out_dir.c_str(),
                   params.end_after_s);

    std::string last_error;
    const std::atomic<bool>& stop = cli::stop_flag();
    while (!stop.load()) {
      int rc = lcm.handleTimeout(100);
      // A signal interrupts the wait (EINTR): that is how SIGTERM and SIGUSR1 arrive.
      const bool flush = cli::take_flush_request();
      if (rc < 0 && errno != EINTR && !stop.load() && !flush) throw IoError("LCM receive failed: " + std::string(std::strerror(errno)));
      if (flush) exporter.flush();
      exporter.tick();  // plans not written yet, after their back-off
      print_written();
      // Write errors are reported even with --quiet: a plan is waiting.
      if ((!quiet || exporter.counters().plans_pending > 0) && exporter.counters().last_error != last_error) {
        last_error = exporter.counters().last_error;
        std::fprintf(stderr, "cfid-exporter: %s\n", last_error.c_str());
      }
    }
    exporter.flush();
    print_written();
    const auto& c = exporter.counters();
    if (!quiet)
      std::fprintf(stderr,
                   "cfid-exporter: %lld paths, %lld plans (%lld truncated), %lld foreign-model paths, %lld malformed, "
                   "%lld undecodable, %lld out of order, %lld estimator runs, %lld steps lost, %lld write errors\n",
                   (long long)c.paths_received, (long long)c.plans_written, (long long)c.truncated_plans,
                   (long long)c.foreign_model_paths, (long long)c.malformed_paths,
                   (long long)c.malformed_messages, (long long)c.out_of_order_messages,
                   (long long)c.estimator_runs, (long long)c.steps_lost, (long long)c.write_errors);
    if (c.plans_pending > 0)
      throw IoError(std::to_string(c.plans_pending) + " plan(s) could not be written (" + c.last_error +
                    "); a restarted exporter writes them from the estimator's path");
    return kExitOk;
  });
}
