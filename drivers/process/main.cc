// cfid-ft-driver: a six-axis F/T sensor (ATI Net CAN OEM over SocketCAN or slcan, or the
// simulated sensor) to FT_RAW, FT_WRENCH and FT_STATUS on LCM.
//   cfid-ft-driver --config config/ft_driver.yaml [--lcm-url URL] [--transport URL]
//                  [--realtime] [--duration S] [--check]
#include <lcm/lcm-cpp.hpp>

#include <csignal>
#include <cstdio>

#include "common/cli/args.h"
#include "common/cli/lcm_url.h"
#include "common/cli/process_main.h"
#include "common/cli/run_guarded.h"
#include "common/errors.h"
#include "common/realtime.h"
#include "drivers/process/driver_params.h"
#include "drivers/process/ft_driver.h"

int main(int argc, char** argv) {
  using namespace cfid;
  return cli::run_guarded("cfid-ft-driver", [&]() -> int {
    cli::ArgParser args("cfid-ft-driver",
                          "cfid-ft-driver --config FILE [options]\n"
                          "Reads a force/torque sensor and publishes FT_RAW, FT_WRENCH and FT_STATUS on LCM.");
    args.option("config", "driver configuration (YAML), e.g. config/ft_driver.yaml");
    args.option("lcm-url", std::string("LCM URL (default: the config's lcm.url, $LCM_DEFAULT_URL, ") + cli::kDefaultLcmUrl + ")");
    args.flag("allow-network", cli::kAllowNetworkHelp);
    args.option("transport", "override transport.url (slcan:DEV, socketcan:IFACE, sim:CSV, candump:LOG, rdt:HOST[:PORT])");
    args.flag("realtime", "SCHED_FIFO, mlockall and CPU pinning (realtime: section of the config)");
    args.option("rt-priority", "SCHED_FIFO priority with --realtime (overrides the config)");
    args.option("rt-cpu", "CPU to pin to with --realtime (overrides the config)");
    args.option("duration", "stop after this many seconds (0: run until SIGINT/SIGTERM)", "0");
    args.flag("check", "validate the configuration and exit");
    std::vector<std::string> a(argv + 1, argv + argc);
    if (!args.parse(a)) return kExitOk;
    if (!args.has("config")) throw InputError("--config FILE is required (see --help)");

    drivers::DriverParams params = drivers::load_driver_params(args.get("config"));
    if (args.has("transport")) {
      drivers::set_transport_url(params, args.get("transport"), "--transport", ".");
    }
    if (params.transport_kind == "candump") {
      params.poll = false;
      if (params.calibration_from_sensor) {
        throw InputError("--transport candump: a recording cannot answer calibration reads: give "
                         "sensor.calibration (matrix and counts) in the config");
      }
    }
    if (params.transport_kind == "sim" && !params.poll) {
      throw InputError("--transport sim: the simulated sensor answers polls only: sensor.poll must be true");
    }
    const double duration = args.get_double("duration");
    if (!(duration >= 0)) throw InputError("--duration must be >= 0");
    params.realtime.enabled = args.has("realtime");
    if (args.has("rt-priority")) params.realtime.priority = static_cast<int>(args.get_int("rt-priority"));
    if (args.has("rt-cpu")) params.realtime.cpu = static_cast<int>(args.get_int("rt-cpu"));
    // Build the transport now so that a bad sim CSV is reported as bad input.
    std::unique_ptr<drivers::CanTransport> transport = drivers::make_transport(params);
    if (args.has("check")) {
      std::printf("%s: configuration ok (transport %s)\n", args.get("config").c_str(),
                  transport ? transport->describe().c_str() : params.transport_url.c_str());
      return kExitOk;
    }

    const std::string url = cli::resolve_lcm_url(args.has("lcm-url") ? args.get("lcm-url") : params.lcm_url);
    cli::require_local_lcm_url(url, args.has("allow-network"));
    lcm::LCM lcm(url);
    if (!lcm.good()) throw IoError("LCM: cannot open '" + url + "'");

    cli::install_stop_signals();
    // A transport whose peer went away fails its write (EPIPE) instead of ending the process.
    std::signal(SIGPIPE, SIG_IGN);

    drivers::FtDriver driver(params, lcm, std::move(transport));
    driver.start();
    apply_realtime(params.realtime, "cfid-ft-driver");
    const drivers::DriverOutcome out = driver.run(cli::stop_flag(), duration);
    std::fprintf(stderr, "cfid-ft-driver: %s after %lld samples, %lld messages rejected, %lld commands refused\n",
                 out.end_reason.c_str(), static_cast<long long>(out.samples),
                 static_cast<long long>(driver.messages_rejected()),
                 static_cast<long long>(driver.commands_refused()));
    return kExitOk;
  });
}
