#include "common/demand.h"

#include <cstdio>
#include <cstdlib>

namespace cfid::internal {
void demand_failed(const char* condition, const char* func, const char* file, int line) {
  std::fprintf(stderr, "cfid: internal error: CFID_DEMAND(%s) failed in %s at %s:%d\n", condition,
               func, file, line);
  std::fflush(stderr);
  std::abort();
}
}  // namespace cfid::internal
