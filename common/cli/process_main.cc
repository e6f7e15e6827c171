#include "common/cli/process_main.h"

#include <signal.h>

#include <cstdlib>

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
  if (!given.empty()) return given;
  const char* env = std::getenv("LCM_DEFAULT_URL");
  if (env && *env) return env;
  return kDefaultLcmUrl;
}

void install_stop_signals(bool flush_on_sigusr1) {
  install(SIGINT, on_stop_signal);
  install(SIGTERM, on_stop_signal);
  if (flush_on_sigusr1) install(SIGUSR1, on_flush_signal);
}

const std::atomic<bool>& stop_flag() { return g_stop; }

bool take_flush_request() { return g_flush.exchange(false); }

}  // namespace cfid::cli
