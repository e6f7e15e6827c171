#!/usr/bin/env bash
# Runs every libFuzzer harness (tests/fuzz/) MINUTES on its corpus, after building them with
# clang in build-fuzz/; prints per harness executions, edges (cov:), corpus growth and crashes.
#   benchmarks/fuzz.sh MINUTES [HARNESS...]
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
minutes=${1:?usage: benchmarks/fuzz.sh MINUTES [HARNESS...]}
shift
exec tests/fuzz/run.sh "$(awk -v m="$minutes" 'BEGIN { printf "%d", m * 60 }')" "$@"
