#!/usr/bin/env bash
# cfid-monitor over real processes (udpm, ttl 0, a port of its own): the bundled 2D
# demonstration is identified offline into a plan (`cfid identify --plan`), then a
# demonstration is replayed as an execution by the simulated sensor (cfid-ft-driver) with
# cfid-estimator running, watched by two monitors: one that uses the estimator's beliefs and
# one with --ignore-beliefs (guards alone). lcm-logger records CF_PROGRESS.
#   test_chain_monitor.sh follow PORT   the execution is the plan's own demonstration, with
#                                       hostile FT_WRENCH and CF_BELIEF messages on the bus:
#                                       both monitors report every step in order, never "left",
#                                       and count what they refused; bad flags are refused
#   test_chain_monitor.sh deviate PORT  the execution is another demonstration, which goes
#                                       B.v0/A.e2 -> B.e0/A.e2 -> B.e0/A.e2 + B.e3/A.e3 where the
#                                       plan goes on to B.v1/A.e2: both monitors report
#                                       "left" at step 1 (B.e0/A.e2), after reaching it; and
#                                       lcm-spy's type database decodes CF_PROGRESS
source "$(dirname "${BASH_SOURCE[0]}")/chain_lib.sh"
scenario=${1:?follow or deviate}
chain_init "chain_monitor_$scenario" "${2:-7731}"
chain_model

"$bin/cfid" identify --model "$model" --demo config/demos/rect_corner_2d.csv --config config/estimator.yaml \
  --plan "$out/plan.yaml" > "$out/identify.txt" 2>&1 || fail "cfid identify: $(tail -3 "$out/identify.txt")"
plan_check "$out/plan.yaml"
mapfile -t steps < <(plan_cfs "$out/plan.yaml")
n=${#steps[@]}
[ "$n" -ge 3 ] || fail "the plan has $n steps: ${steps[*]}"
note "plan: ${steps[*]}"

start_monitor() {
  local tag=$1
  shift
  "$bin/cfid-monitor" --plan "$out/plan.yaml" --model "$model" --lcm-url "$url" "$@" \
    > "$out/$tag.out" 2> "$out/$tag.err" & monitor_pid=$!
  children+=("$monitor_pid")
  wait_for "$out/$tag.err" '^cfid-monitor: plan ' 20 || fail "$tag did not start: $(cat "$out/$tag.err")"
}

# expect_exit CODE REGEX ARGS...: cfid-monitor with ARGS exits CODE saying REGEX on stderr.
expect_exit() {
  local code=$1 regex=$2 rc=0
  shift 2
  "$bin/cfid-monitor" "$@" > "$out/bad.out" 2> "$out/bad.err" || rc=$?
  [ "$rc" = "$code" ] || fail "cfid-monitor $*: exit $rc, expected $code ($(cat "$out/bad.err"))"
  grep -q -E -- "$regex" "$out/bad.err" || fail "cfid-monitor $*: '$(cat "$out/bad.err")' does not say /$regex/"
}

case "$scenario" in
  follow)
    demo=config/demos/rect_corner_2d.csv
    expect_exit 2 '--model M.cfm is required' --plan "$out/plan.yaml"
    expect_exit 2 'leave-after-s -1: must be' --plan "$out/plan.yaml" --model "$model" --leave-after-s -1
    expect_exit 2 'tolerance nan: must be' --plan "$out/plan.yaml" --model "$model" --tolerance nan
    expect_exit 2 'unknown option' --plan "$out/plan.yaml" --model "$model" --bogus 1
    sed 's/^model: .*/model: "0000"/' "$out/plan.yaml" > "$out/foreign.yaml"
    expect_exit 2 'foreign.yaml: plan is for model 0000' --plan "$out/foreign.yaml" --model "$model"
    printf 'format: cfid-plan/1\nsteps: [\n' > "$out/broken.yaml"
    expect_exit 2 'broken.yaml' --plan "$out/broken.yaml" --model "$model"
    ;;
  deviate)
    demo=$out/deviate.csv
    chain_demo "$demo" "B.v0/A.e2;B.e0/A.e2;B.e0/A.e2 + B.e3/A.e3" 3
    [ "${steps[1]}" = "B.e0/A.e2" ] || fail "the plan's step 1 is ${steps[1]}, the test expects B.e0/A.e2"
    ;;
  *) fail "unknown scenario $scenario" ;;
esac

start_logger "$out/run.lcmlog"
start_estimator estimator
start_monitor beliefs
beliefs_pid=$monitor_pid
start_monitor guards --ignore-beliefs
guards_pid=$monitor_pid
fuzz_pid=""
if [ "$scenario" = follow ]; then
  # Messages every receiver must refuse (chain_lcm.py fuzz: other types, malformed encodings,
  # NaN and implausible wrenches, utimes out of order or far ahead).
  "$py" "$here/chain_lcm.py" fuzz --url "$url" --hash "$model_hash" --rate 400 --duration 3 --seed 7 \
    --channel FT_WRENCH --channel CF_BELIEF > "$out/fuzz.jsonl" 2>&1 & fuzz_pid=$!
  children+=("$fuzz_pid")
