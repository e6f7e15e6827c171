#!/usr/bin/env bash
# Hostile messages at every process of the chain, during a normal demonstration (real
# processes over LCM: udpm, ttl 0, a port of its own):
#   test_chain_fuzz.sh PORT
# The driver takes its gravity from the robot state (a well-formed ROBOT_STATE at 200 Hz), so
# that it listens on two channels. While it plays a short demonstration, `chain_lcm.py fuzz`
# publishes on every channel a process listens to (FT_COMMAND and ROBOT_STATE: the driver;
# FT_WRENCH: the estimator; CF_PATH and CF_MODEL: the exporter) messages of every cfid type
# that the receiver must refuse: well-formed messages of the other types; its own type cut
# short, with bytes appended, another fingerprint, every string length and count fuzzed (0,
# -1, -2^31, 2^31 - 1, off by one); NaN, infinite and out-of-range values; utimes that do
# not increase or lie far ahead; and datagrams that are not LCM at all.
# Checks:
# - every process is alive after the fuzz, and the estimator and exporter exit 0 on SIGTERM,
#   the driver at the end of its file;
# - each counted what it refused (exit summaries), at least one of each kind and never more
#   than were sent of the kinds that count there;
# - exactly one plan is written, every file in the plan folder checks (`cfid plan check`),
#   and `cfid export` of the recording (the fuzz included) gives plans that check, with the
#   live plan's CF sequence, naming the events it skipped; `cfid identify` of the recording
#   skips and names the malformed wrenches, and its plan checks.
source "$(dirname "${BASH_SOURCE[0]}")/chain_lib.sh"
chain_init chain_fuzz "${1:?usage: test_chain_fuzz.sh PORT}"
chain_model
chain_demo "$out/demo.csv" "B.v0/A.e2;B.e0/A.e2;B.v1/A.e2" 41
demo_s=$(awk -F, '!/^#/ && $1 != "t" {t = $1} END {print t}' "$out/demo.csv")

driver_config=$out/ft_driver_robot_state.yaml
sed -e 's/^\(  source:\) fixed$/\1 robot_state/' config/ft_driver.yaml > "$driver_config"
grep -q '^  source: robot_state$' "$driver_config" || fail "could not derive the robot-state driver config"
"$bin/cfid-ft-driver" --config "$driver_config" --transport "sim:$out/demo.csv" --check > "$out/driver_check.txt" 2>&1 ||
  fail "the driver config does not validate: $(cat "$out/driver_check.txt")"

start_logger "$out/run.lcmlog"
start_exporter "$out/plans" exporter
start_estimator estimator
"$py" "$here/chain_lcm.py" robot-state --url "$url" --duration 120 > "$out/robot_state.json" & robot_state=$!
children+=("$robot_state")
sleep 0.3
"$bin/cfid-ft-driver" --config "$driver_config" --transport "sim:$out/demo.csv" --lcm-url "$url" \
  > "$out/driver.out" 2> "$out/driver.err" & driver=$!
children+=("$driver")
fuzz_s=$(awk -v d="$demo_s" 'BEGIN {print d + 0.5}')
note "fuzz for $fuzz_s s at 400 messages/s on FT_COMMAND ROBOT_STATE FT_WRENCH CF_PATH CF_MODEL (demonstration $demo_s s)"
"$py" "$here/chain_lcm.py" fuzz --url "$url" --hash "$model_hash" --rate 400 --duration "$fuzz_s" --seed 5 \
  --channel FT_COMMAND --channel ROBOT_STATE=robot_state_t --channel FT_WRENCH --channel CF_PATH --channel CF_MODEL \
  > "$out/fuzz.jsonl" || fail "the fuzzer failed"
