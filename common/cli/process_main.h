// What the main of every cfid process shares (cfid-ft-driver, cfid-estimator, cfid-exporter):
// the stop flag that SIGINT and SIGTERM raise, the flush request that SIGUSR1 raises, and the
// LCM URL when none is given.
#pragma once

#include <atomic>
#include <string>

namespace cfid::cli {

// udpm on the default group with ttl 0: nothing leaves the host.
constexpr const char* kDefaultLcmUrl = "udpm://239.255.76.67:7667?ttl=0";

// `given` (a --lcm-url flag, or a config's URL) when it is not empty, else $LCM_DEFAULT_URL
// when set, else kDefaultLcmUrl.
std::string resolve_lcm_url(const std::string& given);

// SIGINT and SIGTERM set stop_flag(); with `flush_on_sigusr1`, SIGUSR1 sets the flush request.
// The handlers are installed without SA_RESTART, so that a blocking wait (LCM's handle, a
// poll) returns early and the loop sees the flag.
void install_stop_signals(bool flush_on_sigusr1 = false);

// Set once SIGINT or SIGTERM has arrived (lock-free: set from the signal handler).
const std::atomic<bool>& stop_flag();

// True once for every SIGUSR1 received since the last call.
bool take_flush_request();

}  // namespace cfid::cli
