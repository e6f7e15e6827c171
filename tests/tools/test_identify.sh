#!/usr/bin/env bash
# `cfid identify` and `cfid eval` as a user runs them: a physics demonstration with its task
# (model built on the fly into a private cache) to a plan, beliefs and a picture; then bad
# input gives exit 2 with the place, and leaves no plan behind.
set -euo pipefail
BIN=${CFID_BIN:-build/bin}
# Two physics demonstrations the repository carries (tests/data/physics/README.md).
DATA=${CFID_SOURCE_DIR:-.}/tests/data/physics/rect_corner_2d
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
skipped=""

# 1. A demonstration to a plan, with beliefs and labels.
"$BIN/cfid" identify --task "$DATA/demo_000.task.yaml" --cache-dir "$tmp/cache" \
  --demo "$DATA/demo_000.csv" --labels "$DATA/demo_000.labels.csv" --config config/estimator.yaml \
  --particles 2000 --plan "$tmp/plan.yaml" --beliefs "$tmp/beliefs.csv" >"$tmp/out.txt" 2>"$tmp/err.txt" \
  || { cat "$tmp/err.txt"; fail "identify exited $?"; }
grep -q '^format: cfid-plan/1' "$tmp/plan.yaml" || fail "plan has no format line"
grep -q '^  - cf: ' "$tmp/plan.yaml" || fail "plan has no steps"
grep -q '^method: "viterbi"' "$tmp/plan.yaml" || fail "plan method is not the config's viterbi"
grep -q 'frame accuracy' "$tmp/out.txt" || fail "no score printed with --labels"
samples=$(grep -vc '^#\|^t,' "$DATA/demo_000.csv")
rows=$(grep -vc '^#\|^t,' "$tmp/beliefs.csv")
[ "$samples" = "$rows" ] || fail "beliefs rows $rows != samples $samples"
ls "$tmp/cache"/*.cfm >/dev/null || fail "model not cached"

# 2. The cached model is reused (no build line), every decoder writes a plan.
for d in paper viterbi fixed-lag; do
  "$BIN/cfid" identify --task "$DATA/demo_000.task.yaml" --cache-dir "$tmp/cache" --particles 1000 \
    --demo "$DATA/demo_000.csv" --plan "$tmp/plan_$d.yaml" --decoder "$d" >/dev/null 2>"$tmp/err_$d.txt" \
    || fail "decoder $d"
  grep -q "method: \"$d\"" "$tmp/plan_$d.yaml" || fail "plan of $d names another method"
done
grep -q 'model cache: ' "$tmp/err_paper.txt" || fail "second run did not use the cache"

# 2b. --label-shift: labels 10 s late, shifted back, score as the originals do; a shift that is
# not a number is refused.
awk -F, 'NR == 1 || /^#/ { print; next } { printf "%.4f,%s\n", $1 + 10, $2 }' \
  "$DATA/demo_000.labels.csv" > "$tmp/late.labels.csv"
score() { grep '^frame accuracy' "$1"; }
"$BIN/cfid" identify --task "$DATA/demo_000.task.yaml" --cache-dir "$tmp/cache" --particles 2000 \
  --config config/estimator.yaml --demo "$DATA/demo_000.csv" --plan "$tmp/p_late.yaml" \
  --labels "$tmp/late.labels.csv" --label-shift -10 > "$tmp/late.txt" 2>/dev/null || fail "--label-shift -10"
[ "$(score "$tmp/late.txt")" = "$(score "$tmp/out.txt")" ] ||
  fail "shifted labels score '$(score "$tmp/late.txt")', the originals '$(score "$tmp/out.txt")'"
"$BIN/cfid" identify --task "$DATA/demo_000.task.yaml" --cache-dir "$tmp/cache" --particles 2000 \
  --config config/estimator.yaml --demo "$DATA/demo_000.csv" --plan "$tmp/p_late0.yaml" \
  --labels "$tmp/late.labels.csv" > "$tmp/late0.txt" 2>/dev/null || fail "late labels unshifted"
[ "$(score "$tmp/late0.txt")" != "$(score "$tmp/out.txt")" ] || fail "unshifted late labels score the same"
set +e
"$BIN/cfid" identify --task "$DATA/demo_000.task.yaml" --cache-dir "$tmp/cache" --demo "$DATA/demo_000.csv" \
  --plan "$tmp/p_nan.yaml" --labels "$tmp/late.labels.csv" --label-shift nan 2>"$tmp/nan_err.txt"
rc=$?
set -e
[ $rc = 2 ] || fail "--label-shift nan: exit $rc, expected 2"
grep -q 'label-shift' "$tmp/nan_err.txt" || fail "--label-shift nan message: $(cat "$tmp/nan_err.txt")"

# 3. Bad input: exit 2, the place named, no plan written.
head -50 "$DATA/demo_000.csv" > "$tmp/bad.csv"
echo "0.9999,1,nan,0,0,0,0" >> "$tmp/bad.csv"
set +e
"$BIN/cfid" identify --task "$DATA/demo_000.task.yaml" --cache-dir "$tmp/cache" --demo "$tmp/bad.csv" \
  --plan "$tmp/bad_plan.yaml" 2>"$tmp/bad_err.txt"
rc=$?
set -e
[ $rc = 2 ] || fail "bad CSV exit $rc, expected 2"
grep -q 'bad.csv:' "$tmp/bad_err.txt" || fail "bad CSV message does not name the file: $(cat "$tmp/bad_err.txt")"
[ ! -e "$tmp/bad_plan.yaml" ] || fail "a plan was written for bad input"
printf 'filter:\n  particles: 100\n  partcles: 3\n' > "$tmp/bad.yaml"
set +e
"$BIN/cfid" identify --task "$DATA/demo_000.task.yaml" --cache-dir "$tmp/cache" --demo "$DATA/demo_000.csv" \
  --plan "$tmp/bad_plan.yaml" --config "$tmp/bad.yaml" 2>"$tmp/bad_err.txt"
rc=$?
set -e
[ $rc = 2 ] || fail "bad config exit $rc, expected 2"
grep -q 'bad.yaml:3:3' "$tmp/bad_err.txt" || fail "bad config message: $(cat "$tmp/bad_err.txt")"
set +e
"$BIN/cfid" identify --demo "$DATA/demo_000.csv" --plan "$tmp/p.yaml" 2>/dev/null; rc=$?
set -e
[ $rc = 2 ] || fail "no model: exit $rc, expected 2"

# 4. The picture, when matplotlib is there.
PY="${CFID_SOURCE_DIR:-.}/.venv/bin/python"
if [ -x "$PY" ] && "$PY" -c 'import matplotlib' 2>/dev/null; then
  "$BIN/cfid" identify --task "$DATA/demo_000.task.yaml" --cache-dir "$tmp/cache" --particles 1000 \
    --demo "$DATA/demo_000.csv" --labels "$DATA/demo_000.labels.csv" --plan "$tmp/p.yaml" \
    --plot "$tmp/plot.png" >/dev/null 2>&1 || fail "--plot"
  [ "$(head -c 4 "$tmp/plot.png" | od -An -c | tr -d ' ')" = "211PNG" ] || fail "plot is not a PNG"
else
  # scripts/setup.sh installs matplotlib into .venv: in CI (CI set) its absence is a failure;
  # elsewhere the test says SKIPPED (77) rather than pass with --plot unchecked.
  if [ -n "${CI:-}" ]; then fail "matplotlib missing in CI (scripts/setup.sh installs it into .venv)"; fi
  skipped="matplotlib missing, --plot not checked"
fi

# 5. eval over a folder of two demonstrations with their own tasks.
mkdir "$tmp/demos"
for n in 000 001; do cp "$DATA/demo_$n".* "$tmp/demos/"; done
"$BIN/cfid" eval --task-per-demo --demos "$tmp/demos" --cache-dir "$tmp/cache" --particles 1000 \
  --decoders viterbi,paper >"$tmp/eval.txt" 2>/dev/null || fail "eval"
grep -q '^2 demonstrations' "$tmp/eval.txt" || fail "eval did not count 2 demos"
grep -q '^viterbi ' "$tmp/eval.txt" && grep -q '^paper ' "$tmp/eval.txt" || fail "eval rows missing"
# 6. --estimate-grip: a simulated demonstration through single-contact CFs, its torques
# reported with the grip 6 mm off along x; identify prints the offset it finds.
"$BIN/cfid" model build config/tasks/rect_corner_2d.yaml -o "$tmp/rect.cfm" >/dev/null 2>&1 ||
  fail "model build"
printf 'grip_offset: [0.006, 0.0, 0.0]\n' > "$tmp/grip.yaml"
"$BIN/cfid" simulate --model "$tmp/rect.cfm" --params "$tmp/grip.yaml" --seed 3 \
  --sequence "B.v0/A.e2;B.e0/A.e2;B.v1/A.e2" --out "$tmp/grip.csv" >/dev/null || fail "simulate"
sed 's/grip_sigma_position: 0.0 /grip_sigma_position: 0.005 /' config/estimator.yaml > "$tmp/est.yaml"
grep -q 'grip_sigma_position: 0.005' "$tmp/est.yaml" || fail "prior not set in the config copy"
"$BIN/cfid" identify --model "$tmp/rect.cfm" --config "$tmp/est.yaml" --estimate-grip \
  --demo "$tmp/grip.csv" --plan "$tmp/grip_plan.yaml" >"$tmp/grip.txt" 2>/dev/null || fail "--estimate-grip"
x=$(sed -n 's/^grip offset: x \([-+0-9.]*\) y \([-+0-9.]*\) mm.*/\1/p' "$tmp/grip.txt")
[ -n "$x" ] || fail "no grip offset printed: $(cat "$tmp/grip.txt")"
awk -v x="$x" 'BEGIN { exit !(x > 5.0 && x < 7.0) }' || fail "grip offset x $x mm, expected about 6"
grep -q '^  - cf: ' "$tmp/grip_plan.yaml" || fail "--estimate-grip wrote no plan steps"
# Without a prior (the shipped grip_sigma_position 0) it is refused, naming the key.
set +e
"$BIN/cfid" identify --model "$tmp/rect.cfm" --config config/estimator.yaml --estimate-grip \
  --demo "$tmp/grip.csv" --plan "$tmp/grip_plan0.yaml" >/dev/null 2>"$tmp/grip0_err.txt"