fi
t0=$(now)
run_driver "$demo" driver
[ -z "$fuzz_pid" ] || wait "$fuzz_pid" || fail "the fuzzer failed: $(cat "$out/fuzz.jsonl")"
sleep 0.5   # the last beliefs
stop_child "$beliefs_pid" INT || fail "the beliefs monitor exit $?: $(tail -3 "$out/beliefs.err")"
stop_child "$guards_pid" INT || fail "the guards monitor exit $?: $(tail -3 "$out/guards.err")"
stop_child "$estimator_pid" TERM || true
stop_child "$logger_pid" INT || true
note "replay and monitors: $(awk -v a="$t0" -v b="$(now)" 'BEGIN { printf "%.1f", b - a }') s"

for tag in beliefs guards; do
  note "$tag monitor:"
  cat "$out/$tag.out"
  mapfile -t reached < <(sed -n 's/^step \([0-9]*\)\/[0-9]*: \(.*\) at t=.*/\1 \2/p' "$out/$tag.out")
  summary=$(grep '^cfid-monitor: .* wrenches' "$out/$tag.out") || fail "$tag: no summary"
  wrenches=$(summary_count "$out/$tag.out" wrenches)
  [ "${wrenches:-0}" -gt 3000 ] || fail "$tag: only ${wrenches:-0} wrenches checked"
  case "$scenario" in
    follow)
      ! grep -q '^left the plan' "$out/$tag.out" || fail "$tag: left the plan on its own demonstration"
      [ "${#reached[@]}" = "$n" ] || fail "$tag: reached ${#reached[@]} steps, the plan has $n"
      for ((i = 0; i < n; ++i)); do
        [ "${reached[$i]}" = "$i ${steps[$i]}" ] || fail "$tag: step line $i is '${reached[$i]}', expected '$i ${steps[$i]}'"
      done
      for kind in undecodable invalid; do
        count=$(summary_count "$out/$tag.out" "$kind")
        [ "${count:-0}" -gt 10 ] || fail "$tag: ${count:-0} $kind messages counted under the fuzz"
      done
      ;;
    deviate)
      [ "${#reached[@]}" -ge 2 ] && [ "${reached[1]}" = "1 ${steps[1]}" ] ||
        fail "$tag: did not reach step 1 (${steps[1]}) before leaving: ${reached[*]}"
      grep -q "^left the plan at step 1 (${steps[1]})" "$out/$tag.out" || fail "$tag: no 'left the plan at step 1'"
      [ "$(grep -c '^left the plan' "$out/$tag.out")" = 1 ] || fail "$tag: left more than once"
      ;;
  esac
done
grep -q '(beliefs)$' <(sed -n '/^step /p' "$out/beliefs.out") || fail "the beliefs monitor never used beliefs"
! grep -q '(beliefs)$' "$out/guards.out" || fail "the --ignore-beliefs monitor used beliefs"

# CF_PROGRESS on the bus: both monitors' messages, well-formed, the last ones in the final state.
"$py" "$here/chain_lcm.py" dump "$out/run.lcmlog" --channel CF_PROGRESS > "$out/progress.jsonl"
"$py" - "$out/progress.jsonl" "$scenario" "$n" <<'EOF' || fail "CF_PROGRESS"
import json, sys
events = [json.loads(l) for l in open(sys.argv[1])]
scenario, n = sys.argv[2], int(sys.argv[3])
msgs = [e["msg"] for e in events if "msg" in e]
assert len(msgs) == len(events), "undecodable CF_PROGRESS"
assert len(msgs) > 6000, f"only {len(msgs)} CF_PROGRESS messages"
assert any(m["from_beliefs"] for m in msgs) and not all(m["from_beliefs"] for m in msgs)
last = msgs[-1]
assert last["n_steps"] == n, last
if scenario == "follow":
    assert all(m["state"] != 2 for m in msgs), "LEFT in a follow run"
    assert last["step"] == n - 1 and last["state"] == 1, last
    inside = sum(m["inside_guard"] for m in msgs if m["in_contact"]) / max(1, sum(m["in_contact"] for m in msgs))
    print(f"CF_PROGRESS: {len(msgs)} messages, inside the current step's guard in contact: {inside:.1%}")
    assert inside > 0.8, inside
else:
    left = [m for m in msgs if m["state"] == 2]
    assert left and all(m["left_step"] == 1 for m in left), "no LEFT at step 1"
    print(f"CF_PROGRESS: {len(msgs)} messages, {len(left)} after leaving at step 1")
EOF
# lcm-spy's type database (the types jar, as tools/lcm-spy runs it) decodes CF_PROGRESS too.
if [ "$scenario" = deviate ]; then
  cp="${CFID_BUILD_DIR:?set by CTest}/share/java/cfid_lcmtypes.jar:/usr/share/java/lcm.jar"
  javac -d "$out/classes" -cp "$cp" "$src/tests/tools/SpyDecode.java" 2> "$out/javac.txt" || fail "javac: $(cat "$out/javac.txt")"
  CLASSPATH="$out/classes:$cp" java SpyDecode "$out/run.lcmlog" > "$out/spy.txt" || fail "lcm-spy's decode: $(cat "$out/spy.txt")"
  grep '^CF_PROGRESS ' "$out/spy.txt" | grep -q 'cfid.cf_progress_t' || fail "lcm-spy does not decode CF_PROGRESS: $(cat "$out/spy.txt")"
  note "lcm-spy: $(grep '^CF_PROGRESS ' "$out/spy.txt")"
fi
echo "ok: $scenario"
