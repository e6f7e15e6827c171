#!/usr/bin/env bash
# Builds the libFuzzer harnesses (clang, CFID_FUZZ=ON) into their own build directory and runs
# each on its seed corpus for SECONDS, printing per harness: executions, coverage (edges: cov:
# of libFuzzer's last stats line), new corpus entries and crashes. New inputs and crash files
# go to a scratch folder (the repo's corpus is only read); exits 1 when a harness crashed.
#   tests/fuzz/run.sh SECONDS [HARNESS...]       all harnesses when none are named
# Environment: CFID_FUZZ_BUILD (build dir, default build-fuzz), CFID_FUZZ_SCRATCH (default a
# new folder under /tmp, kept when something crashed), CFID_FUZZ_JOBS (default 2),
# CFID_FUZZ_OPT (compiler optimisation, default "-O1 -g"; read when the build dir is made).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/../.."
seconds=${1:?usage: tests/fuzz/run.sh SECONDS [HARNESS...]}
shift
build=${CFID_FUZZ_BUILD:-build-fuzz}
jobs=${CFID_FUZZ_JOBS:-2}

start=$(date +%s)
if [ ! -f "$build/build.ninja" ]; then
  CC=clang CXX=clang++ cmake -S . -B "$build" -G Ninja -DCFID_FUZZ=ON -DCMAKE_BUILD_TYPE=Debug \
    -DCMAKE_C_FLAGS_DEBUG="${CFID_FUZZ_OPT:--O1 -g}" -DCMAKE_CXX_FLAGS_DEBUG="${CFID_FUZZ_OPT:--O1 -g}" >/dev/null
fi
cmake --build "$build" -j "$jobs" --target cfid_fuzz_all >/dev/null
echo "fuzz: built the harnesses in $(( $(date +%s) - start )) s ($build/fuzz/)"

harnesses=("$@")
if [ ${#harnesses[@]} -eq 0 ]; then
  for d in tests/fuzz/corpus/*/; do harnesses+=("$(basename "$d")"); done
fi
scratch=${CFID_FUZZ_SCRATCH:-$(mktemp -d /tmp/cfid_fuzz_XXXXXX)}
mkdir -p "$scratch"
printf '%-18s %12s %8s %8s %8s %s\n' harness execs edges corpus crashes seconds
failed=0
for h in "${harnesses[@]}"; do
  bin="$build/fuzz/$h"
  [ -x "$bin" ] || { echo "fuzz: no harness $bin"; failed=1; continue; }
  mkdir -p "$scratch/$h/corpus" "$scratch/$h/crashes"
  log="$scratch/$h/log"
  t0=$(date +%s)
  rc=0
  "$bin" -max_total_time="$seconds" -timeout=20 -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="$scratch/$h/crashes/" "$scratch/$h/corpus" "tests/fuzz/corpus/$h" \
    >"$log" 2>&1 || rc=$?
  t1=$(date +%s)
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || true)
  edges=$(grep -o 'cov: [0-9]*' "$log" | tail -1 | grep -o '[0-9]*' || true)
  crashes=$(find "$scratch/$h/crashes" -type f | wc -l)
  entries=$(find "$scratch/$h/corpus" -type f | wc -l)
  printf '%-18s %12s %8s %8s %8s %s\n' "$h" "${execs:-?}" "${edges:-?}" "$entries" "$crashes" $((t1 - t0))
  if [ "$rc" != 0 ] || [ "$crashes" != 0 ]; then
    failed=1
    echo "fuzz: $h failed (exit $rc); its log: $log"
    grep -m1 -A12 'ERROR\|fuzz property\|deadly signal\|runtime error' "$log" | sed 's/^/  /' || tail -20 "$log"
  fi
done
if [ $failed = 0 ] && [ -z "${CFID_FUZZ_SCRATCH:-}" ]; then rm -rf "$scratch"; fi
exit $failed
