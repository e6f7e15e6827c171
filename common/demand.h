// CFID_DEMAND(condition): a broken invariant of cfid itself, never bad user input.
// It prints where and aborts, in every build type (after Drake's DRAKE_DEMAND).
// For bad input, throw cfid::InputError instead.
#pragma once

namespace cfid::internal {
[[noreturn]] void demand_failed(const char* condition, const char* func, const char* file, int line);
}

#define CFID_DEMAND(condition)                                                        \
  do {                                                                                \
    if (!(condition)) {                                                               \
      ::cfid::internal::demand_failed(#condition, __func__, __FILE__, __LINE__);      \
    }                                                                                 \
  } while (0)
