#!/usr/bin/env bash
# Record and replay: the chain runs once live on the 2D task (simulated sensor ->
# cfid-ft-driver -> cfid-estimator -> cfid-exporter, recorded by lcm-logger); then
# lcm-logplayer plays only the driver's channels (FT_WRENCH, FT_RAW, FT_STATUS) of that log
# into a FRESH cfid-estimator and cfid-exporter on another port. Checks:
# - the replay carried the driver's channels only: the replay's CF_* messages are all
#   published by the fresh estimator (the wall-clock utime of CF_STATUS, CF_PATH and CF_MODEL
#   is after the fresh processes started),
#   and the live log's FT_WRENCH reached the replay's logger (all but 1%: an instrument that
#   drops datagrams when starved of CPU);
# - both plans check against the model (`cfid plan check`);
# - the replayed plan has the same CF sequence as the live one, and its step boundaries lie
#   within a few samples of the live ones (the wrench utimes travel in the messages, so the
#   demonstration clock is the same; a lost datagram may move a boundary slightly).
#   test_chain_replay.sh [LIVE_PORT] [REPLAY_PORT]
source "$(dirname "${BASH_SOURCE[0]}")/chain_lib.sh"
chain_init chain_replay "${1:-7682}"
live_url=$url
replay_url="udpm://239.255.76.67:${2:-7683}?ttl=0"
sequence="B.v0/A.e2;B.e0/A.e2;B.v1/A.e2;B.v0/A.e3 + B.v1/A.e2;B.e0/A.e2 + B.e3/A.e3"
max_shift_s=0.25

chain_model
chain_demo "$out/demo.csv" "$sequence" 7

note "live run on $live_url"
start_logger "$out/live.lcmlog" "$live_url"; live_logger=$logger_pid
start_exporter "$out/live_plans" live_exporter "$live_url"; live_exporter=$exporter_pid
start_estimator live_estimator "$live_url"; live_estimator=$estimator_pid
run_driver "$out/demo.csv" live_driver "$live_url"
sleep 1.0   # the last samples through the estimator
stop_child "$live_estimator" TERM || fail "live cfid-estimator exit $?: $(tail -3 "$out/live_estimator.err")"
sleep 0.5   # the final CF_PATH reaches the exporter
stop_child "$live_exporter" TERM || fail "live cfid-exporter exit $?: $(tail -3 "$out/live_exporter.err")"
stop_child "$live_logger" INT || true
live_plan=$(plans_of "$out/live_exporter.out" | tail -1)
[ -n "$live_plan" ] && [ -f "$live_plan" ] || fail "the live exporter wrote no plan: $(cat "$out/live_exporter.err")"
plan_check "$live_plan"

note "replay of FT_WRENCH/FT_RAW/FT_STATUS into fresh processes on $replay_url"
replay_start_us=$(( $(date +%s%N) / 1000 ))   # before any fresh process publishes
start_logger "$out/replay.lcmlog" "$replay_url"; replay_logger=$logger_pid
start_exporter "$out/replay_plans" replay_exporter "$replay_url"; replay_exporter=$exporter_pid
start_estimator replay_estimator "$replay_url"; replay_estimator=$estimator_pid
sleep 0.5
lcm-logplayer --lcm-url="$replay_url" -e '^FT_(WRENCH|RAW|STATUS)$' "$out/live.lcmlog" \
  > "$out/logplayer.out" 2>&1 || fail "lcm-logplayer: $(cat "$out/logplayer.out")"
sleep 1.0
stop_child "$replay_estimator" TERM || fail "replay cfid-estimator exit $?: $(tail -3 "$out/replay_estimator.err")"
sleep 0.5
stop_child "$replay_exporter" TERM || fail "replay cfid-exporter exit $?: $(tail -3 "$out/replay_exporter.err")"
stop_child "$replay_logger" INT || true
replay_plan=$(plans_of "$out/replay_exporter.out" | tail -1)
[ -n "$replay_plan" ] && [ -f "$replay_plan" ] || fail "the replay exporter wrote no plan: $(cat "$out/replay_exporter.err")"
plan_check "$replay_plan"

# What went over the replay port: FT_* from the player, CF_* from the fresh estimator only.
"$py" "$here/chain_lcm.py" dump "$out/live.lcmlog" --channel FT_WRENCH > "$out/live_wrench.jsonl"
"$py" "$here/chain_lcm.py" dump "$out/replay.lcmlog" > "$out/replay_all.jsonl"
"$py" - "$out/live_wrench.jsonl" "$out/replay_all.jsonl" "$replay_start_us" <<'EOF' || fail "replay traffic"
import json, sys
live = [json.loads(l) for l in open(sys.argv[1])]
replay = [json.loads(l) for l in open(sys.argv[2])]
start = int(sys.argv[3])
live_seqs = {e["msg"]["seq"] for e in live}
replay_wrench = {e["msg"]["seq"] for e in replay if e["channel"] == "FT_WRENCH"}
# CF_STATUS, CF_PATH and CF_MODEL carry the wall-clock time of publishing (CF_BELIEF carries
# the wrench's): one from before the fresh processes started was replayed from the live run.
old_cf = [e for e in replay if e["channel"] in ("CF_STATUS", "CF_PATH", "CF_MODEL") and e["msg"]["utime"] < start]
channels = sorted({e["channel"] for e in replay})
print("replay channels:", " ".join(channels))
print("FT_WRENCH: %d live, %d replayed, %d of the live ones missing" %
      (len(live_seqs), len(replay_wrench), len(live_seqs - replay_wrench)))
ok = True
if old_cf:
    print("the player replayed %d CF_* messages from the live run (e.g. %s)" % (len(old_cf), old_cf[0]["channel"]))
    ok = False
# The count is taken by the replay's lcm-logger, an instrument: starved of CPU (CI runs the 3D
# model tests beside this one) it misses datagrams the estimator got; 0.1% measured 9 of 8869.
# The plans below are the strict check.
if len(live_seqs - replay_wrench) > 0.01 * len(live_seqs):
    print("more than 1% of the live wrenches did not reach the replay port")
    ok = False
if not any(e["channel"] == "CF_PATH" for e in replay):
    print("the fresh estimator published no CF_PATH")
    ok = False
sys.exit(0 if ok else 1)
EOF

live_cfs=$(plan_cfs "$live_plan")
replay_cfs=$(plan_cfs "$replay_plan")
echo "live:   $(echo "$live_cfs" | paste -sd';' -)"
echo "replay: $(echo "$replay_cfs" | paste -sd';' -)"
if [ "$live_cfs" != "$replay_cfs" ]; then
  diff <(echo "$live_cfs") <(echo "$replay_cfs") || true
  fail "the replayed plan's CF sequence differs from the live one"
fi
shift_s=$(paste -d' ' <(plan_times "$live_plan") <(plan_times "$replay_plan") |
  awk 'function abs(x) {return x < 0 ? -x : x}
       {d = abs($1 - $3); if (abs($2 - $4) > d) d = abs($2 - $4); if (d > m) m = d} END {printf "%.6f", m}')
echo "largest step boundary shift between live and replay: $shift_s s"
awk -v s="$shift_s" -v m="$max_shift_s" 'BEGIN {exit !(s <= m)}' ||
  fail "a step boundary moved by $shift_s s (> $max_shift_s s) in the replay"
echo "ok: the replay of the driver's channels into a fresh estimator and exporter gives the same $(echo "$live_cfs" | wc -l) steps"
