#!/usr/bin/env bash
# Whole-chain faults, real processes over LCM (udpm, ttl 0, a port per scenario):
#   test_chain_faults.sh SCENARIO PORT
# SCENARIO:
#   driver-restart   the driver SIGKILLed mid-contact and restarted on the rest of the demo
#   driver-restart-in-contact   the same, the restarted driver resuming in contact at once
#   exporter-kill    the exporter SIGKILLed around writing a second plan
#   malformed        bursts of undecodable messages on FT_WRENCH and CF_PATH
#   foreign-model    CF_PATH / CF_MODEL of another model on the exporter's bus
# Every scenario checks the chain's own reports (CF_STATUS decoded from an lcm-logger
# recording, the processes' exit summaries and codes) and the plan files (`cfid plan check`).
source "$(dirname "${BASH_SOURCE[0]}")/chain_lib.sh"
scenario=${1:?usage: test_chain_faults.sh SCENARIO PORT}
chain_init "chain_fault_${scenario//-/_}" "${2:?usage: test_chain_faults.sh SCENARIO PORT}"
sequence="B.v0/A.e2;B.e0/A.e2;B.v1/A.e2;B.v0/A.e3 + B.v1/A.e2;B.e0/A.e2 + B.e3/A.e3"

# The middle of the demonstration's longest contact segment (its truth file), s.
longest_segment_middle() {
  "$py" -c 'import json, sys
t = json.load(open(sys.argv[1]))
s = max(t["segments"], key=lambda s: s["t_end"] - s["t_start"])
print("%.4f %s" % ((s["t_start"] + s["t_end"]) / 2, s["cf"]))' "$1"
}

# Stops estimator, exporter and logger the way run_chain.sh does; fails on a bad exit.
stop_chain() {
  sleep 1.0   # the last samples through the estimator
  stop_child "$estimator_pid" TERM || fail "cfid-estimator exit $? on SIGTERM: $(tail -3 "$out/estimator.err")"
  sleep 0.5   # the final CF_PATH reaches the exporter
  stop_child "$exporter_pid" TERM || fail "cfid-exporter exit $? on SIGTERM: $(tail -3 "$out/exporter.err")"
  stop_child "$logger_pid" INT || true
}

