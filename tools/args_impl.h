#pragma once

#include <cstdio>
#include <exception>
#include <new>

#include "common/errors.h"

namespace cfid::tools {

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

}  // namespace cfid::tools
