// Where tests find the repository, the build tree, the demonstrations the repository carries
// (tests/data/) and the larger data sets it does not (CFID_SHARED_DIR; all set by CTest).
#pragma once

#include <cstdio>
#include <cstdlib>
#include <fstream>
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
// The physics demonstrations the repository carries (tests/data/physics/README.md).
inline std::string bundled_physics_dir() { return source_dir() + "/tests/data/physics"; }

// shared_dir()/data/SUB when FILE is in it; otherwise says SKIPPED, naming the test and what
// is missing, and ends the process with 77, which CTest reports as skipped. Only for test
// cases that run as a test of their own (tests/CMakeLists.txt cfid_shared_test), so that no
// other test case is cut short with them.
inline std::string shared_data_or_skip(const std::string& test, const std::string& sub,
                                       const std::string& file) {
  const std::string dir = shared_dir() + "/data/" + sub;
  if (!std::ifstream(dir + "/" + file)) {
    std::printf("SKIPPED: %s needs %s/%s (the larger data sets are not in the repository; "
                "-DCFID_SHARED_DIR=DIR points at them)\n",
                test.c_str(), dir.c_str(), file.c_str());
    std::fflush(stdout);
    std::exit(77);
  }
  return dir;
}
}  // namespace cfid::test