# ---------------------------------------------------------------------------------------
# The driver killed (SIGKILL) in the middle of a contact and, after a dead time of 0.5 s,
# restarted on the rest of the demonstration.
#   driver-restart: the restarted driver starts as configured (config/ft_driver.yaml, with a
#     lead-in of 1.5 s): the sim's free samples and the tare at start, then the rest of the
#     demo.
#   driver-restart-in-contact: it resumes in contact at once (no lead-in, no tare: it keeps
#     the bias, as a driver restarted under load must), so only the dead time itself
#     separates the two parts of the contact.
# Checks: CF_STATUS reported stale input during the dead time and fresh input after it;
# the held belief was republished (CF_BELIEF stale) during it and fresh beliefs follow the
# restart; the estimator and exporter exit 0 on SIGTERM; the plans of the run (one, or two
# when the dead time ends the demonstration) check and show the gap: no step spans the dead
# time, and there are steps on both sides of it.
scenario_driver_restart() {
  local mode=$1
  chain_model
  chain_demo "$out/demo.csv" "$sequence" 7
  read -r split split_cf < <(longest_segment_middle "$out/demo.truth.json")
  awk -F, -v s="$split" '/^#/ || $1 == "t" || $1 + 0 >= s' "$out/demo.csv" > "$out/rest.csv"
  restart_config=$out/ft_driver_restart.yaml
  if [ "$mode" = configured ]; then
    # The shipped config with a longer lead-in (1.5 s instead of 0.5 s): the free samples
    # outlast the decoder's lag (decoder.lag_s 0.5 s), so the step before the dead time is
    # final and the exporter ends the demonstration there. With the 0.5 s lead-in that is a
    # race, and when the contact resumes first in the same CF the exporter writes one plan
    # with two consecutive steps of that CF (no contact between them), which `cfid plan
    # check` refuses (`cfid identify` of a "CF;none;CF" demonstration does the same): a
    # matter of the exporter, not of this test.
    sed -e 's/^\(  lead_in_s:\).*/\1 1.5/' config/ft_driver.yaml > "$restart_config"
    grep -q '^  lead_in_s: 1.5$' "$restart_config" || fail "could not derive the restart config"
  else
    # No lead-in, no tare; the simulated sensor without its own offset (which only the tare
    # at start would remove), so the restarted driver's wrench continues the first one's.
    sed -e 's/^\(  lead_in_s:\).*/\1 0.0/' -e 's/^\(  tare_at_start:\).*/\1 false/' \
        -e 's/^\(  bias:\) \[.*\].*/\1 [0, 0, 0, 0, 0, 0]/' config/ft_driver.yaml > "$restart_config"
    grep -q '^  lead_in_s: 0.0$' "$restart_config" && grep -q '^  tare_at_start: false$' "$restart_config" &&
      grep -q '^  bias: \[0, 0, 0, 0, 0, 0\]$' "$restart_config" || fail "could not derive the restart config"
  fi
  "$bin/cfid-ft-driver" --config "$restart_config" --transport "sim:$out/rest.csv" --check \
    > "$out/restart_check.txt" 2>&1 || fail "the restart config does not validate: $(cat "$out/restart_check.txt")"

  start_logger "$out/run.lcmlog"
  start_exporter "$out/plans" exporter
  start_estimator estimator
  lead_in=$(sed -n 's/^  lead_in_s: *\([0-9.]*\).*/\1/p' config/ft_driver.yaml)
  tare=$(sed -n 's/^  tare_samples: *\([0-9]*\).*/\1/p' config/ft_driver.yaml)
  rate=$(sed -n 's/^  poll_rate_hz: *\([0-9.]*\).*/\1/p' config/ft_driver.yaml)
  note "driver 1 on the demo; SIGKILL at t = $split s of it (in $split_cf), lead-in $lead_in s"
  # The kill is timed from driver 1's first FT_WRENCH (the end of its start tare, tare_samples
  # into the lead-in), not from its launch: a slow start on a busy machine moves both alike.
  "$py" "$here/chain_lcm.py" wait-for --url "$url" --channel FT_WRENCH --timeout 60 \
    > "$out/driver1_first.json" & waiter=$!
  sleep 0.2  # the waiter joins the group first
  "$bin/cfid-ft-driver" --config config/ft_driver.yaml --transport "sim:$out/demo.csv" --lcm-url "$url" \
    > "$out/driver1.out" 2> "$out/driver1.err" & driver1=$!
  children+=("$driver1")
  wait "$waiter" || fail "driver 1 published no FT_WRENCH within 60 s: $(tail -2 "$out/driver1.err")"
  # The sim plays in real time from its first poll: lead-in, then the file from its start.
  sleep "$(awk -v a="$lead_in" -v b="$split" -v n="$tare" -v r="$rate" 'BEGIN {d = a - n / r; if (d < 0) d = 0; print d + b}')"
  kill -KILL "$driver1" 2>/dev/null || true
  rc=0; wait "$driver1" || rc=$?
  [ "$rc" = 137 ] || fail "driver 1 was not running at the kill (exit $rc): $(tail -2 "$out/driver1.err")"
  sleep 0.5
  note "driver 2 on the rest of the demo (from t = $split s), $restart_config"
  run_driver "$out/rest.csv" driver2 "$url" "$restart_config"
  stop_chain

  # The dead time may end the demonstration (the exporter's end-after, on the demonstration
  # clock) or not: every plan of the run must check, and together they must show the gap.
  plans_of "$out/exporter.out" > "$out/plans.txt"
  [ -s "$out/plans.txt" ] || fail "no plan was written: $(cat "$out/exporter.err")"
  : > "$out/plan_times.txt"
  while read -r plan; do
    [ -f "$plan" ] || fail "the exporter reported $plan, which does not exist"
    plan_check "$plan"
    echo "plan $(basename "$plan"): $(plan_cfs "$plan" | paste -sd';' -)"
    plan_spans "$plan" >> "$out/plan_times.txt"
  done < "$out/plans.txt"
  "$py" "$here/chain_lcm.py" dump "$out/run.lcmlog" --channel FT_WRENCH --channel CF_STATUS --channel CF_BELIEF \
    > "$out/run.jsonl"
  "$py" - "$out/run.jsonl" "$out/plan_times.txt" <<'PYEOF' || fail "driver restart: see above"
import json, sys
events = [json.loads(l) for l in open(sys.argv[1])]
steps = [tuple(map(float, l.split())) for l in open(sys.argv[2]) if l.strip()]
# A step of the CF held on both sides of the dead time is one step (the spec: no two
# consecutive steps of one CF) that lists the dead time in its gaps.
def lists_gap(s, g0, g1, eps=1e-4):
    gaps = s[2:]
    return any(gaps[k] <= g0 + eps and gaps[k + 1] >= g1 - eps for k in range(0, len(gaps) - 1, 2))
wrenches = [e["msg"] for e in events if e["channel"] == "FT_WRENCH"]
# Driver 2 counts its samples from 1 again: the first wrench whose seq drops starts it.
restart = next((i for i in range(1, len(wrenches)) if wrenches[i]["seq"] < wrenches[i - 1]["seq"]), None)
if restart is None:
    sys.exit(print("no restarted driver in the log (FT_WRENCH seq never restarts)") or 1)
gap_start = wrenches[restart - 1]["utime"] * 1e-6
gap_end = wrenches[restart]["utime"] * 1e-6
print("dead time: %.3f s (%d wrenches before, %d after)" % (gap_end - gap_start, restart, len(wrenches) - restart))
ok = True
def bad(text):
    global ok
    print("FAIL:", text)
    ok = False
if gap_end - gap_start < 0.4:
    bad("the dead time is %.3f s, expected about 0.5 s" % (gap_end - gap_start))
status = [e["msg"] for e in events if e["channel"] == "CF_STATUS"]
in_gap = [s for s in status if gap_start < s["utime"] * 1e-6 < gap_end]
stale_in_gap = [s for s in in_gap if s["stale_input"]]
fresh_after = [s for s in status if s["utime"] * 1e-6 > gap_end + 0.2 and not s["stale_input"]]
print("CF_STATUS: %d in the dead time, %d of them stale; %d fresh after the restart" %
      (len(in_gap), len(stale_in_gap), len(fresh_after)))
if not stale_in_gap:
    bad("CF_STATUS never reported stale input during the dead time")
if not fresh_after:
    bad("CF_STATUS did not report fresh input after the restart")
elif stale_in_gap and not fresh_after[-1]["steps"] > stale_in_gap[-1]["steps"]:
    bad("the estimator ran no steps after the restart")
beliefs = [e["msg"] for e in events if e["channel"] == "CF_BELIEF"]
held = [b for b in beliefs if b["stale"]]
after = [b for b in beliefs if not b["stale"] and b["utime"] * 1e-6 >= gap_end]
print("CF_BELIEF: %d held (stale) ones, %d fresh after the restart for %d wrenches" %
      (len(held), len(after), len(wrenches) - restart))
if not held:
    bad("no held (stale) CF_BELIEF was published during the dead time")
if len(after) < 0.95 * (len(wrenches) - restart):
    bad("CF_BELIEF did not continue after the restart")
eps = 1e-4
spanning = [s for s in steps if s[0] < gap_end - eps and s[1] > gap_start + eps and not lists_gap(s, gap_start, gap_end)]
bridging = [s for s in steps if s[0] < gap_end - eps and s[1] > gap_start + eps and lists_gap(s, gap_start, gap_end)]
before = [s for s in steps if s[1] <= gap_start + eps]
after_steps = [s for s in steps if s[0] >= gap_end - eps]
print("plans: %d steps, %d before the dead time, %d after, %d spanning it" %
      (len(steps), len(before), len(after_steps), len(spanning)))
for s in spanning:
    bad("a plan step spans the dead time: t_start %.3f, t_end %.3f, dead time %.3f .. %.3f" %
        (s[0], s[1], gap_start, gap_end))
print("%d step(s) of one CF across the dead time, listing it in gaps" % len(bridging))
if not bridging and (not before or not after_steps):
    bad("the plans do not have steps on both sides of the dead time")
sys.exit(0 if ok else 1)
PYEOF
  grep -E 'stopped:' "$out/estimator.out"
  echo "ok: driver restart: stale input reported, the estimator recovered, the plan checks and shows the gap"
}

