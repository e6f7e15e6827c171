#!/usr/bin/env bash
# The exporter loses nothing (issue 13), real processes over LCM (udpm, ttl 0, a port per
# scenario):
#   test_chain_exporter.sh SCENARIO PORT
# SCENARIO:
#   end-after-long    --end-after 2 s, longer than the decoder's lag (1 s): two demonstrations
#                     4 s apart in one driver run, then the input stops. Each is its own plan,
#                     the first written during the pause, the second after the input stopped,
#                     both before any SIGTERM.
#   estimator-crash   the estimator SIGKILLed in the middle of a contact and restarted: the
#                     exporter writes the old run's steps as a plan with `truncated:`.
#   exporter-restart  the exporter SIGKILLed after plan 1 and restarted on the same folder: the
#                     estimator's re-published path does not make plan 1 again; the next
#                     demonstration is plan 2 with its own steps only.
#   disk-full         the plan folder (a tmpfs) full when the demonstration ends: the plan is
#                     kept, reported and written once there is room (skipped, 77, without
#                     mount(2)).
# Every plan must pass `cfid plan check`; the processes exit 0 on SIGTERM.
source "$(dirname "${BASH_SOURCE[0]}")/chain_lib.sh"
scenario=${1:?usage: test_chain_exporter.sh SCENARIO PORT}
chain_init "chain_exporter_${scenario//-/_}" "${2:?usage: test_chain_exporter.sh SCENARIO PORT}"
lead_in=$(sed -n 's/^  lead_in_s: *\([0-9.]*\).*/\1/p' config/ft_driver.yaml)

stop_all() {
  stop_child "$estimator_pid" TERM || fail "cfid-estimator exit $? on SIGTERM: $(tail -3 "$out/estimator.err")"
  sleep 0.5
  stop_child "$exporter_pid" TERM || fail "cfid-exporter exit $? on SIGTERM: $(tail -3 "$out/exporter.err")"
}

# Every plan the exporter printed exists and checks; prints them.
check_plans() {
  local file=$1 plan
  while read -r plan; do
    [ -f "$plan" ] || fail "the exporter reported $plan, which does not exist"
    plan_check "$plan"
    echo "plan $(basename "$plan"): $(plan_cfs "$plan" | paste -sd';' -)$(grep -q '^truncated:' "$plan" && echo ' (truncated)')"
  done < <(plans_of "$file")
}

# The last CSV time of a demonstration.
last_t() { awk -F, '/^[0-9-]/ {t = $1} END {print t}' "$1"; }

scenario_end_after_long() {
  chain_model
  chain_demo "$out/a.csv" "B.v0/A.e2;B.e0/A.e2;B.v1/A.e2" 21
  chain_demo "$out/b.csv" "B.v1/A.e2;B.e0/A.e2;B.v0/A.e2" 22
  # A, 4 s of free samples (the sensor keeps running), B.
  local pause=4.0 ta
  ta=$(last_t "$out/a.csv")
  "$py" - "$out/a.csv" "$out/b.csv" "$out/ab.csv" "$pause" <<'PYEOF'
import random, sys
a, b, out, pause = sys.argv[1], sys.argv[2], sys.argv[3], float(sys.argv[4])
rows_a = [l for l in open(a) if l[0].isdigit() or l[0] == "-"]
rows_b = [l for l in open(b) if l[0].isdigit() or l[0] == "-"]
head = [l for l in open(a) if not (l[0].isdigit() or l[0] == "-")]
t = float(rows_a[-1].split(",")[0])
rng = random.Random(3)
with open(out, "w") as f:
    f.writelines(head)
    f.writelines(rows_a)
    for k in range(1, int(pause * 1000)):
        t_k = t + k * 1e-3
        f.write("%.4f,%s\n" % (t_k, ",".join("%.5f" % rng.gauss(0, 0.05) for _ in range(6))))
    t0 = t + pause
    for l in rows_b:
        v = l.rstrip("\n").split(",")
        f.write("%.4f,%s\n" % (t0 + float(v[0]), ",".join(v[1:])))
PYEOF
  end_after=2.0 start_exporter "$out/plans" exporter
  start_estimator estimator
  note "driver on A, ${pause} s without contact, B (end_after 2 s, decoder lag 1 s)"
  "$bin/cfid-ft-driver" --config config/ft_driver.yaml --transport "sim:$out/ab.csv" --lcm-url "$url" \
    > "$out/driver.out" 2> "$out/driver.err" & driver=$!
  children+=("$driver")
  # A's contact ends before ta; its plan is due 2 s (+ one re-publication) after that, well
  # before B begins at ta + 4 s.
  local t_start
  t_start=$(now)
  wait_for "$out/exporter.out" '^plan: ' 60 || fail "no plan for A: $(tail -3 "$out/exporter.err")"
  local at
  at=$(awk -v a="$(now)" -v b="$t_start" -v l="$lead_in" 'BEGIN {printf "%.2f", a - b - l}')
  echo "plan of A written at t = $at s of the driver's file (A ends at $ta s, B begins at $(awk -v a="$ta" -v p="$pause" 'BEGIN {print a + p}') s)"
  awk -v a="$at" -v t="$ta" -v p="$pause" 'BEGIN {exit !(a < t + p)}' ||
    fail "the plan of A came only after B had begun (t = $at s)"
  rc=0; wait "$driver" || rc=$?
  [ "$rc" = 0 ] || fail "the driver failed: $(tail -3 "$out/driver.err")"
  note "the input stopped: B's plan is due on the receipt clock"
  local i
  for ((i = 0; i < 200; i++)); do
    [ "$(plans_of "$out/exporter.out" | wc -l)" -ge 2 ] && break
    sleep 0.05
  done
  [ "$(plans_of "$out/exporter.out" | wc -l)" = 2 ] ||
    fail "expected 2 plans before SIGTERM, got $(plans_of "$out/exporter.out" | wc -l): $(tail -3 "$out/exporter.err")"
  stop_all
  [ "$(plans_of "$out/exporter.out" | wc -l)" = 2 ] || fail "SIGTERM added a plan: $(plans_of "$out/exporter.out")"
  check_plans "$out/exporter.out"
  local p1 p2
  p1=$(plans_of "$out/exporter.out" | sed -n 1p)
  p2=$(plans_of "$out/exporter.out" | sed -n 2p)
  local end1 start2
  end1=$(plan_times "$p1" | tail -1 | cut -d' ' -f2)
  start2=$(plan_times "$p2" | head -1 | cut -d' ' -f1)
  awk -v a="$end1" -v b="$start2" 'BEGIN {exit !(b - a >= 2.0)}' ||
    fail "the plans are not the two demonstrations: plan 1 ends at $end1, plan 2 starts at $start2"
  echo "ok: two demonstrations, two plans, both written before SIGTERM"
}

