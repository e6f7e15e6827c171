#!/usr/bin/env bash
# The whole test suite: the full set-up (scripts/setup.sh: every package, everything built,
# reusing what scripts/demo.sh built), then every CTest test.
#   scripts/test.sh [ctest args...]     e.g. scripts/test.sh -L unit
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
CFID_FUZZ_TOOLS=1 scripts/setup.sh
export PATH="$PWD/.venv/bin:$PATH"
cd build
echo "test: running the tests (CTest, 2 at a time)"
ctest --output-on-failure -j 2 --timeout 600 "$@"
