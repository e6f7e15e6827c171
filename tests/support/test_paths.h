// Where tests find the repository, the build tree and ../shared (set by CTest).
#pragma once

#include <cstdlib>
#include <string>

namespace cfid::test {
inline std::string env_or(const char* name, const char* fallback) {
  const char* v = std::getenv(name);
  return v ? std::string(v) : std::string(fallback);
}
inline std::string source_dir() { return env_or("CFID_SOURCE_DIR", "."); }
inline std::string build_dir() { return env_or("CFID_BUILD_DIR", "build"); }
inline std::string shared_dir() { return env_or("CFID_SHARED_DIR", "../shared"); }
inline std::string bin_dir() { return build_dir() + "/bin"; }
}  // namespace cfid::test
