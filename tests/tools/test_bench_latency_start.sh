#!/usr/bin/env bash
# cfid-bench-estimator-latency's start-up with an estimator that is slow to load its model
# (a wrapper that sleeps before it execs cfid-estimator) or that exits at start: every exit
# path joins the bench's LCM thread and ends the estimator it started (issue 13: a timeout at
# start ended in "terminate called without an active exception"). Real processes, udpm with
# ttl 0 on a port of its own.
set -euo pipefail
src=${CFID_SOURCE_DIR:?}
bin=${CFID_BIN:?}
out=$(mktemp -d /tmp/cfid_bench_latency_start_XXXXXX)
trap 'rm -rf "$out"' EXIT
cd "$src"
url="udpm://239.255.76.67:7704?ttl=0"
fail() { echo "FAIL: $*"; exit 1; }
"$bin/cfid" model build config/tasks/rect_corner_2d.yaml -o "$out/rect.cfm" --quiet > /dev/null
bench=("$bin/cfid-bench-estimator-latency" --model "$out/rect.cfm" --config config/estimator.yaml --lcm-url "$url")

# slow DELAY: an estimator that loads for DELAY s first (its pid file says which process it is)
slow() {
  cat > "$out/slow_$1.sh" <<SH
#!/bin/sh
echo \$\$ > "$out/slow_$1.pid"
sleep $1
exec "$bin/cfid-estimator" "\$@"
SH
  chmod +x "$out/slow_$1.sh"
}

# 1. Slower than --start-timeout: exit 1 with a message, not an abort; the estimator is gone.
slow 30
rc=0; "${bench[@]}" --estimator "$out/slow_30.sh" --start-timeout 1 --duration 1 > "$out/1.out" 2> "$out/1.err" || rc=$?
cat "$out/1.err"
[ "$rc" = 1 ] || fail "a start-up timeout: exit $rc, expected 1 ($(cat "$out/1.err"))"
grep -q 'no CF_MODEL within 1.0 s' "$out/1.err" || fail "no start-up timeout message"
grep -q 'terminate called' "$out/1.err" && fail "the bench aborted: a thread left joinable"
pid=$(cat "$out/slow_30.pid")
kill -0 "$pid" 2>/dev/null && fail "the slow estimator (pid $pid) outlived the bench"

# 2. An estimator that exits at start: exit 1, named.
printf '#!/bin/sh\nexit 3\n' > "$out/dead.sh"; chmod +x "$out/dead.sh"
rc=0; "${bench[@]}" --estimator "$out/dead.sh" --duration 1 > "$out/2.out" 2> "$out/2.err" || rc=$?
cat "$out/2.err"
[ "$rc" = 1 ] || fail "an estimator that exits at start: exit $rc, expected 1"
grep -q 'cfid-estimator exited at start (exit 3)' "$out/2.err" || fail "the early exit is not named"
grep -q 'terminate called' "$out/2.err" && fail "the bench aborted: a thread left joinable"

# 3. Slow (3 s) within --start-timeout: the run goes through.
slow 3
rc=0; "${bench[@]}" --estimator "$out/slow_3.sh" --start-timeout 60 --duration 1 --rate 200 > "$out/3.out" 2> "$out/3.err" || rc=$?
cat "$out/3.out"
[ "$rc" = 0 ] || fail "a slow start within the timeout: exit $rc ($(cat "$out/3.err"))"
grep -q '^beliefs received: ' "$out/3.out" || fail "no figures after a slow start"
echo "ok: start-up timeout and early exit end cleanly (exit 1, estimator gone); a slow start within the timeout runs"
