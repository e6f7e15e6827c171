// The shell of every main and subcommand: runs `body` and turns what it throws into an exit
// code and one line on stderr, "PROGRAM: message". cfid::InputError (bad usage or input) is
// exit 2, anything else exit 1 (common/errors.h).
#pragma once

#include <cstdio>
#include <exception>
#include <new>
#include <string>

#include "common/errors.h"

namespace cfid::cli {

template <typename F>
int run_guarded(const std::string& program, F body) {
  try {
    return body();
  } catch (const cfid::InputError& e) {
    std::fprintf(stderr, "%s: %s\n", program.c_str(), e.what());
    return kExitBadInput;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "%s: out of memory\n", program.c_str());
    return kExitFailure;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", program.c_str(), e.what());
    return kExitFailure;
  }
}

}  // namespace cfid::cli
