#!/usr/bin/env bash
# The whole chain as real processes over LCM (udpm, ttl 0, a port of its own) on the 3D task
# block_corner_3d, through scripts/run_chain.sh and its default 3D sequence: simulated
# sensor -> cfid-ft-driver -> cfid-estimator -> cfid-exporter, recorded with lcm-logger.
# Fails when:
# - no plan was written, it has no steps, or `cfid plan check` does not accept it;
# - the plan names another model than the one the chain was run with;
# - `cfid export` of the recorded log (the exporter offline) gives another CF sequence than
#   the live exporter.
# - the first CF demonstrated is not among the first two identified (simulator truth).
# Prints the demonstrated sequence beside the identified one with their edit distance; a
# mismatch there is reported, not failed (identification of the 3D task from wrenches alone
# is far from exact: about 0.6 frame accuracy, docs/results.md).
set -euo pipefail
src=${CFID_SOURCE_DIR:?}
bin=${CFID_BIN:?}
. "$src/tests/chain/sequences.sh"
task=config/tasks/block_corner_3d.yaml
name=block_corner_3d
out=$(mktemp -d /tmp/cfid_chain3d_XXXXXX)
# CFID_KEEP=1 keeps the folder (model, demo, logs, plans) for a look after a failure.
trap '[ "${CFID_KEEP:-0}" = 1 ] && echo "kept $out" || rm -rf "$out"' EXIT
export CFID_LCM_URL="udpm://239.255.76.67:7688?ttl=0"
started=$(date +%s)

# The binaries under test (CFID_BIN) and the model from the build's cache, which the
# filter's bundled-model test fills first (CTest fixture model_block_corner_3d).
export CFID_BIN="$bin"
export CFID_MODEL_CACHE=${CFID_MODEL_CACHE:-${CFID_BUILD_DIR:?}/cache}
if ! "$src/scripts/run_chain.sh" "$task" --out "$out/run" --quiet > "$out/chain.txt"; then
  cat "$out/chain.txt"
  for f in "$out"/run/*.err; do [ -s "$f" ] && { echo "--- $(basename "$f"):"; tail -5 "$f"; }; done
  echo "FAIL: run_chain.sh failed"; exit 1
fi
cat "$out/chain.txt"
run=$out/run
# What the machine's load did to the stream (a loaded machine drops sensor polls and UDP
# datagrams): for the record when the identification below differs.
sed -n 's/^cfid-ft-driver: \(end of .*\)/driver:    \1/p' "$run/driver.err" | tail -n 1
sed -n 's/^cfid-estimator: stopped: /estimator: /p' "$run/estimator.out" | tail -n 1

grep -q '^plan check: .*: ok' "$out/chain.txt" || { echo "FAIL: the live plan does not check"; exit 1; }
# Independently of run_chain's summary: the plan checks against the model.
"$bin/cfid" plan check "$run/plan.yaml" --model "$run/$name.cfm" > "$out/check.txt" ||
  { cat "$out/check.txt"; echo "FAIL: cfid plan check refuses the live plan"; exit 1; }
steps() { sed -n 's/^  - cf: "\(.*\)"$/\1/p' "$1"; }
live=$(steps "$run/plan.yaml")
[ -n "$live" ] || { echo "FAIL: the live plan has no steps"; exit 1; }

model_hash=$(sed -n 's/^ *"model_hash": "\([0-9a-f]*\)".*/\1/p' "$run/demo.truth.json")
plan_hash=$(sed -n 's/^model: "\{0,1\}\([0-9a-f]*\)"\{0,1\}$/\1/p' "$run/plan.yaml")
[ -n "$model_hash" ] && [ "$plan_hash" = "$model_hash" ] ||
  { echo "FAIL: the plan's model '$plan_hash' is not the chain's model '$model_hash'"; exit 1; }

