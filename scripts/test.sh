#!/usr/bin/env bash
# The whole test suite: the same set-up as scripts/setup.sh, then every CTest test.
#   scripts/test.sh [ctest args...]     e.g. scripts/test.sh -L unit
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
CFID_FUZZ_TOOLS=1 scripts/setup.sh
export PATH="$PWD/.venv/bin:$PATH"
cd build
ctest --output-on-failure -j 2 --timeout 600 "$@"