cat "$out/fuzz.jsonl"
for p in "$estimator_pid:cfid-estimator" "$exporter_pid:cfid-exporter"; do
  kill -0 "${p%%:*}" 2>/dev/null || fail "${p#*:} died under the fuzz: $(tail -5 "$out/${p#*:cfid-}.err")"
done
rc=0; wait "$driver" || rc=$?
[ "$rc" = 0 ] || fail "cfid-ft-driver exit $rc under the fuzz: $(tail -5 "$out/driver.err")"
stop_child "$robot_state" TERM || true
sleep 1.0   # the last samples through the estimator
stop_child "$estimator_pid" TERM || fail "cfid-estimator exit $? on SIGTERM: $(tail -3 "$out/estimator.err")"
sleep 0.5   # the final CF_PATH reaches the exporter
stop_child "$exporter_pid" TERM || fail "cfid-exporter exit $? on SIGTERM: $(tail -3 "$out/exporter.err")"
stop_child "$logger_pid" INT || true
tail -1 "$out/driver.err"
grep 'stopped:' "$out/estimator.out"
tail -1 "$out/exporter.err"

# sent CHANNEL KIND...: how many of those kinds the fuzzer sent on the channel.
sent() {
  "$py" -c 'import json, sys
ch, kinds = sys.argv[2], sys.argv[3:]
for line in open(sys.argv[1]):
    v = json.loads(line)
    if v.get("channel") == ch:
        print(sum(v["sent"].get(k, 0) for k in kinds)); break
else:
    print(0)' "$out/fuzz.jsonl" "$@"
}
# within NAME VALUE LOW HIGH: LOW <= VALUE <= HIGH, or fail. UDP may drop some of the fuzz on
# a busy machine: at least one of each kind must have been seen and counted.
within() {
  [ -n "$2" ] || fail "$1: not in the exit summary"
  [ "$2" -ge "$3" ] && [ "$2" -le "$4" ] || fail "$1: $2, expected $3 .. $4"
  echo "$1: $2 (sent $4)"
}
within "driver: messages rejected (FT_COMMAND, ROBOT_STATE)" "$(summary_count "$out/driver.err" 'messages rejected')" 1 \
  $(( $(sent FT_COMMAND wire) + $(sent ROBOT_STATE wire values) ))
within "driver: commands refused" "$(summary_count "$out/driver.err" 'commands refused')" 1 "$(sent FT_COMMAND values)"
est_invalid=$(summary_count "$out/estimator.out" invalid)
est_order=$(summary_count "$out/estimator.out" 'out of order')
est_implausible=$(summary_count "$out/estimator.out" implausible)
within "estimator: undecodable FT_WRENCH" "$(summary_count "$out/estimator.out" undecodable)" 1 "$(sent FT_WRENCH wire)"
within "estimator: out of order" "$est_order" 1 "$(sent FT_WRENCH order)"
within "estimator: implausible" "$est_implausible" 1 "$(sent FT_WRENCH implausible)"
within "estimator: invalid in all" "$est_invalid" $((est_order + est_implausible + 1)) "$(sent FT_WRENCH values order implausible)"
est_received=$(summary_count "$out/estimator.out" 'wrenches received')
est_steps=$(summary_count "$out/estimator.out" steps)
[ $((est_steps + est_invalid)) = "$est_received" ] ||
  fail "estimator: $est_steps steps + $est_invalid invalid != $est_received wrenches received"
# A value-fuzzed message can fail the wire check too (a string with a NUL inside it).
within "exporter: undecodable CF_PATH / CF_MODEL" "$(summary_count "$out/exporter.err" undecodable)" 1 \
  $(( $(sent CF_PATH wire values) + $(sent CF_MODEL wire values) ))
within "exporter: malformed CF_PATH" "$(summary_count "$out/exporter.err" malformed)" 1 "$(sent CF_PATH values wire)"
within "exporter: out of order" "$(summary_count "$out/exporter.err" 'out of order')" 1 \
  $(( $(sent CF_PATH order) + $(sent CF_MODEL order) ))

plans_of "$out/exporter.out" > "$out/plans.txt"
[ "$(wc -l < "$out/plans.txt")" = 1 ] || fail "expected one plan, the exporter wrote: $(cat "$out/plans.txt")"
plan=$(head -1 "$out/plans.txt")
case "$plan" in "$out/plans/"*) ;; *) fail "the plan $plan is not in the plan folder" ;; esac
for f in "$out/plans"/*; do
  plan_check "$f"
done
# The plan and the exporter's state (.cfid-exporter-HASH.state), nothing else.
[ "$(ls -A "$out/plans" | grep -vc '^\.cfid-exporter-[0-9a-f]*\.state$')" = 1 ] ||
  fail "more than the plan in the plan folder: $(ls -A "$out/plans")"
echo "live plan: $(plan_cfs "$plan" | paste -sd';' -)"

"$bin/cfid" export "$out/run.lcmlog" --model "$model" --out-dir "$out/offline" --end-after 0.5 > "$out/export.txt" 2>&1 ||
  fail "cfid export of the recording: $(tail -5 "$out/export.txt")"
plans_of "$out/export.txt" > "$out/offline_plans.txt"
[ -s "$out/offline_plans.txt" ] || fail "cfid export wrote no plan: $(cat "$out/export.txt")"
while read -r f; do plan_check "$f"; done < "$out/offline_plans.txt"
[ "$(plan_cfs "$(tail -1 "$out/offline_plans.txt")")" = "$(plan_cfs "$plan")" ] ||
  fail "cfid export's plan ($(plan_cfs "$(tail -1 "$out/offline_plans.txt")" | paste -sd';' -)) differs from the live one"
grep -q 'event [0-9]* (CF_PATH)' "$out/export.txt" || fail "cfid export named no skipped CF_PATH event: $(cat "$out/export.txt")"
grep -m 3 'event [0-9]*' "$out/export.txt" || true
# cfid identify reads FT_WRENCH from the recording: the fuzz's malformed, out-of-order, NaN
# and implausible events are skipped and named, and the driver's all taken.
"$bin/cfid" identify --model "$model" --demo "$out/run.lcmlog" --plan "$out/identify_plan.yaml" \
  > "$out/identify.txt" 2> "$out/identify.err" || fail "cfid identify of the recording: $(tail -5 "$out/identify.err")"
plan_check "$out/identify_plan.yaml"
grep -q '^log: .* [1-9][0-9]* malformed' "$out/identify.txt" || fail "cfid identify counted no malformed event: $(cat "$out/identify.txt")"
grep -q 'event [0-9]* (FT_WRENCH)' "$out/identify.err" || fail "cfid identify named no skipped event: $(cat "$out/identify.err")"
grep -q '^log: .* of which [1-9][0-9]* implausible' "$out/identify.txt" || fail "cfid identify skipped no implausible wrench: $(cat "$out/identify.txt")"
# The driver's wrenches all reach the filter: those of the log, less the fuzz's.
n_samples=$(sed -n 's/^samples: \([0-9]*\) .*/\1/p' "$out/identify.txt")
[ "${n_samples:-0}" -ge $((est_steps * 99 / 100)) ] ||
  fail "cfid identify took $n_samples samples of the log, the live estimator stepped on $est_steps"
grep -E '^(samples|log):' "$out/identify.txt"

echo "ok: every process alive under $(sed -n 's/.*"messages": \([0-9]*\).*/\1/p' "$out/fuzz.jsonl") hostile messages, each counted what it refused, every plan checks"
