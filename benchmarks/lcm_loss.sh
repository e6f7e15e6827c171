#!/usr/bin/env bash
# FT_WRENCH loss over udpm on a busy machine (docs/results.md, "LCM loss under load"): the
# chain's simulated driver (cfid-ft-driver on the sim: transport, looping a 2D demonstration at
# 1 kHz) publishes to a cfid-estimator for DURATION seconds, recorded by lcm-logger; then
# lcm-logplayer plays the log's driver channels into a fresh estimator on another port. BUSY
# busy loops (`yes > /dev/null`, normal priority) run beside both. Prints the machine's load,
# the wrenches published, those lost per estimator (its own count: exit summary and
# CF_STATUS.wrenches_lost, checked against what was published and what arrived) and the share
# lost, against the target of 0.1 %.
#
#   benchmarks/lcm_loss.sh [--duration S=30] [--busy N=2] [--port P=7790] [--default-buffer]
#
#   --port P          the live chain on udpm port P (ttl 0), the replay on P+1
#   --default-buffer  URLs without recv_buf_size (the kernel's default socket buffer), to see
#                     what the 2 MiB of the processes' default URL buys
# Binaries from $CFID_BIN (default build/bin). Exit 0 when every count agrees with the
# measured loss (whether the target is met or not: the figures say), 1 when one disagrees.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
export CFID_SOURCE_DIR=$root
export CFID_BIN=${CFID_BIN:-$root/build/bin}
usage() { sed -n '2,17p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; }

duration=30 busy=2 port=7790 recv_buf="&recv_buf_size=2097152"
while [ $# -gt 0 ]; do
  case "$1" in
    --duration) duration=${2:?--duration needs a value}; shift 2 ;;
    --busy) busy=${2:?--busy needs a value}; shift 2 ;;
    --port) port=${2:?--port needs a value}; shift 2 ;;
    --default-buffer) recv_buf=""; shift ;;
    -h|--help) usage; exit 0 ;;
    *) echo "lcm_loss: unknown argument $1" >&2; usage >&2; exit 2 ;;
  esac
done
[[ "$duration" =~ ^[0-9]+(\.[0-9]+)?$ ]] || { echo "lcm_loss: --duration must be a number of seconds, not '$duration'" >&2; exit 2; }
[[ "$busy" =~ ^[0-9]+$ ]] || { echo "lcm_loss: --busy must be a count, not '$busy'" >&2; exit 2; }
[[ "$port" =~ ^[0-9]+$ ]] && [ "$port" -ge 1024 ] && [ "$port" -le 65534 ] ||
  { echo "lcm_loss: --port must be 1024..65534, not '$port'" >&2; exit 2; }
for b in cfid cfid-ft-driver cfid-estimator; do
  [ -x "$CFID_BIN/$b" ] || { echo "lcm_loss: $CFID_BIN/$b is missing (build it, or set CFID_BIN)" >&2; exit 2; }
done
for t in lcm-logger lcm-logplayer; do
  command -v "$t" > /dev/null || { echo "lcm_loss: $t is missing (Debian package liblcm-bin)" >&2; exit 2; }
done

# shellcheck source=../tests/chain/chain_lib.sh
source "$root/tests/chain/chain_lib.sh"
chain_init lcm_loss "$port"
live_url="$url$recv_buf"
replay_url="udpm://239.255.76.67:$((port + 1))?ttl=0$recv_buf"

chain_model
chain_demo "$out/demo.csv" "B.v0/A.e2;B.e0/A.e2;B.v1/A.e2;B.v0/A.e3 + B.v1/A.e2;B.e0/A.e2 + B.e3/A.e3" 7
sed 's/^  loop: false .*/  loop: true/' config/ft_driver.yaml > "$out/ft_driver_loop.yaml"
grep -q '^  loop: true' "$out/ft_driver_loop.yaml" || fail "config/ft_driver.yaml has no 'sim: loop: false' line to turn on"

for ((i = 0; i < busy; i++)); do
  yes > /dev/null & children+=("$!")
done
echo "nproc $(nproc), $busy busy loops; load before: $(cut -d' ' -f1-3 /proc/loadavg)"

