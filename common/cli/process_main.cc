#include "common/cli/process_main.h"

#include <signal.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>

#include "common/cli/lcm_url.h"

namespace cfid::cli {

namespace {

std::atomic<bool> g_stop{false};
std::atomic<bool> g_flush{false};
static_assert(std::atomic<bool>::is_always_lock_free, "the signal handler needs a lock-free flag");

extern "C" void on_stop_signal(int) { g_stop.store(true); }
extern "C" void on_flush_signal(int) { g_flush.store(true); }

void install(int sig, void (*handler)(int)) {
  struct sigaction sa {};
  sa.sa_handler = handler;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;  // no SA_RESTART
  sigaction(sig, &sa, nullptr);
}

}  // namespace

std::string resolve_lcm_url(const std::string& given) {
  std::string url = kDefaultLcmUrl;
  const char* env = std::getenv("LCM_DEFAULT_URL");
  if (!given.empty()) url = given;
  else if (env && *env) url = env;
  warn_recv_buf_limit(url);
  return url;
}

long url_recv_buf_size(const std::string& url) {
  std::string value;
  if (!lcm_url_option(url, "recv_buf_size", value)) return -1;
  if (value.empty() || value.find_first_not_of("0123456789") != std::string::npos || value.size() > 15)
    return -1;
  return std::stol(value);
}

std::string recv_buf_limit_warning(const std::string& url, long rmem_max) {
  const long wanted = url_recv_buf_size(url);
  if (wanted < 0 || rmem_max < 0 || wanted <= rmem_max) return "";
  return "LCM URL " + url + " asks for a " + std::to_string(wanted) +
         "-byte receive buffer, above the kernel's limit net.core.rmem_max = " +
         std::to_string(rmem_max) + ": the buffer is capped and messages may be lost under load; "
         "raise the limit with `sudo sysctl -w net.core.rmem_max=" + std::to_string(wanted) + "`";
}

long read_rmem_max() {
  std::ifstream in("/proc/sys/net/core/rmem_max");
  long value = -1;
  if (!(in >> value)) return -1;
  return value;
}

void warn_recv_buf_limit(const std::string& url) {
  static std::atomic<bool> warned{false};
  if (warned.exchange(true)) return;
  const std::string text = recv_buf_limit_warning(url, read_rmem_max());
  if (!text.empty()) std::fprintf(stderr, "warning: %s\n", text.c_str());
}

void install_stop_signals(bool flush_on_sigusr1) {
  install(SIGINT, on_stop_signal);
  install(SIGTERM, on_stop_signal);
  if (flush_on_sigusr1) install(SIGUSR1, on_flush_signal);
}

const std::atomic<bool>& stop_flag() { return g_stop; }

bool take_flush_request() { return g_flush.exchange(false); }

}  // namespace cfid::cli
