#!/usr/bin/env bash
# The follow_plan example (examples/follow_plan) on the bundled 2D demonstration: the
# demonstration identified offline into a plan (`cfid identify --plan`), then followed through
# the same demonstration's wrenches by the plan's guards. Checks: it reaches every step, in
# order, each during (or just before: the guard holds as the contact builds up) the plan's
# own time span of that step; and a demonstration cut before its last step does not reach it.
set -euo pipefail
src=${CFID_SOURCE_DIR:?set by CTest}
bin=${CFID_BIN:?set by CTest}
example=${CFID_BUILD_DIR:?set by CTest}/examples/follow_plan/follow_plan
tmp=$(mktemp -d /tmp/cfid_follow_plan_XXXXXX)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
cd "$src"
demo=config/demos/rect_corner_2d.csv
"$bin/cfid" model build config/tasks/rect_corner_2d.yaml -o "$tmp/m.cfm" --quiet > /dev/null
"$bin/cfid" identify --model "$tmp/m.cfm" --demo "$demo" --config config/estimator.yaml --plan "$tmp/plan.yaml" \
  > "$tmp/identify.txt" 2>&1 || fail "cfid identify: $(tail -3 "$tmp/identify.txt")"
"$example" "$tmp/plan.yaml" "$tmp/m.cfm" "$demo" > "$tmp/out.txt" || fail "follow_plan exit $?: $(cat "$tmp/out.txt")"
cat "$tmp/out.txt"
# "cf t_start t_end" per plan step, then compare with the example's "t=T step I CF margin M".
awk '/^  - cf:/ { sub(/^  - cf: /, ""); gsub(/"/, ""); cf = $0 } /^    t_start:/ { s = $2 }
     /^    t_end:/ { print cf "|" s "|" $2 }' "$tmp/plan.yaml" > "$tmp/steps.txt"
n=$(wc -l < "$tmp/steps.txt")
[ "$(grep -c '^t=' "$tmp/out.txt")" = "$n" ] || fail "follow_plan reached $(grep -c '^t=' "$tmp/out.txt") steps, the plan has $n"
i=0
while IFS='|' read -r cf t_start t_end; do
  line=$(grep '^t=' "$tmp/out.txt" | sed -n "$((i + 1))p")
  t=$(echo "$line" | sed 's/^t=\([0-9.]*\) .*/\1/')
  [[ "$line" == *" step $i $cf margin "* ]] || fail "line $((i + 1)) '$line': expected step $i $cf"
  awk -v t="$t" -v a="$t_start" -v b="$t_end" 'BEGIN { exit !(t >= a - 0.3 && t <= b) }' ||
    fail "step $i ($cf) reached at t=$t, the plan has it in [$t_start, $t_end]"
  i=$((i + 1))
done < "$tmp/steps.txt"
grep -q "^reached step $((n - 1)) of $n$" "$tmp/out.txt" || fail "no 'reached step $((n - 1)) of $n'"
# Cut before the last step starts: the example does not reach it and says so (exit 1).
last_start=$(tail -1 "$tmp/steps.txt" | cut -d'|' -f2)
awk -F, -v t="$last_start" '/^#/ || /^t,/ || $1 < t - 0.3' "$demo" > "$tmp/cut.csv"
rc=0
"$example" "$tmp/plan.yaml" "$tmp/m.cfm" "$tmp/cut.csv" > "$tmp/cut.txt" || rc=$?
[ "$rc" = 1 ] || fail "the cut demonstration: exit $rc, expected 1 ($(cat "$tmp/cut.txt"))"
grep -q "^reached step $((n - 2)) of $n$" "$tmp/cut.txt" || fail "the cut demonstration: $(tail -1 "$tmp/cut.txt")"
# Bad input: a clear error, exit 1 (the example's only error path), no crash.
rc=0
"$example" "$tmp/plan.yaml" "$tmp/m.cfm" /nonexistent.csv > /dev/null 2> "$tmp/err.txt" || rc=$?
[ "$rc" = 1 ] && grep -q 'nonexistent.csv' "$tmp/err.txt" || fail "a missing CSV: exit $rc, '$(cat "$tmp/err.txt")'"
echo "ok: follow_plan reached the plan's $n steps in order, each inside its step's time span"