note "live: driver -> estimator on $live_url for $duration s"
start_logger "$out/live.lcmlog" "$live_url"; live_logger=$logger_pid
start_estimator live_estimator "$live_url"; live_estimator=$estimator_pid
"$CFID_BIN/cfid-ft-driver" --config "$out/ft_driver_loop.yaml" --transport "sim:$out/demo.csv" \
  --lcm-url "$live_url" --duration "$duration" > "$out/live_driver.out" 2> "$out/live_driver.err" ||
  fail "cfid-ft-driver: $(tail -3 "$out/live_driver.err")"
load_live=$(cut -d' ' -f1-3 /proc/loadavg)
sleep 1.0
stop_child "$live_estimator" TERM || fail "live cfid-estimator exit $?: $(tail -3 "$out/live_estimator.err")"
stop_child "$live_logger" INT || true
samples=$(sed -n 's/.* after \([0-9][0-9]*\) samples.*/\1/p' "$out/live_driver.err" | tail -1)
[ -n "$samples" ] || fail "no sample count in the driver's summary: $(tail -3 "$out/live_driver.err")"

note "replay: lcm-logplayer (FT_WRENCH/FT_RAW/FT_STATUS of the live log) -> fresh estimator on $replay_url"
start_logger "$out/replay.lcmlog" "$replay_url"; replay_logger=$logger_pid
start_estimator replay_estimator "$replay_url"; replay_estimator=$estimator_pid
sleep 0.5
lcm-logplayer --lcm-url="$replay_url" -e '^FT_(WRENCH|RAW|STATUS)$' "$out/live.lcmlog" \
  > "$out/logplayer.out" 2>&1 || fail "lcm-logplayer: $(cat "$out/logplayer.out")"
load_replay=$(cut -d' ' -f1-3 /proc/loadavg)
sleep 1.0
stop_child "$replay_estimator" TERM || fail "replay cfid-estimator exit $?: $(tail -3 "$out/replay_estimator.err")"
stop_child "$replay_logger" INT || true

"$py" "$here/chain_lcm.py" dump "$out/live.lcmlog" --channel FT_WRENCH > "$out/live_wrench.jsonl"
"$py" "$here/chain_lcm.py" dump "$out/live.lcmlog" --channel CF_STATUS > "$out/live_status.jsonl"
"$py" "$here/chain_lcm.py" dump "$out/replay.lcmlog" --channel CF_STATUS > "$out/replay_status.jsonl"
agree=1
"$py" "$here/wrench_loss.py" live --summary "$out/live_estimator.out" \
  --published-log "$out/live_wrench.jsonl" --published-upto "$samples" \
  --status-log "$out/live_status.jsonl" --max-share 1 | tee "$out/live_loss.txt" || agree=0
"$py" "$here/wrench_loss.py" replay --summary "$out/replay_estimator.out" \
  --published-log "$out/live_wrench.jsonl" \
  --status-log "$out/replay_status.jsonl" --max-share 1 | tee "$out/replay_loss.txt" || agree=0
logged=$(wc -l < "$out/live_wrench.jsonl")

echo
echo "== lcm_loss: ${duration} s each, $busy busy loops, nproc $(nproc), URL option '${recv_buf#&}'"
echo "load average (1, 5, 15 min) at the end of the live run: $load_live; of the replay: $load_replay"
echo "live:   $samples samples by the driver, $logged FT_WRENCH in the live log (lcm-logger)"
for run in live replay; do
  sed -n "s/^loss $run published=\([0-9]*\) lost=\([0-9]*\) counted=\([0-9]*\) unpublished=\([0-9]*\) share=\([0-9.]*\)$/\1 \2 \3 \4 \5/p" \
    "$out/${run}_loss.txt" | awk -v run="$run" '{
      printf "%-7s %d wrenches published, %d lost (the estimator counted %d, %d of them never in what was played), %.3f %% lost: %s\n",
             run ":", $1, $2, $3, $4, 100 * $5, ($5 <= 0.001 ? "within the 0.1 % target" : "ABOVE the 0.1 % target") }'
done
[ "$agree" = 1 ] || fail "an estimator's count of lost wrenches disagrees with the measured loss (above)"