# The offline exporter on the log, with the live exporter's --end-after (run_chain.sh: 0.5 s),
# must write the same plans: all of them, in order (a no-contact gap of the estimate longer
# than end-after splits a demonstration; run_chain.sh keeps the last plan as plan.yaml).
end_after=$(sed -n 's/.*cfid-exporter.*--end-after \([0-9.]*\).*/\1/p' "$src/scripts/run_chain.sh" | head -1)
end_after=${end_after:-1.0}
"$bin/cfid" export "$run/run.lcmlog" --model "$run/$name.cfm" --out-dir "$out/offline" \
  --end-after "$end_after" > "$out/export.txt"
all_steps() { while read -r plan; do steps "$plan"; echo "-- end of plan"; done; }
live_all=$(sed -n 's/^plan: //p' "$run/exporter.out" | all_steps)
offline_all=$(sed -n 's/^plan: //p' "$out/export.txt" | all_steps)
[ -n "$offline_all" ] || { cat "$out/export.txt"; echo "FAIL: cfid export of the log wrote no plan"; exit 1; }
if [ "$live_all" != "$offline_all" ]; then
  echo "FAIL: live and offline (from the log, --end-after $end_after) plans differ"
  diff <(echo "$live_all") <(echo "$offline_all") || true; exit 1
fi
n_plans=$(echo "$live_all" | grep -c '^-- end of plan')
[ "$n_plans" = 1 ] || echo "note: the live exporter split the demonstration into $n_plans plans; plan.yaml is the last"

# Demonstrated (simulator truth) against identified (live plan): printed, not failed.
demonstrated=$(truth_sequence "$run/demo.truth.json")
[ -n "$demonstrated" ] || { echo "FAIL: no demonstrated sequence in demo.truth.json"; exit 1; }
distance=$(edit_distance "$demonstrated" "$live")
echo "demonstrated ($(echo "$demonstrated" | wc -l) steps): $(echo "$demonstrated" | paste -sd';' -)"
echo "identified   ($(echo "$live" | wc -l) steps): $(echo "$live" | paste -sd';' -)"
# Against the truth, what the 3D filter does reliably: the first contact is identified, as the
# plan's first step or right after a brief opening step. At the touch the wrench is small and
# wide multi-contact cones fit it as well as the true vertex; on a loaded machine (CI) one of
# them once led long enough to open the plan (docs/design.md, "An onset prior").
first_demonstrated=$(sed -n 1p <<< "$demonstrated")
first_identified=$(sed -n 1p <<< "$live")
opening=$(sed -n 1,2p <<< "$live")
grep -qxF -- "$first_demonstrated" <<< "$opening" ||
  { echo "FAIL: the first CF demonstrated, '$first_demonstrated', is not among the first two identified:" \
      "$(paste -sd';' - <<< "$opening")"; exit 1; }
[ "$first_identified" = "$first_demonstrated" ] ||
  echo "note: the plan opens with '$first_identified' before the first CF demonstrated"
# The sequence itself: the 3D filter is far from exact (edit distance 3.9 on average over 50
# simulated walks, docs/results.md), but a plan further from the truth than the number of
# demonstrated steps plus 2 is a failure (CFID_CHAIN_3D_MAX_EDIT overrides the bound).
n_demonstrated=$(echo "$demonstrated" | wc -l)
max_distance=${CFID_CHAIN_3D_MAX_EDIT:-$((n_demonstrated + 2))}
if [ "$distance" = 0 ]; then
  echo "sequence: identified exactly"
elif [ "$distance" -le "$max_distance" ]; then
  echo "sequence: differs from the demonstrated one (edit distance $distance, bound $max_distance)"
else
  echo "FAIL: the identified sequence is $distance edits from the demonstrated one (bound $max_distance)"; exit 1
fi
echo "ok: live plan checks, names the chain's model, offline export of the log gives the same" \
  "$n_plans plan(s) ($(echo "$live_all" | grep -vc '^-- end of plan') steps) ($(( $(date +%s) - started )) s)"
