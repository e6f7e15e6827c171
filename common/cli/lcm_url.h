// Whether an LCM URL keeps the bus on this host. udpm with ttl 0 sends nothing off the host,
// but its socket still accepts any host on the LAN that sends to the group (docs/running.md,
// "A bus only this host can write to"); ttl > 0 sends every message off the host as well.
// The processes refuse ttl > 0 unless told --allow-network.
#pragma once

#include <string>

namespace cfid::cli {

// The value of option `key` in an LCM URL's query (after '?', options joined by '&'): the last
// one given, as LCM takes it. False when the URL has no such option.
bool lcm_url_option(const std::string& url, const std::string& key, std::string& value);

// The ttl of a udpm URL (its `ttl=` option; 0 when absent, as LCM takes it); -1 for a URL of
// another provider (memq, file, tcpq).
// @throw InputError a udpm URL whose ttl is not an integer in 0..255.
int udpm_ttl(const std::string& url);

// @throw InputError when `url` is udpm with ttl > 0 and allow_network is false: the message
// names the URL and the flag that accepts it.
void require_local_lcm_url(const std::string& url, bool allow_network);

// The --allow-network flag's help text, the same in every program.
constexpr const char* kAllowNetworkHelp =
    "accept an LCM URL whose packets leave this host (udpm with ttl > 0)";

}  // namespace cfid::cli
