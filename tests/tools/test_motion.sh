#!/usr/bin/env bash
# The robot's motion on the command line, as a user runs it, on the bundled 2D task: `cfid
# simulate --motion-out` writes a motion file beside the demonstration, `cfid identify
# --motion` takes it and writes a plan that `cfid plan check` passes, `cfid eval --motion`
# reads demo_XXX.motion.csv beside each demo; a missing or broken motion file is exit 2
# with the file (and the line), and no plan is left behind.
set -euo pipefail
BIN=${CFID_BIN:-build/bin}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

"$BIN/cfid" model build config/tasks/rect_corner_2d.yaml -o "$tmp/rect.cfm" >/dev/null 2>&1 || fail "model build"
mkdir -p "$tmp/demos"
"$BIN/cfid" simulate --model "$tmp/rect.cfm" --random 2 --seed 7 --out "$tmp/demos/demo.csv" \
  --motion-out "$tmp/demos/demo.motion.csv" >/dev/null || fail "simulate --motion-out"
for i in 000 001; do
  [ -f "$tmp/demos/demo_$i.motion.csv" ] || fail "no motion file for demo_$i"
  a=$(grep -vc '^#\|^t,' "$tmp/demos/demo_$i.csv"); b=$(grep -vc '^t,' "$tmp/demos/demo_$i.motion.csv")
  [ "$a" = "$b" ] || fail "demo_$i: $a wrench samples, $b poses"
done
head -1 "$tmp/demos/demo_000.motion.csv" | grep -qx 't,px,py,pz,qw,qx,qy,qz' || fail "motion header"

# identify with the motion: a plan that checks, a score; and the beliefs differ from the
# wrench alone's (the motion is read).
"$BIN/cfid" identify --model "$tmp/rect.cfm" --demo "$tmp/demos/demo_000.csv" \
  --motion "$tmp/demos/demo_000.motion.csv" --labels "$tmp/demos/demo_000.labels.csv" \
  --config config/estimator.yaml --plan "$tmp/plan.yaml" --beliefs "$tmp/b_motion.csv" \
  >"$tmp/out.txt" 2>"$tmp/err.txt" || { cat "$tmp/err.txt"; fail "identify --motion"; }
"$BIN/cfid" plan check "$tmp/plan.yaml" --model "$tmp/rect.cfm" >/dev/null || fail "plan check"
grep -q 'frame accuracy' "$tmp/out.txt" || fail "no score"
"$BIN/cfid" identify --model "$tmp/rect.cfm" --demo "$tmp/demos/demo_000.csv" \
  --config config/estimator.yaml --plan "$tmp/plan_ft.yaml" --beliefs "$tmp/b_ft.csv" >/dev/null 2>&1 ||
  fail "identify without motion"
cmp -s "$tmp/b_motion.csv" "$tmp/b_ft.csv" && fail "the motion changed no belief"

# eval --motion over the folder.
"$BIN/cfid" eval --model "$tmp/rect.cfm" --demos "$tmp/demos" --motion --decoders viterbi \
  --config config/estimator.yaml >"$tmp/eval.txt" 2>&1 || { cat "$tmp/eval.txt"; fail "eval --motion"; }
grep -q '^viterbi' "$tmp/eval.txt" || fail "eval printed no score"

# A demonstration without its motion file: exit 2, naming it.
rm "$tmp/demos/demo_001.motion.csv"
set +e
"$BIN/cfid" eval --model "$tmp/rect.cfm" --demos "$tmp/demos" --motion >/dev/null 2>"$tmp/err.txt"
rc=$?
set -e
[ "$rc" = 2 ] || fail "eval --motion without a motion file exited $rc"
grep -q 'demo_001.motion.csv' "$tmp/err.txt" || fail "the missing motion file is not named: $(cat "$tmp/err.txt")"

# A broken motion file (a quaternion that is not one on line 3): exit 2 with the line, no plan.
awk 'NR == 3 { print "0.001,0,0,0,2,0,0,0"; next } { print }' "$tmp/demos/demo_000.motion.csv" > "$tmp/bad.motion.csv"
set +e
"$BIN/cfid" identify --model "$tmp/rect.cfm" --demo "$tmp/demos/demo_000.csv" --motion "$tmp/bad.motion.csv" \
  --plan "$tmp/bad_plan.yaml" >/dev/null 2>"$tmp/err.txt"
rc=$?
set -e
[ "$rc" = 2 ] || fail "a broken motion file exited $rc"
grep -q 'bad.motion.csv:3' "$tmp/err.txt" || fail "the broken line is not named: $(cat "$tmp/err.txt")"
[ ! -e "$tmp/bad_plan.yaml" ] || fail "a plan was written from a broken motion file"
echo "motion on the command line: ok"
