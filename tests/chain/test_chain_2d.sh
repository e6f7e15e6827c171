#!/usr/bin/env bash
# The whole chain as real processes over LCM (udpm, ttl 0, a port of its own) on the 2D task:
# simulated sensor -> cfid-ft-driver -> cfid-estimator -> cfid-exporter, recorded with
# lcm-logger. Checks what holds independently of how well the filter identifies:
# - a plan was written and `cfid plan check` accepts it against the model;
# - `cfid export` of the recorded log (the exporter offline, fed by the log instead of live
#   LCM) gives the same sequence of CFs as the live exporter;
# and against the simulated truth: the identified sequence is within edit distance 1 of the
# demonstrated one (the quick start's seed, 1, is identified exactly; over seeds 1-7, 4 are, and
# the misses drop the goal: docs/results.md).
set -euo pipefail
src=${CFID_SOURCE_DIR:?}
bin=${CFID_BIN:?}
. "$src/tests/chain/sequences.sh"
out=$(mktemp -d /tmp/cfid_chain_XXXXXX)
trap 'rm -rf "$out"' EXIT
export CFID_LCM_URL="udpm://239.255.76.67:7681?ttl=0"
"$src/scripts/run_chain.sh" config/tasks/rect_corner_2d.yaml --out "$out" --quiet > "$out/chain.txt"
cat "$out/chain.txt"
grep -q '^plan check: .*: ok' "$out/chain.txt" || { echo "FAIL: the live plan does not check"; exit 1; }
live=$(sed -n 's/^  - cf: "\(.*\)"$/\1/p' "$out/plan.yaml")
[ -n "$live" ] || { echo "FAIL: the live plan has no steps"; exit 1; }
"$bin/cfid" export "$out/run.lcmlog" --model "$out/rect_corner_2d.cfm" --out-dir "$out/offline" > "$out/export.txt"
offline_plan=$(sed -n 's/^plan: //p' "$out/export.txt" | tail -1)
offline=$(sed -n 's/^  - cf: "\(.*\)"$/\1/p' "$offline_plan")
if [ "$live" != "$offline" ]; then
  echo "FAIL: live and offline (from the log) plans differ"; diff <(echo "$live") <(echo "$offline") || true; exit 1
fi
demonstrated=$(truth_sequence "$out/demo.truth.json")
[ -n "$demonstrated" ] || { echo "FAIL: no demonstrated sequence in demo.truth.json"; exit 1; }
distance=$(edit_distance "$demonstrated" "$live")
echo "demonstrated: $(echo "$demonstrated" | paste -sd';' -)"
echo "identified:   $(echo "$live" | paste -sd';' -)  (edit distance $distance)"
[ "$distance" -le 1 ] || { echo "FAIL: the identified sequence is $distance edits from the demonstrated one"; exit 1; }
echo "ok: live plan checks, offline export of the log gives the same $(echo "$live" | wc -l) steps"
