#!/usr/bin/env bash
# The whole chain as real processes over LCM (udpm, ttl 0, a port of its own) on the 3D task
# block_corner_3d, through scripts/run_chain.sh and its default 3D sequence: simulated
# sensor -> cfid-ft-driver -> cfid-estimator -> cfid-exporter, recorded with lcm-logger.
# Fails when:
# - no plan was written, it has no steps, or `cfid plan check` does not accept it;
# - the plan names another model than the one the chain was run with;
# - `cfid export` of the recorded log (the exporter offline) gives another CF sequence than
#   the live exporter.
# Prints the demonstrated sequence (from the simulator's truth.json) beside the identified one
# with their edit distance; a mismatch there is reported, not failed (identification of the 3D
# task from wrenches alone is not exact).
set -euo pipefail
src=${CFID_SOURCE_DIR:?}
bin=${CFID_BIN:?}
task=config/tasks/block_corner_3d.yaml
name=block_corner_3d
out=$(mktemp -d /tmp/cfid_chain3d_XXXXXX)
trap 'rm -rf "$out"' EXIT
export CFID_LCM_URL="udpm://239.255.76.67:7688?ttl=0"
started=$(date +%s)

# run_chain.sh takes its binaries from <its repository>/build/bin. To run the binaries of the
# build under test ($CFID_BIN), it runs from a shadow root whose build/bin is $CFID_BIN and
# whose scripts/ and config/ are the repository's.
root=$out/root
mkdir -p "$root/scripts" "$root/build"
ln -s "$src/scripts/run_chain.sh" "$root/scripts/run_chain.sh"
ln -s "$src/config" "$root/config"
ln -s "$bin" "$root/build/bin"

"$root/scripts/run_chain.sh" "$task" --out "$out/run" --quiet > "$out/chain.txt" ||
  { cat "$out/chain.txt"; echo "FAIL: run_chain.sh failed"; exit 1; }
cat "$out/chain.txt"
run=$out/run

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

"$bin/cfid" export "$run/run.lcmlog" --model "$run/$name.cfm" --out-dir "$out/offline" > "$out/export.txt"
offline_plan=$(sed -n 's/^plan: //p' "$out/export.txt" | tail -1)
[ -n "$offline_plan" ] && [ -f "$offline_plan" ] ||
  { cat "$out/export.txt"; echo "FAIL: cfid export of the log wrote no plan"; exit 1; }
offline=$(steps "$offline_plan")
if [ "$live" != "$offline" ]; then
  echo "FAIL: live and offline (from the log) plans differ"; diff <(echo "$live") <(echo "$offline") || true; exit 1
fi

# Demonstrated (simulator truth) against identified (live plan): printed, not failed.
demonstrated=$(awk '/"sequence": \[/ { f = 1; next } f && /\]/ { exit }
                    f { sub(/^ *"/, ""); sub(/",?[ \r]*$/, ""); print }' "$run/demo.truth.json")
[ -n "$demonstrated" ] || { echo "FAIL: no demonstrated sequence in demo.truth.json"; exit 1; }
distance=$(awk 'FNR == 1 { file++ } file == 1 { a[++n] = $0 } file == 2 { b[++m] = $0 }
  END { for (j = 0; j <= m; j++) d[0, j] = j
        for (i = 1; i <= n; i++) { d[i, 0] = i
          for (j = 1; j <= m; j++) { c = d[i-1, j-1] + (a[i] != b[j])
            if (d[i-1, j] + 1 < c) c = d[i-1, j] + 1
            if (d[i, j-1] + 1 < c) c = d[i, j-1] + 1
            d[i, j] = c } }
        print d[n, m] }' <(echo "$demonstrated") <(echo "$live"))
echo "demonstrated ($(echo "$demonstrated" | wc -l) steps): $(echo "$demonstrated" | paste -sd';' -)"
echo "identified   ($(echo "$live" | wc -l) steps): $(echo "$live" | paste -sd';' -)"
if [ "$distance" = 0 ]; then
  echo "sequence: identified exactly"
else
  echo "sequence: differs from the demonstrated one (edit distance $distance; reported, not failed)"
fi
echo "ok: live plan checks, names the chain's model, offline export of the log gives the same" \
  "$(echo "$live" | wc -l) steps ($(( $(date +%s) - started )) s)"