scenario_estimator_crash() {
  chain_model
  chain_demo "$out/demo.csv" "B.v0/A.e2;B.e0/A.e2;B.v1/A.e2;B.v0/A.e3 + B.v1/A.e2;B.e0/A.e2 + B.e3/A.e3" 7
  local split split_cf
  read -r split split_cf < <("$py" -c 'import json, sys
t = json.load(open(sys.argv[1]))
s = max(t["segments"], key=lambda s: s["t_end"] - s["t_start"])
print("%.4f %s" % ((s["t_start"] + s["t_end"]) / 2, s["cf"]))' "$out/demo.truth.json")
  start_exporter "$out/plans" exporter
  start_estimator estimator
  estimator1=$estimator_pid
  note "driver on the demo; the estimator SIGKILLed at t = $split s (in $split_cf) and restarted"
  "$bin/cfid-ft-driver" --config config/ft_driver.yaml --transport "sim:$out/demo.csv" --lcm-url "$url" \
    > "$out/driver.out" 2> "$out/driver.err" & driver=$!
  children+=("$driver")
  sleep "$(awk -v a="$lead_in" -v b="$split" 'BEGIN {print a + b}')"
  kill -KILL "$estimator1"
  rc=0; wait "$estimator1" || rc=$?
  [ "$rc" = 137 ] || fail "the estimator was not running at the kill (exit $rc)"
  start_estimator estimator2
  local i
  for ((i = 0; i < 200; i++)); do
    grep -l '^truncated:' $(plans_of "$out/exporter.out") > /dev/null 2>&1 && break
    sleep 0.05
  done
  rc=0; wait "$driver" || rc=$?
  [ "$rc" = 0 ] || fail "the driver failed: $(tail -3 "$out/driver.err")"
  sleep 1.0
  stop_all
  check_plans "$out/exporter.out"
  local truncated
  truncated=$(grep -l '^truncated: "the estimator run ended before the demonstration did' $(plans_of "$out/exporter.out") | head -1 || true)
  [ -n "$truncated" ] || fail "no plan says it is truncated: $(plans_of "$out/exporter.out" | xargs grep -H '^truncated' || true)"
  # The truncated plan holds the old run's steps: they end before the kill.
  local last_end
  last_end=$(plan_times "$truncated" | tail -1 | cut -d' ' -f2)
  echo "truncated plan $(basename "$truncated"): its last step ends at $last_end s (the wrenches' clock)"
  grep -q ' 2 estimator runs' "$out/exporter.err" || fail "the exporter did not count 2 estimator runs: $(tail -1 "$out/exporter.err")"
  echo "ok: the old run's steps are a plan that says it is truncated; every plan checks"
}

scenario_exporter_restart() {
  chain_model
  chain_demo "$out/a.csv" "B.v0/A.e2;B.e0/A.e2;B.v1/A.e2" 31
  chain_demo "$out/b.csv" "B.v1/A.e2;B.e0/A.e2;B.v0/A.e2" 32
  start_exporter "$out/plans" exporter
  exporter1=$exporter_pid
  start_estimator estimator
  run_driver "$out/a.csv" driver_a
  wait_for "$out/exporter.out" '^plan: ' 20 || fail "no plan 1: $(tail -3 "$out/exporter.err")"
  plan1=$(plans_of "$out/exporter.out" | head -1)
  plan_check "$plan1"
  kill -KILL "$exporter1"
  wait "$exporter1" || true
  ls "$out/plans"/.cfid-exporter-*.state > /dev/null || fail "no state file in the plan folder"
  note "exporter restarted on the same folder; the estimator re-publishes plan 1's path"
  start_exporter "$out/plans" exporter2
  sleep 3.0   # six re-publications of the path that plan 1 was made from
  [ -z "$(plans_of "$out/exporter2.out")" ] || fail "the restarted exporter wrote plan 1 again: $(plans_of "$out/exporter2.out")"
  run_driver "$out/b.csv" driver_b
  wait_for "$out/exporter2.out" '^plan: ' 20 || fail "no plan 2: $(tail -3 "$out/exporter2.err")"
  exporter_pid_2=$exporter_pid
  stop_child "$estimator_pid" TERM || fail "cfid-estimator exit $? on SIGTERM"
  sleep 0.5
  stop_child "$exporter_pid_2" TERM || fail "cfid-exporter exit $? on SIGTERM: $(tail -3 "$out/exporter2.err")"
  [ "$(plans_of "$out/exporter2.out" | wc -l)" = 1 ] || fail "expected one plan from the restarted exporter: $(plans_of "$out/exporter2.out")"
  plan2=$(plans_of "$out/exporter2.out")
  plan_check "$plan2"
  local end1 start2
  end1=$(plan_times "$plan1" | tail -1 | cut -d' ' -f2)
  start2=$(plan_times "$plan2" | head -1 | cut -d' ' -f1)
  awk -v a="$end1" -v b="$start2" 'BEGIN {exit !(b > a)}' ||
    fail "plan 2 holds plan 1's steps: plan 1 ends at $end1, plan 2 starts at $start2"
  [ "$(ls "$out/plans" | grep -c '\.yaml$')" = 2 ] || fail "the folder holds $(ls "$out/plans" | paste -sd' ' -)"
  echo "plan 1: $(plan_cfs "$plan1" | paste -sd';' -); plan 2: $(plan_cfs "$plan2" | paste -sd';' -)"
  echo "ok: a restarted exporter wrote nothing twice and the next demonstration alone"
}

# The plan folder on a small tmpfs of its own (needs mount(2): exit 77, skipped, without it),
# full when the demonstration ends: the exporter keeps the plan, says so in its log and
# retries; once there is room the plan is written, and the exporter never stopped.
scenario_disk_full() {
  mkdir -p "$out/plans"
  mount -t tmpfs -o size=512k tmpfs "$out/plans" 2>/dev/null || { echo "SKIP: cannot mount a tmpfs (not root?)"; exit 77; }
  trap 'umount "$out/plans" 2>/dev/null || true; chain_cleanup' EXIT
  chain_model
  chain_demo "$out/a.csv" "B.v0/A.e2;B.e0/A.e2;B.v1/A.e2" 41
  start_exporter "$out/plans" exporter
  start_estimator estimator
  dd if=/dev/zero of="$out/plans/filler" bs=4k 2> /dev/null || true   # until ENOSPC
  note "the plan folder is full: $(df -h "$out/plans" | tail -1)"
  run_driver "$out/a.csv" driver_a
  wait_for "$out/exporter.err" 'kept in memory, retried in' 20 ||
    fail "the exporter did not report the plan it could not write: $(tail -3 "$out/exporter.err")"
  grep -m1 'kept in memory' "$out/exporter.err"
  [ -z "$(plans_of "$out/exporter.out")" ] || fail "a plan was written into a full folder?"
  kill -0 "$exporter_pid" || fail "the exporter died on the full disk"
  rm -f "$out/plans/filler"
  note "room again: the next retry writes it"
  wait_for "$out/exporter.out" '^plan: ' 60 || fail "the plan was not written once there was room: $(tail -3 "$out/exporter.err")"
  stop_all
  check_plans "$out/exporter.out"
  [ "$(summary_count "$out/exporter.err" "write errors")" -ge 1 ] || fail "no write error counted: $(tail -1 "$out/exporter.err")"
  echo "ok: a full disk kept the plan in memory; it was written when there was room"
}

case "$scenario" in
  disk-full) scenario_disk_full ;;
  end-after-long) scenario_end_after_long ;;
  estimator-crash) scenario_estimator_crash ;;
  exporter-restart) scenario_exporter_restart ;;
  *) fail "unknown scenario '$scenario'" ;;
esac
