#!/usr/bin/env bash
# Identification accuracy with the shipped config/estimator.yaml, in small sets (the full,
# cross-validated figures: benchmarks/eval_dev.sh, docs/results.md).
#   test_accuracy.sh physics: the larger physics sets, which are not in the repository
#     ($CFID_SHARED_DIR/data; CTest tools_test_accuracy_physics). A set that is absent is
#     named and the script exits 77 (CTest: skipped) after the sets that are there:
#     1. physics-dev rect_corner_2d (the untouched set, 10 demos): exact sequences at least
#        CFID_MIN_DEV (default 9);
#     2. every 8th demo of physics-dev-2 rect_corner_2d (10 demos): at least CFID_MIN_DEV2
#        (default 7; the cross-validated rate is 0.85).
#   test_accuracy.sh step: the step task (config/tasks/step_2d.yaml; CTest
#     tools_test_accuracy_step), 10 simulated demos over the step: mean frame accuracy at
#     least CFID_MIN_STEP_FRAMES (default 0.45; the floors on either side of the step have one
#     cone in B's frame, and forces alone mistake one for the other: exact sequences are rare,
#     docs/results.md).
set -euo pipefail
BIN=${CFID_BIN:-build/bin}
SHARED=${CFID_SHARED_DIR:-../shared}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
# exact RESULTS.csv: the number of exact viterbi sequences in a `cfid eval --results` file.
exact() { awk -F, 'NR > 1 && $2 == "viterbi" && $4 == 1 { n++ } END { print n + 0 }' "$1"; }
skipped=()
part=${1:-}
case "$part" in
  physics|step) ;;
  *) echo "usage: test_accuracy.sh physics|step" >&2; exit 2 ;;
esac

# check_set ID LABEL DIR MIN: the shipped config over the 10 demos of DIR, at least MIN exact.
check_set() {
  "$BIN/cfid" eval --task-per-demo --demos "$3" --config config/estimator.yaml --decoders viterbi \
    --cache-dir "$tmp/cache" --jobs 2 --results "$tmp/$1.csv" > "$tmp/$1.txt" 2>&1 ||
    { cat "$tmp/$1.txt"; fail "cfid eval on $3"; }
  local n
  n=$(exact "$tmp/$1.csv")
  echo "$2: $n/10 exact"
  [ "$n" -ge "$4" ] || { cat "$tmp/$1.txt"; fail "$2: $n/10 exact < $4"; }
}

physics_sets() {
  dev=$SHARED/data/physics-dev/rect_corner_2d
  if [ -d "$dev" ]; then
    check_set dev "physics-dev rect_corner_2d" "$dev" "${CFID_MIN_DEV:-9}"
  else
    skipped+=("physics-dev (no $dev)")
  fi

  dev2=$SHARED/data/physics-dev-2/rect_corner_2d
  if [ -d "$dev2" ]; then
    mkdir -p "$tmp/dev2"
    for i in 000 008 016 024 032 040 048 056 064 072; do
      for f in "$(cd "$dev2" && pwd)/demo_$i".*; do ln -s "$f" "$tmp/dev2/"; done
    done
    check_set dev2 "physics-dev-2 rect_corner_2d, every 8th demo" "$tmp/dev2" "${CFID_MIN_DEV2:-7}"
  else
    skipped+=("physics-dev-2 (no $dev2)")
  fi
  if [ ${#skipped[@]} -gt 0 ]; then
    printf 'SKIPPED: tools_test_accuracy_physics: %s\n' "${skipped[@]}"
    exit 77
  fi
  echo "PASS"
}

step_task() {
  # The step task: demonstrations that push B up the riser and over the step's corner.
  "$BIN/cfid" model build config/tasks/step_2d.yaml -o "$tmp/step.cfm" --quiet > /dev/null ||
    fail "model build config/tasks/step_2d.yaml"
  mkdir -p "$tmp/step"
  seqs=("B.e0/A.e5;B.e0/A.e5 + B.e1/A.e4;B.v0/A.e5 + B.v1/A.e4;B.v0/A.e5;B.e0/A.v4 + B.v0/A.e5;B.e0/A.v4;B.e0/A.e3"
        "B.e0/A.e5;B.v0/A.e5;B.e0/A.v4 + B.v0/A.e5;B.e0/A.v4;B.e0/A.e3")
  i=0
  for seq in "${seqs[@]}"; do
    for k in 1 2 3 4 5; do
      "$BIN/cfid" simulate --model "$tmp/step.cfm" --sequence "$seq" --seed $((200 + i)) \
        --out "$tmp/step/demo_$(printf %03d $i).csv" > /dev/null || fail "simulate step demo $i"
      i=$((i + 1))
    done
  done
  "$BIN/cfid" eval --model "$tmp/step.cfm" --demos "$tmp/step" --config config/estimator.yaml \
    --decoders viterbi --jobs 2 --results "$tmp/step.csv" > "$tmp/step.txt" 2>&1 ||
    { cat "$tmp/step.txt"; fail "cfid eval on the step demos"; }
  n=$(exact "$tmp/step.csv")
  frames=$(awk -F, 'NR > 1 && $2 == "viterbi" { s += $3; k++ } END { printf "%.3f", k ? s / k : 0 }' "$tmp/step.csv")
  echo "step_2d, 10 simulated demos: $n/10 exact, mean frame accuracy $frames"
  awk -v f="$frames" -v m="${CFID_MIN_STEP_FRAMES:-0.45}" 'BEGIN { exit !(f >= m) }' ||
    { cat "$tmp/step.txt"; fail "step_2d: mean frame accuracy $frames < ${CFID_MIN_STEP_FRAMES:-0.45}"; }
  echo "PASS"
}

if [ "$part" = physics ]; then physics_sets; else step_task; fi
