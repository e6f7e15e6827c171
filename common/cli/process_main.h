// What the main of every cfid process shares (cfid-ft-driver, cfid-estimator, cfid-exporter):
// the stop flag that SIGINT and SIGTERM raise, the flush request that SIGUSR1 raises, and the
// LCM URL when none is given.
#pragma once

#include <atomic>
#include <string>

namespace cfid::cli {

// The socket receive buffer the default URL asks for: the FT chain puts ~3 kHz of small
// datagrams on the group (every process's socket gets all channels), and the kernel's default
// (net.core.rmem_default, 208 KiB) holds a fraction of a second of them; 2 MiB holds over a
// second, so a process starved of CPU for that long loses nothing.
constexpr long kDefaultRecvBufBytes = 2097152;

// udpm on the default group with ttl 0 (nothing leaves the host) and kDefaultRecvBufBytes.
constexpr const char* kDefaultLcmUrl = "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=2097152";

// `given` (a --lcm-url flag, or a config's URL) when it is not empty, else $LCM_DEFAULT_URL
// when set, else kDefaultLcmUrl. A URL given is used as given. The first call also checks the
// URL's recv_buf_size against the kernel's limit (warn_recv_buf_limit).
std::string resolve_lcm_url(const std::string& given);

// The recv_buf_size option of an LCM URL in bytes, or -1 when the URL has none (or an
// unreadable one: LCM warns about that itself).
long url_recv_buf_size(const std::string& url);

// The warning to print when `url` asks for a receive buffer above `rmem_max` (the kernel caps
// SO_RCVBUF at net.core.rmem_max for an unprivileged process), with the sysctl command that
// raises the limit; empty when the URL asks for none, or for no more than the limit, or when
// the limit is unknown (rmem_max < 0).
std::string recv_buf_limit_warning(const std::string& url, long rmem_max);

// /proc/sys/net/core/rmem_max, or -1 when it cannot be read.
long read_rmem_max();

// Prints recv_buf_limit_warning(url, read_rmem_max()) on stderr, once per process; never
// fails (a smaller buffer only makes loss under load more likely).
void warn_recv_buf_limit(const std::string& url);

// SIGINT and SIGTERM set stop_flag(); with `flush_on_sigusr1`, SIGUSR1 sets the flush request.
// The handlers are installed without SA_RESTART, so that a blocking wait (LCM's handle, a
// poll) returns early and the loop sees the flag.
void install_stop_signals(bool flush_on_sigusr1 = false);

// Set once SIGINT or SIGTERM has arrived (lock-free: set from the signal handler).
const std::atomic<bool>& stop_flag();

// True once for every SIGUSR1 received since the last call.
bool take_flush_request();

}  // namespace cfid::cli
