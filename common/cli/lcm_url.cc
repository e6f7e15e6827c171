#include "common/cli/lcm_url.h"

#include <cerrno>
#include <cstdlib>

#include "common/errors.h"

namespace cfid::cli {

int udpm_ttl(const std::string& url) {
  if (url.rfind("udpm://", 0) != 0) return -1;
  const size_t query = url.find('?');
  if (query == std::string::npos) return 0;
  // Options are key=value pairs joined by '&'; the last ttl given is the one LCM takes.
  int ttl = 0;
  size_t at = query + 1;
  while (at <= url.size()) {
    size_t end = url.find('&', at);
    if (end == std::string::npos) end = url.size();
    const std::string pair = url.substr(at, end - at);
    if (pair.rfind("ttl=", 0) == 0) {
      const std::string value = pair.substr(4);
      char* stop = nullptr;
      errno = 0;
      const long v = value.empty() ? -1 : std::strtol(value.c_str(), &stop, 10);
      if (value.empty() || errno != 0 || *stop != '\0' || v < 0 || v > 255)
        throw InputError("LCM URL '" + url + "': ttl '" + value + "' is not an integer in 0..255");
      ttl = static_cast<int>(v);
    }
    at = end + 1;
  }
  return ttl;
}

void require_local_lcm_url(const std::string& url, bool allow_network) {
  const int ttl = udpm_ttl(url);
  if (ttl > 0 && !allow_network)
    throw InputError("LCM URL '" + url + "': ttl " + std::to_string(ttl) +
                     " sends every message off this host; use ttl=0, or pass --allow-network "
                     "to accept it (docs/running.md, \"A bus only this host can write to\")");
}

}  // namespace cfid::cli
