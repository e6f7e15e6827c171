#include "common/cli/lcm_url.h"

#include <cerrno>
#include <cstdlib>

#include "common/errors.h"

namespace cfid::cli {

bool lcm_url_option(const std::string& url, const std::string& key, std::string& value) {
  const size_t query = url.find('?');
  if (query == std::string::npos) return false;
  bool found = false;
  for (size_t at = query + 1; at <= url.size();) {
    size_t end = url.find('&', at);
    if (end == std::string::npos) end = url.size();
    // The key at an option's start only, followed by '='.
    if (end - at > key.size() && url.compare(at, key.size(), key) == 0 && url[at + key.size()] == '=') {
      value = url.substr(at + key.size() + 1, end - at - key.size() - 1);
      found = true;
    }
    at = end + 1;
  }
  return found;
}

int udpm_ttl(const std::string& url) {
  if (url.rfind("udpm://", 0) != 0) return -1;
  std::string value;
  if (!lcm_url_option(url, "ttl", value)) return 0;
  char* stop = nullptr;
  errno = 0;
  const long v = value.empty() ? -1 : std::strtol(value.c_str(), &stop, 10);
  if (value.empty() || errno != 0 || *stop != '\0' || v < 0 || v > 255)
    throw InputError("LCM URL '" + url + "': ttl '" + value + "' is not an integer in 0..255");
  return static_cast<int>(v);
}

void require_local_lcm_url(const std::string& url, bool allow_network) {
  const int ttl = udpm_ttl(url);
  if (ttl > 0 && !allow_network)
    throw InputError("LCM URL '" + url + "': ttl " + std::to_string(ttl) +
                     " sends every message off this host; use ttl=0, or pass --allow-network "
                     "to accept it (docs/running.md, \"A bus only this host can write to\")");
}

}  // namespace cfid::cli
