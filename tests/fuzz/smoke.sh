#!/usr/bin/env bash
# CI smoke of the libFuzzer harnesses (CTest: fuzz_smoke): builds them with clang at -O0 (less
# than half the compile time of -O1; a smoke needs coverage, not speed) into build-fuzz-smoke/
# and runs each for CFID_FUZZ_SMOKE_SECONDS (default 8) on its corpus. Without clang and its runtimes
# (scripts/setup.sh installs them for the tests) it fails in CI (CI set) and is skipped
# (exit 77, which CTest reports as skipped) elsewhere. CFID_FUZZ_CXX names the compiler probed
# (default clang++; a missing name shows the skip).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/../.."
probe=$(mktemp -d /tmp/cfid_fuzz_probe_XXXXXX)
trap 'rm -rf "$probe"' EXIT
cxx=${CFID_FUZZ_CXX:-clang++}
if ! command -v "$cxx" >/dev/null ||
   ! echo 'extern "C" int LLVMFuzzerTestOneInput(const unsigned char*, unsigned long) { return 0; }' |
     "$cxx" -x c++ -fsanitize=fuzzer,address,undefined - -o "$probe/probe" 2>/dev/null; then
  if [ -n "${CI:-}" ]; then
    echo "fuzz smoke: FAILED: clang++ with libFuzzer (Debian: clang, libclang-rt-dev) is missing"
    exit 1
  fi
  echo "fuzz smoke: SKIPPED: clang++ with libFuzzer (Debian: clang, libclang-rt-dev) is missing"
  exit 77
fi
rm -rf "$probe"  # exec below replaces this shell, and its EXIT trap with it
export CFID_FUZZ_BUILD=${CFID_FUZZ_BUILD:-build-fuzz-smoke} CFID_FUZZ_OPT=${CFID_FUZZ_OPT:--O0}
exec tests/fuzz/run.sh "${CFID_FUZZ_SMOKE_SECONDS:-8}"
