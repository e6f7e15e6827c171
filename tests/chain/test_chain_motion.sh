#!/usr/bin/env bash
# The chain with the robot's motion, over real processes on the 2D task: `cfid simulate
# --motion-out` gives a demonstration and B's pose in a base frame; `cfid robot-state` plays
# that pose as the robot's flange state on ROBOT_STATE; cfid-ft-driver (publish_object_pose)
# turns it back into B's pose on OBJECT_POSE, one per wrench; cfid-estimator takes both; the
# exporter writes the plan; lcm-logger records. Then lcm-logplayer plays the driver's channels
# with OBJECT_POSE into a fresh estimator and exporter. Checks:
# - OBJECT_POSE reached the estimator with its wrenches (most of the in-flight samples went
#   to the filter with their pose: the robot state starts with the driver, so its first
#   samples have none);
# - the live plan checks against the model and is within edit distance 1 of the demonstration;
# - the replay's plan has the same CF sequence as the live one, and its estimator got the
#   poses (the motion replays from the log too).
#   test_chain_motion.sh [LIVE_PORT] [REPLAY_PORT] (7693 7694)
source "$(dirname "${BASH_SOURCE[0]}")/chain_lib.sh"
. "$src/tests/chain/sequences.sh"
chain_init chain_motion "${1:-7693}"
live_url=$url
replay_url="udpm://239.255.76.67:${2:-7694}?ttl=0"
sequence="B.v0/A.e3;B.e3/A.e3;B.e0/A.e2 + B.e3/A.e3"

chain_model
"$bin/cfid" simulate --model "$model" --sequence "$sequence" --seed 3 --out "$out/demo.csv" \
  --motion-out "$out/demo.motion.csv" > /dev/null || fail "simulate --motion-out"
driver_config=$out/ft_driver_motion.yaml
sed 's/^publish_object_pose: false$/publish_object_pose: true/' config/ft_driver.yaml > "$driver_config"
grep -q '^publish_object_pose: true$' "$driver_config" || fail "could not derive the driver config with poses"

note "live run with motion on $live_url"
start_logger "$out/live.lcmlog" "$live_url"; live_logger=$logger_pid
start_exporter "$out/live_plans" live_exporter "$live_url"; live_exporter=$exporter_pid
start_estimator live_estimator "$live_url"; live_estimator=$estimator_pid
"$bin/cfid" robot-state --motion "$out/demo.motion.csv" --driver-config "$driver_config" \
  --lcm-url "$live_url" > "$out/robot_state.out" 2> "$out/robot_state.err" & robot_state=$!
children+=("$robot_state")
sleep 0.05
run_driver "$out/demo.csv" live_driver "$live_url" "$driver_config"
sleep 1.0
stop_child "$robot_state" TERM || true
stop_child "$live_estimator" TERM || fail "live cfid-estimator exit $?: $(tail -3 "$out/live_estimator.err")"
sleep 0.5
stop_child "$live_exporter" TERM || fail "live cfid-exporter exit $?: $(tail -3 "$out/live_exporter.err")"
stop_child "$live_logger" INT || true
cat "$out/live_estimator.out" | tail -1
wrenches=$(summary_count "$out/live_estimator.out" "wrenches received")
with_pose=$(sed -n 's/.* poses (\([0-9]*\) with their wrench).*/\1/p' "$out/live_estimator.out" | tail -1)
[ -n "$with_pose" ] || fail "the estimator's summary has no pose count"
echo "wrenches $wrenches, with their pose $with_pose"
awk -v a="$with_pose" -v b="$wrenches" 'BEGIN {exit !(b > 0 && a >= 0.8 * b)}' ||
  fail "only $with_pose of $wrenches wrenches came with their pose"
live_plan=$(plans_of "$out/live_exporter.out" | tail -1)
[ -n "$live_plan" ] && [ -f "$live_plan" ] || fail "the live exporter wrote no plan: $(cat "$out/live_exporter.err")"
plan_check "$live_plan"
live_cfs=$(plan_cfs "$live_plan")
demonstrated=$(truth_sequence "$out/demo.truth.json")
distance=$(edit_distance "$demonstrated" "$live_cfs")
echo "demonstrated: $(echo "$demonstrated" | paste -sd';' -)"
echo "identified:   $(echo "$live_cfs" | paste -sd';' -)  (edit distance $distance)"
[ "$distance" -le 1 ] || fail "the identified sequence is $distance edits from the demonstrated one"

note "replay of FT_* and OBJECT_POSE into fresh processes on $replay_url"
start_logger "$out/replay.lcmlog" "$replay_url"; replay_logger=$logger_pid
start_exporter "$out/replay_plans" replay_exporter "$replay_url"; replay_exporter=$exporter_pid
start_estimator replay_estimator "$replay_url"; replay_estimator=$estimator_pid
sleep 0.5
lcm-logplayer --lcm-url="$replay_url" -e '^(FT_(WRENCH|RAW|STATUS)|OBJECT_POSE)$' "$out/live.lcmlog" \
  > "$out/logplayer.out" 2>&1 || fail "lcm-logplayer: $(cat "$out/logplayer.out")"
sleep 1.0
stop_child "$replay_estimator" TERM || fail "replay cfid-estimator exit $?: $(tail -3 "$out/replay_estimator.err")"
sleep 0.5
stop_child "$replay_exporter" TERM || fail "replay cfid-exporter exit $?"
stop_child "$replay_logger" INT || true
replay_with_pose=$(sed -n 's/.* poses (\([0-9]*\) with their wrench).*/\1/p' "$out/replay_estimator.out" | tail -1)
[ "${replay_with_pose:-0}" -gt 0 ] || fail "the replayed estimator got no poses"
replay_plan=$(plans_of "$out/replay_exporter.out" | tail -1)
[ -n "$replay_plan" ] && [ -f "$replay_plan" ] || fail "the replay exporter wrote no plan"
plan_check "$replay_plan"
replay_cfs=$(plan_cfs "$replay_plan")
echo "replay:       $(echo "$replay_cfs" | paste -sd';' -)"
[ "$live_cfs" = "$replay_cfs" ] || fail "the replayed plan's CF sequence differs from the live one"

"$py" "$here/chain_lcm.py" dump "$out/live.lcmlog" --channel OBJECT_POSE > "$out/live_pose.jsonl"
logged=$(grep -c OBJECT_POSE "$out/live_pose.jsonl" || true)
echo "OBJECT_POSE in the live log: $logged"
[ "$logged" -ge "$with_pose" ] || fail "the live log holds $logged poses, the estimator used $with_pose"
echo "ok: live chain with motion ($with_pose of $wrenches wrenches with their pose), replayed to the same $(echo "$live_cfs" | wc -l) steps"
