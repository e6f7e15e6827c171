// The one Catch2 main of every test binary, with benchmarking enabled (Debian's prebuilt
// main lacks it). Benchmark binaries define CATCH_CONFIG_ENABLE_BENCHMARKING in every file.
#define CATCH_CONFIG_ENABLE_BENCHMARKING
#define CATCH_CONFIG_RUNNER
#include <catch2/catch.hpp>

int main(int argc, char* argv[]) { return Catch::Session().run(argc, argv); }