# ---------------------------------------------------------------------------------------
# The exporter SIGKILLed while it writes a plan. Demonstration A goes through the live chain
# and the exporter writes plan 1. Demonstration B follows into the same exporter, which is
# SIGKILLed the moment (inotify) it creates the temporary of plan 2. Then fresh exporters on
# the same folder get demonstration B's CF_PATH/CF_MODEL again (lcm-logplayer of its
# recording, 4x speed), each SIGKILLed at another delay after it starts writing (0 .. 10 ms:
# before, during and after the write). After every kill:
# - plan 1 is byte-identical (sha256);
# - every file named like a plan (*.yaml) is a complete plan that `cfid plan check` accepts,
#   and nothing else is left but temporaries named PLAN.yaml.tmp.PID (not named like a plan);
# and at the end a restarted exporter, not killed, writes a new plan that checks, under a new
# name, with the CF sequence that `cfid export` finds offline in demonstration B's recording.
check_plan_dir() {
  local dir=$1 what=$2 f name
  [ "$(sha256sum < "$plan1")" = "$plan1_sha" ] || fail "$what: plan 1 changed"
  for f in "$dir"/* "$dir"/.[!.]*; do
    [ -e "$f" ] || continue
    name=$(basename "$f")
    case "$name" in
      *.yaml) "$bin/cfid" plan check "$f" --model "$model" > "$out/check_dir.txt" 2>&1 ||
                fail "$what: $name is named like a plan but does not check: $(cat "$out/check_dir.txt")" ;;
      *.yaml.tmp.[0-9]*) ;;
      .cfid-exporter-*.state | .cfid-exporter-*.state.tmp.[0-9]*) ;;  # what the exporter exported
      *) fail "$what: unexpected file $name in the plan folder" ;;
    esac
  done
}

scenario_exporter_kill() {
  chain_model
  chain_demo "$out/demo_a.csv" "B.v0/A.e2;B.e0/A.e2;B.v1/A.e2" 11
  chain_demo "$out/demo_b.csv" "B.v1/A.e2;B.e0/A.e2;B.v0/A.e2" 12
  dir=$out/plans
  start_logger "$out/run_a.lcmlog"; logger_a=$logger_pid
  start_exporter "$dir" exporter; exporter1=$exporter_pid
  start_estimator estimator_a
  note "demonstration A: plan 1"
  run_driver "$out/demo_a.csv" driver_a
  sleep 1.0
  stop_child "$estimator_pid" TERM || fail "cfid-estimator exit $? on SIGTERM"
  wait_for "$out/exporter.out" '^plan: ' 20 || fail "no plan 1: $(cat "$out/exporter.err")"
  plan1=$(plans_of "$out/exporter.out" | head -1)
  plan_check "$plan1"
  plan1_sha=$(sha256sum < "$plan1")
  stop_child "$logger_a" INT || true

  note "demonstration B into the same exporter, SIGKILLed when it starts writing plan 2"
  start_logger "$out/run_b.lcmlog"; logger_b=$logger_pid
  "$py" "$here/chain_lcm.py" kill-on-create --dir "$dir" --pid "$exporter1" --delay 0 --timeout 60 \
    > "$out/kill_live.jsonl" & watcher=$!
  children+=("$watcher")
  wait_for "$out/kill_live.jsonl" '"watching"' 20 || fail "the inotify watcher did not start"
  start_estimator estimator_b
  run_driver "$out/demo_b.csv" driver_b
  sleep 1.0
  stop_child "$estimator_pid" TERM || fail "cfid-estimator exit $? on SIGTERM"
  wait "$watcher" || fail "the watcher failed: $(cat "$out/kill_live.jsonl")"
  tail -1 "$out/kill_live.jsonl"
  grep -q '"killed": true' "$out/kill_live.jsonl" || fail "the live exporter was not killed while writing"
  rc=0; wait "$exporter1" || rc=$?
  [ "$rc" = 137 ] || fail "the exporter exit $rc, not by SIGKILL"
  sleep 0.3
  stop_child "$logger_b" INT || true
  check_plan_dir "$dir" "after the live kill"
  "$py" "$here/chain_lcm.py" cut "$out/run_b.lcmlog" "$out/b_paths.lcmlog" --channel-regex 'CF_PATH|CF_MODEL' > /dev/null

  local delay k=0 landed_before=0 landed_after=0
  for delay in 0 0.0005 0.002 0.005 0.010; do
    k=$((k + 1))
    # Without its state (out_dir/.cfid-exporter-HASH.state), so that the replay makes plan 2
    # again: with it, a plan that landed before the kill is not written twice (checked last).
    rm -f "$dir"/.cfid-exporter-*.state
    start_exporter "$dir" "exporter_r$k"
    "$py" "$here/chain_lcm.py" kill-on-create --dir "$dir" --pid "$exporter_pid" --delay "$delay" --timeout 30 \
      > "$out/kill_$k.jsonl" & watcher=$!
    children+=("$watcher")
    wait_for "$out/kill_$k.jsonl" '"watching"' 20 || fail "the inotify watcher did not start"
    before=$(ls "$dir" | grep -c '\.yaml$' || true)
    lcm-logplayer --lcm-url="$url" -s 4 "$out/b_paths.lcmlog" > "$out/logplayer_$k.out" 2>&1 &
    player=$!; children+=("$player")
    wait "$watcher" || fail "the watcher failed: $(cat "$out/kill_$k.jsonl")"
    grep -q '"killed": true' "$out/kill_$k.jsonl" || fail "exporter $k was not killed: $(cat "$out/kill_$k.jsonl")"
    rc=0; wait "$exporter_pid" || rc=$?
    [ "$rc" = 137 ] || fail "exporter $k exit $rc, not by SIGKILL"
    wait "$player" || true
    check_plan_dir "$dir" "after kill $k (${delay} s into the write)"
    after=$(ls "$dir" | grep -c '\.yaml$' || true)
    if [ "$after" -gt "$before" ]; then landed_after=$((landed_after + 1)); else landed_before=$((landed_before + 1)); fi
    echo "kill $k, ${delay} s after the temporary appeared: $((after - before)) new plan(s); folder: $(ls "$dir" | paste -sd' ' -)"
  done
  echo "kills before the plan was complete: $landed_before, after: $landed_after"

  note "a restarted exporter, not killed, writes a new plan of demonstration B"
  ls "$dir" | grep '\.yaml$' | sort > "$out/plans_before.txt"
  rm -f "$dir"/.cfid-exporter-*.state
  start_exporter "$dir" exporter_final
  lcm-logplayer --lcm-url="$url" -s 4 "$out/b_paths.lcmlog" > "$out/logplayer_final.out" 2>&1 ||
    fail "lcm-logplayer: $(cat "$out/logplayer_final.out")"
  wait_for "$out/exporter_final.out" '^plan: ' 20 || { sleep 0.5; kill -USR1 "$exporter_pid"; wait_for "$out/exporter_final.out" '^plan: ' 10; } ||
    fail "the restarted exporter wrote no plan: $(cat "$out/exporter_final.err")"
  stop_child "$exporter_pid" TERM || fail "the restarted exporter exit $? on SIGTERM"
  plan2=$(plans_of "$out/exporter_final.out" | head -1)
  grep -qxF "$(basename "$plan2")" "$out/plans_before.txt" && fail "the new plan reused an earlier name: $plan2"
  plan_check "$plan2"
  check_plan_dir "$dir" "at the end"
  "$bin/cfid" export "$out/b_paths.lcmlog" --model "$model" --out-dir "$out/offline" --end-after 0.5 > "$out/export.txt" ||
    fail "cfid export of demonstration B: $(cat "$out/export.txt")"
  offline=$(plans_of "$out/export.txt" | tail -1)
  [ "$(plan_cfs "$plan2")" = "$(plan_cfs "$offline")" ] ||
    fail "the restarted exporter's plan ($(plan_cfs "$plan2" | paste -sd';' -)) differs from cfid export's ($(plan_cfs "$offline" | paste -sd';' -))"
  note "an exporter restarted with its state: the replay of demonstration B writes nothing twice"
  local count_before
  count_before=$(ls "$dir" | grep -c '\.yaml$' || true)
  start_exporter "$dir" exporter_stateful
  lcm-logplayer --lcm-url="$url" -s 4 "$out/b_paths.lcmlog" > "$out/logplayer_stateful.out" 2>&1 ||
    fail "lcm-logplayer: $(cat "$out/logplayer_stateful.out")"
  sleep 0.5
  stop_child "$exporter_pid" TERM || fail "the stateful exporter exit $? on SIGTERM"
  [ -z "$(plans_of "$out/exporter_stateful.out")" ] ||
    fail "an exporter with its state wrote demonstration B again: $(plans_of "$out/exporter_stateful.out")"
  [ "$(ls "$dir" | grep -c '\.yaml$' || true)" = "$count_before" ] || fail "the folder gained a plan"
  echo "plan 1: $(basename "$plan1"): $(plan_cfs "$plan1" | paste -sd';' -) (unchanged)"
  echo "new plan: $(basename "$plan2"): $(plan_cfs "$plan2" | paste -sd';' -)"
  echo "ok: exporter killed while writing $((k + 1)) times: plan 1 intact, no torn plan, the restarted exporter writes a checking plan"
}

# ---------------------------------------------------------------------------------------
# A burst of malformed messages in the middle of a demonstration, for about 1 s: on FT_WRENCH
# (to the estimator) random bytes, cut-short and empty messages, valid wrenches with bytes
# appended, and well-formed wrenches holding NaN; on CF_PATH (to the exporter) random, cut
# short and empty messages, and well-formed paths of our model with a CF index outside it.
# Checks: the estimator counts the undecodable FT_WRENCH messages (exit summary and
# CF_STATUS.decode_errors, never more than were sent: no real wrench is refused) and the NaN
# ones as invalid inputs, keeps stepping on every real wrench, and exits 0 on SIGTERM; the
# exporter counts the undecodable and the malformed CF_PATH messages and exits 0; the plan
# checks.
scenario_malformed() {
  chain_model
  chain_demo "$out/demo.csv" "B.v0/A.e2;B.e0/A.e2;B.v1/A.e2" 21
  start_logger "$out/run.lcmlog"
  start_exporter "$out/plans" exporter
  start_estimator estimator
  "$bin/cfid-ft-driver" --config config/ft_driver.yaml --transport "sim:$out/demo.csv" --lcm-url "$url" \
    > "$out/driver.out" 2> "$out/driver.err" & driver=$!
  children+=("$driver")
  sleep 2.0   # lead-in 0.5 s, then in contact from about 1 s into the demonstration
  note "burst: FT_WRENCH 2000/s and CF_PATH 1000/s for 1 s"
  "$py" "$here/chain_lcm.py" garbage --url "$url" --channel FT_WRENCH --rate 2000 --duration 1.0 --nan --seed 3 \
    > "$out/garbage_wrench.json" & g1=$!
  "$py" "$here/chain_lcm.py" garbage --url "$url" --channel CF_PATH --rate 1000 --duration 1.0 --seed 4 \
    > "$out/garbage_path.json" & g2=$!
  "$py" "$here/chain_lcm.py" path --url "$url" --hash "$model_hash" --t0 1.0e10 --cf 99 --cf 0 --count 20 --rate 20 \
    > "$out/bad_index_path.json" & g3=$!
  children+=("$g1" "$g2" "$g3")
  wait "$g1" && wait "$g2" && wait "$g3" || fail "a garbage publisher failed"
  kill -0 "$driver" 2>/dev/null || fail "the demonstration ended before the burst did (driver: $(tail -1 "$out/driver.err"))"
  wait "$driver" || fail "cfid-ft-driver failed: $(tail -3 "$out/driver.err")"
  stop_chain
  cat "$out/garbage_wrench.json" "$out/garbage_path.json" "$out/bad_index_path.json"
  grep 'stopped:' "$out/estimator.out"
  tail -1 "$out/exporter.err"

  sent_w=$(json_field "$out/garbage_wrench.json" sent undecodable)
  sent_nan=$(json_field "$out/garbage_wrench.json" sent nan)
  sent_p=$(json_field "$out/garbage_path.json" sent undecodable)
  sent_bad=$(json_field "$out/bad_index_path.json" sent)
  est_undecodable=$(summary_count "$out/estimator.out" undecodable)
  est_invalid=$(summary_count "$out/estimator.out" invalid)
  est_received=$(summary_count "$out/estimator.out" 'wrenches received')
  est_steps=$(summary_count "$out/estimator.out" steps)
  exp_undecodable=$(summary_count "$out/exporter.err" undecodable)
  exp_malformed=$(summary_count "$out/exporter.err" malformed)
  for v in est_undecodable est_invalid est_received est_steps exp_undecodable exp_malformed; do
    [ -n "${!v}" ] || fail "no '$v' in the exit summaries"
  done
  # UDP may drop some of a burst under load: at least half must have been seen and counted,
  # and never more than were sent.
  [ "$est_undecodable" -ge $((sent_w / 2)) ] && [ "$est_undecodable" -le "$sent_w" ] ||
    fail "the estimator counted $est_undecodable undecodable FT_WRENCH of $sent_w sent"
  [ "$est_invalid" -ge $((sent_nan / 2)) ] && [ "$est_invalid" -le "$sent_nan" ] ||
    fail "the estimator counted $est_invalid invalid (NaN) wrenches of $sent_nan sent"
  [ "$exp_undecodable" -ge $((sent_p / 2)) ] && [ "$exp_undecodable" -le "$sent_p" ] ||
    fail "the exporter counted $exp_undecodable undecodable CF_PATH of $sent_p sent"
  [ "$exp_malformed" -ge $((sent_bad / 2)) ] && [ "$exp_malformed" -le "$sent_bad" ] ||
    fail "the exporter counted $exp_malformed malformed CF_PATH of $sent_bad sent"
  # Every real wrench was stepped: the wrenches received are the driver's and the NaN ones.
  "$py" "$here/chain_lcm.py" dump "$out/run.lcmlog" --channel FT_WRENCH --channel CF_STATUS > "$out/run.jsonl"
  "$py" - "$out/run.jsonl" "$est_received" "$est_steps" "$est_invalid" "$est_undecodable" <<'PYEOF' || fail "malformed burst: see above"
import json, sys
events = [json.loads(l) for l in open(sys.argv[1])]
received, steps, invalid, undecodable = map(int, sys.argv[2:6])
real = [e for e in events if e["channel"] == "FT_WRENCH" and "msg" in e and e["msg"]["seq"] > 0]
status = [e["msg"] for e in events if e["channel"] == "CF_STATUS"]
ok = True
print("driver wrenches in the log: %d; the estimator: %d received, %d steps, %d invalid" %
      (len(real), received, steps, invalid))
if steps + invalid != received:
    print("FAIL: steps + invalid != wrenches received"); ok = False
if steps < 0.99 * len(real):
    print("FAIL: the estimator stepped on fewer than 99% of the driver's wrenches"); ok = False
errors = [s["decode_errors"] for s in status]
if not errors or max(errors) == 0:
    print("FAIL: CF_STATUS never reported decode errors"); ok = False
else:
    print("CF_STATUS.decode_errors: up to %d; last_error: %s" %
          (max(errors), next(s["last_error"] for s in reversed(status) if s["decode_errors"])))
    if max(errors) > undecodable:
        print("FAIL: CF_STATUS reports more decode errors than the exit summary"); ok = False
    if errors != sorted(errors):
        print("FAIL: CF_STATUS.decode_errors decreased"); ok = False
sys.exit(0 if ok else 1)
PYEOF
  plan=$(plans_of "$out/exporter.out" | tail -1)
  [ -n "$plan" ] && [ -f "$plan" ] || fail "no plan was written: $(cat "$out/exporter.err")"
  plan_check "$plan"
  [ "$(plans_of "$out/exporter.out" | wc -l)" = 1 ] || fail "more than one plan: $(plans_of "$out/exporter.out")"
  echo "plan: $(plan_cfs "$plan" | paste -sd';' -)"
  echo "ok: malformed bursts counted (estimator $est_undecodable undecodable + $est_invalid invalid, exporter $exp_undecodable undecodable + $exp_malformed malformed), no crash, the plan checks"
}
# ---------------------------------------------------------------------------------------
# Messages of another model on the exporter's bus. A second cfid-estimator runs ANOTHER
# model (the task with friction 0.5 instead of 0.3: same CF names, another hash) on the same
# port and wrenches; besides, CF_PATH messages whose hash differs from ours in its last digit
# only (steps far in the future: an exporter taking them would write a plan of them at once),
# and CF_MODEL messages of a foreign model.
# Checks: the exporter counts the foreign-model paths (exit summary) and reports them
# (stderr); it writes one plan, for our model, that checks, and whose steps are exactly the
# final path our estimator published (CF_PATH of our hash in the recording): no foreign step.
scenario_foreign_model() {
  chain_model
  sed 's/^friction: .*/friction: 0.5/' config/tasks/rect_corner_2d.yaml > "$out/rect_corner_2d_mu05.yaml"
  grep -q '^friction: 0.5$' "$out/rect_corner_2d_mu05.yaml" || fail "could not derive the foreign task"
  foreign_model=$out/rect_corner_2d_mu05.cfm
  "$bin/cfid" model build "$out/rect_corner_2d_mu05.yaml" -o "$foreign_model" --quiet > "$out/foreign_build.txt"
  foreign_hash=$(sed -n 's/.*hash \([0-9a-f]\{64\}\).*/\1/p' "$out/foreign_build.txt")
  [ -n "$foreign_hash" ] && [ "$foreign_hash" != "$model_hash" ] || fail "the foreign model has no hash of its own"
  # Our hash with its last hex digit changed: a prefix comparison would not tell them apart.
  last=${model_hash: -1}
  near_hash=${model_hash%?}$([ "$last" = 0 ] && echo 1 || echo 0)
  chain_demo "$out/demo.csv" "B.v0/A.e2;B.e0/A.e2;B.v1/A.e2" 31

  start_logger "$out/run.lcmlog"
  start_exporter "$out/plans" exporter
  start_estimator estimator
  own_estimator=$estimator_pid
  start_estimator foreign_estimator "$url" "$foreign_model"
  foreign_estimator=$estimator_pid
  "$bin/cfid-ft-driver" --config config/ft_driver.yaml --transport "sim:$out/demo.csv" --lcm-url "$url" \
    > "$out/driver.out" 2> "$out/driver.err" & driver=$!
  children+=("$driver")
  sleep 2.0
  note "foreign CF_PATH (hash ...${near_hash: -8}) and CF_MODEL during the demonstration"
  "$py" "$here/chain_lcm.py" path --url "$url" --hash "$near_hash" --t0 1.0e10 --cf 2 --cf 0 --count 20 --rate 10 \
    > "$out/foreign_path.json" & p1=$!
  "$py" "$here/chain_lcm.py" model --url "$url" --hash "$near_hash" --count 5 > "$out/foreign_model.json" & p2=$!
  children+=("$p1" "$p2")
  wait "$p1" && wait "$p2" || fail "a foreign publisher failed"
  wait "$driver" || fail "cfid-ft-driver failed: $(tail -3 "$out/driver.err")"
  sleep 1.0
  stop_child "$foreign_estimator" TERM || fail "the foreign cfid-estimator exit $?"
  estimator_pid=$own_estimator
  stop_chain
  cat "$out/foreign_path.json"
  tail -1 "$out/exporter.err"

  sent_foreign=$(json_field "$out/foreign_path.json" sent)
  foreign_paths=$(summary_count "$out/exporter.err" 'foreign-model paths')
  [ -n "$foreign_paths" ] || fail "no foreign-model count in the exporter's summary"
  grep -q "CF_PATH of model ${foreign_hash:0:12} skipped\|CF_PATH of model ${near_hash:0:12} skipped" "$out/exporter.err" ||
    fail "the exporter did not report the foreign paths: $(cat "$out/exporter.err")"
  grep -q "CF_MODEL carries model" "$out/exporter.err" || fail "the exporter did not report the foreign CF_MODEL"
  plans_of "$out/exporter.out" > "$out/plans.txt"
  [ "$(wc -l < "$out/plans.txt")" = 1 ] || fail "expected one plan, the exporter wrote: $(cat "$out/plans.txt")"
  plan=$(head -1 "$out/plans.txt")
  plan_check "$plan"
  grep -q "^model: \"$model_hash\"" "$plan" || fail "the plan does not name our model: $(grep '^model:' "$plan")"
  "$bin/cfid" plan check "$plan" --model "$foreign_model" > /dev/null 2>&1 &&
    fail "cfid plan check accepts our plan against the foreign model"
  plan_times "$plan" | paste -d' ' - <(plan_cfs "$plan" | tr ' ' '_') > "$out/plan_steps.txt"
  "$py" "$here/chain_lcm.py" dump "$out/run.lcmlog" --channel CF_PATH --channel CF_MODEL > "$out/run.jsonl"
  "$py" - "$out/run.jsonl" "$out/plan_steps.txt" "$model_hash" "$foreign_hash" "$near_hash" "$foreign_paths" "$sent_foreign" <<'PYEOF' || fail "foreign model: see above"
import json, sys
events = [json.loads(l) for l in open(sys.argv[1])]
plan = [l.split() for l in open(sys.argv[2]) if l.strip()]
ours, foreign, near = sys.argv[3:6]
counted, sent = int(sys.argv[6]), int(sys.argv[7])
paths = [e["msg"] for e in events if e["channel"] == "CF_PATH" and "msg" in e]
names = next(e["msg"]["cf_names"] for e in events if e["channel"] == "CF_MODEL" and e["msg"]["model_hash"] == ours)
by_hash = {h: [p for p in paths if p["model_hash"] == h] for h in (ours, foreign, near)}
print("CF_PATH in the recording: %d ours, %d of the foreign estimator, %d near-hash; the exporter counted %d foreign" %
      tuple([len(by_hash[h]) for h in (ours, foreign, near)] + [counted]))
ok = True
def bad(text):
    global ok
    print("FAIL:", text)
    ok = False
if not by_hash[foreign]:
    bad("the foreign estimator published no CF_PATH: the fault did not happen")
recorded_foreign = len(by_hash[foreign]) + len(by_hash[near])
# Each foreign path the logger saw the exporter saw too, give or take a lost datagram.
if counted < 0.9 * recorded_foreign or counted < sent // 2:
    bad("the exporter counted %d foreign paths; the recording has %d" % (counted, recorded_foreign))
# The final path: the last one of ours whose steps are all final (the estimator re-publishes
# it at path_refresh_hz, so the recording holds it unless the logger lost every copy). Without
# one, the last recorded path: the plan's steps must match it, but for the last step's end,
# which may have grown after that path.
finals = [p for p in by_hash[ours] if p["steps"] and all(s["is_final"] for s in p["steps"])]
final = (finals or by_hash[ours])[-1]["steps"]
expected = [(s["t_start"], s["t_end"], names[s["cf"]].replace(" ", "_")) for s in final]
got = [(float(a), float(b), c) for a, b, c in plan]
print("plan: %d steps; our estimator's final CF_PATH: %d steps (%s)" %
      (len(got), len(expected), "all final" if finals else "the last recorded, not all final"))
def same(g, e, last):
    end_ok = abs(g[1] - e[1]) <= 1e-5 or (last and not finals and g[1] >= e[1] - 1e-5)
    return abs(g[0] - e[0]) <= 1e-5 and end_ok and g[2] == e[2]
if len(got) != len(expected) or not all(same(g, e, k == len(got) - 1) for k, (g, e) in enumerate(zip(got, expected))):
    bad("the plan's steps are not our estimator's final path:\n  plan %s\n  ours %s" % (got, expected))
if any(g[1] >= 1e10 for g in got):  # the near-hash paths start at t = 1e10 (host clock: 1.8e9)
    bad("the plan holds a step of the near-hash foreign paths")
ffinal = by_hash[foreign][-1]["steps"] if by_hash[foreign] else []
fnames = [names[s["cf"]] if 0 <= s["cf"] < len(names) else "?" for s in ffinal]
print("the foreign estimator's final path: %s" % ";".join(fnames))
sys.exit(0 if ok else 1)
PYEOF
  echo "plan: $(plan_cfs "$plan" | paste -sd';' -)"
  echo "ok: $foreign_paths foreign-model paths counted and skipped; the plan holds our estimator's path only"
}

case "$scenario" in
  driver-restart) scenario_driver_restart configured ;;
  driver-restart-in-contact) scenario_driver_restart in-contact ;;
  exporter-kill) scenario_exporter_kill ;;
  malformed) scenario_malformed ;;
  foreign-model) scenario_foreign_model ;;
  *) fail "unknown scenario '$scenario'" ;;
esac
