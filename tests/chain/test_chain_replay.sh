#!/usr/bin/env bash
# Record and replay: the chain runs once live on the 2D task (simulated sensor ->
# cfid-ft-driver -> cfid-estimator -> cfid-exporter, recorded by lcm-logger); then
# lcm-logplayer plays only the driver's channels (FT_WRENCH, FT_RAW, FT_STATUS) of that log
# into a FRESH cfid-estimator and cfid-exporter on another port. Every URL asks for a 2 MiB
# socket receive buffer, as the processes' default URL does (docs/running.md, "LCM under
# load"). Checks:
# - FT_WRENCH loss, live and in the replay (tests/chain/wrench_loss.py): each estimator's own
#   count of lost wrenches (exit summary and its final CF_STATUS.wrenches_lost) equals the loss
#   measured by comparing what was published (live: every seq the driver published; replay:
#   the live log's FT_WRENCH, which the player plays) with what arrived; and no more than
#   5 % (max_loss) of what was published is lost (a generous bound: under load a datagram may be
#   lost, and the test says how many, but it must be counted);
# - the replay carried the driver's channels only: the replay's CF_* messages are all
#   published by the fresh estimator (the wall-clock utime of CF_STATUS, CF_PATH and CF_MODEL
#   is after the fresh processes started); the replay logger's count of FT_WRENCH is reported
#   (an instrument, not checked);
# - both plans check against the model (`cfid plan check`);
# - the replayed plan has the same CF sequence as the live one, and its step boundaries lie
#   within a few samples of the live ones (the wrench utimes travel in the messages, so the
#   demonstration clock is the same; a lost datagram may move a boundary slightly).
#   test_chain_replay.sh [LIVE_PORT] [REPLAY_PORT]
source "$(dirname "${BASH_SOURCE[0]}")/chain_lib.sh"
chain_init chain_replay "${1:-7682}"
recv_buf="recv_buf_size=2097152"
live_url="$url&$recv_buf"
replay_url="udpm://239.255.76.67:${2:-7683}?ttl=0&$recv_buf"
max_loss=0.05
sequence="B.v0/A.e2;B.e0/A.e2;B.v1/A.e2;B.v0/A.e3 + B.v1/A.e2;B.e0/A.e2 + B.e3/A.e3"
max_shift_s=0.25

chain_model
chain_demo "$out/demo.csv" "$sequence" 7

note "live run on $live_url"
start_logger "$out/live.lcmlog" "$live_url"; live_logger=$logger_pid
start_exporter "$out/live_plans" live_exporter "$live_url"; live_exporter=$exporter_pid
start_estimator live_estimator "$live_url"; live_estimator=$estimator_pid
run_driver "$out/demo.csv" live_driver "$live_url"
driver_samples=$(sed -n 's/.* after \([0-9][0-9]*\) samples.*/\1/p' "$out/live_driver.err" | tail -1)
[ -n "$driver_samples" ] || fail "no sample count in the driver's summary: $(tail -3 "$out/live_driver.err")"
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

"$py" "$here/chain_lcm.py" dump "$out/live.lcmlog" --channel FT_WRENCH > "$out/live_wrench.jsonl"
"$py" "$here/chain_lcm.py" dump "$out/live.lcmlog" --channel CF_STATUS > "$out/live_status.jsonl"
"$py" "$here/chain_lcm.py" dump "$out/replay.lcmlog" > "$out/replay_all.jsonl"

# FT_WRENCH loss against the estimators' own counts. Live, the driver published every seq
# from its first wrench (after the start tare) to its last sample.
loss_ok=1
"$py" "$here/wrench_loss.py" live --summary "$out/live_estimator.out" \
  --published-log "$out/live_wrench.jsonl" --published-upto "$driver_samples" \
  --status-log "$out/live_status.jsonl" --max-share "$max_loss" || loss_ok=0
"$py" "$here/wrench_loss.py" replay --summary "$out/replay_estimator.out" \
  --published-log "$out/live_wrench.jsonl" \
  --status-log "$out/replay_all.jsonl" --max-share "$max_loss" || loss_ok=0
[ "$loss_ok" = 1 ] || fail "FT_WRENCH loss: an estimator's count disagrees with the measured loss, or the loss is beyond $max_loss"

# What went over the replay port: FT_* from the player, CF_* from the fresh estimator only.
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
print("FT_WRENCH in the replay logger's log: %d live, %d replayed, %d of the live ones missing" %
      (len(live_seqs), len(replay_wrench), len(live_seqs - replay_wrench)))
ok = True
if old_cf:
    print("the player replayed %d CF_* messages from the live run (e.g. %s)" % (len(old_cf), old_cf[0]["channel"]))
    ok = False
# The replay logger's count is an instrument's (starved of CPU it misses datagrams the
# estimator got): reported only. The estimators' counts above are the check.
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
