#!/usr/bin/env bash
# The main job: set up and build what it needs (scripts/setup.sh --main: its packages and its
# four programs; scripts/test.sh adds the rest into the same build/), then run the whole chain
# on the bundled 2D task — simulated sensor → cfid-ft-driver → cfid-estimator → cfid-exporter
# over LCM, recorded with lcm-logger — and print the demonstrated and the identified sequences.
#   scripts/demo.sh [TASK]          (default: config/tasks/rect_corner_2d.yaml)
# Outputs go to out/: model, demonstration, LCM log, plan, pictures.
# CFID_LCM_URL overrides the LCM URL (default: a udpm group of its own, ttl 0).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
start=$(date +%s)
scripts/setup.sh --main
echo "demo: set up in $(( $(date +%s) - start )) s; running the chain (scripts/run_chain.sh)"
exec scripts/run_chain.sh "$@"