rc=$?
set -e
[ $rc = 2 ] || fail "--estimate-grip without a prior: exit $rc, expected 2"
grep -q 'grip_sigma_position' "$tmp/grip0_err.txt" || fail "no prior: $(cat "$tmp/grip0_err.txt")"
[ ! -e "$tmp/grip_plan0.yaml" ] || fail "a refused --estimate-grip wrote a plan"
# eval takes it too, and says per demonstration what it found.
mkdir "$tmp/gripdemos"
cp "$tmp/grip.csv" "$tmp/gripdemos/demo_000.csv"
cp "$tmp/grip.labels.csv" "$tmp/gripdemos/demo_000.labels.csv"
"$BIN/cfid" eval --model "$tmp/rect.cfm" --config "$tmp/est.yaml" --estimate-grip --verbose \
  --decoders viterbi --demos "$tmp/gripdemos" >"$tmp/grip_eval.txt" 2>/dev/null || fail "eval --estimate-grip"
grep -q 'demo_000 *grip offset +0.00[5-7]' "$tmp/grip_eval.txt" ||
  fail "eval --estimate-grip: $(cat "$tmp/grip_eval.txt")"
# The rest ran; a part that could not is reported as a skip (77), by what was missing.
if [ -n "$skipped" ]; then echo "SKIPPED: tools_test_identify: $skipped"; exit 77; fi
echo "ok"
