# Shared by the chain fault and replay tests (sourced): start and stop the chain's real
# processes over LCM on a test's own udpm port (ttl 0), wait for what they print, and clean
# up every child on exit. Needs CFID_SOURCE_DIR and CFID_BIN (set by CTest).
#   chain_init NAME PORT        work dir in $out, $url, the EXIT trap
#   chain_model [TASK]          $model (.cfm) and $model_hash
#   chain_demo CSV SEQUENCE SEED
#   start_logger LOG [URL]      -> $logger_pid
#   start_exporter DIR TAG [URL] [extra args]   -> $exporter_pid, output in $out/TAG.{out,err}
#                               (--end-after $end_after, default 0.5 s)
#   start_estimator TAG [URL] [MODEL]           -> $estimator_pid, output in $out/TAG.{out,err}
#   run_driver CSV TAG [URL] [CONFIG]           the simulated sensor on CSV, in the foreground
#   stop_child PID SIGNAL [TIMEOUT]             signal, wait, return its exit status
#   summary_count FILE WORDS    the number before WORDS in a process's exit summary
#   json_field FILE KEY ...     a value of a JSON file
set -euo pipefail
src=${CFID_SOURCE_DIR:?set by CTest}
bin=${CFID_BIN:?set by CTest}
here=$src/tests/chain
if [ -x "$src/.venv/bin/python" ]; then py=$src/.venv/bin/python; else py=python3; fi
children=()
keep_out=${CFID_KEEP_TEST_OUTPUT:-0}

fail() { echo "FAIL: $*"; exit 1; }
note() { echo "-- $*"; }
now() { date +%s.%N; }

chain_cleanup() {
  local p
  for p in "${children[@]:-}"; do
    [ -n "$p" ] && kill -KILL "$p" 2>/dev/null || true
  done
  wait 2>/dev/null || true
  if [ "$keep_out" = 1 ]; then echo "(output kept in $out)"; else rm -rf "$out"; fi
}

chain_init() {
  local name=$1 port=$2
  out=$(mktemp -d "/tmp/cfid_${name}_XXXXXX")
  # The processes' own default buffer (common/cli/process_main.h), for lcm-logger too: a busy
  # machine must not make the recording lose what the processes received.
  url="udpm://239.255.76.67:${port}?ttl=0&recv_buf_size=2097152"
  trap chain_cleanup EXIT
  cd "$src"
}

chain_model() {
  local task=${1:-config/tasks/rect_corner_2d.yaml}
  model=$out/$(basename "$task" .yaml).cfm
  "$bin/cfid" model build "$task" -o "$model" --quiet > "$out/model_build.txt"
  model_hash=$(sed -n 's/.*hash \([0-9a-f]\{64\}\).*/\1/p' "$out/model_build.txt")
  [ -n "$model_hash" ] || fail "no model hash in: $(cat "$out/model_build.txt")"
}

chain_demo() {
  local csv=$1 sequence=$2 seed=$3
  "$bin/cfid" simulate --model "$model" --sequence "$sequence" --seed "$seed" --out "$csv" \
    --labels "${csv%.csv}.labels.csv" > /dev/null
}

start_logger() {
  local log=$1 u=${2:-$url}
  lcm-logger --lcm-url="$u" -q "$log" > "$log.logger.txt" 2>&1 & logger_pid=$!
  children+=("$logger_pid")
}

start_exporter() {
  local dir=$1 tag=$2 u=${3:-$url}
  shift $(( $# < 3 ? $# : 3 ))
  "$bin/cfid-exporter" --model "$model" --out-dir "$dir" --end-after "${end_after:-0.5}" --lcm-url "$u" "$@" \
    > "$out/$tag.out" 2> "$out/$tag.err" & exporter_pid=$!
  children+=("$exporter_pid")
  wait_for "$out/$tag.err" '^cfid-exporter: model ' 20 || fail "$tag did not start: $(cat "$out/$tag.err")"
}

start_estimator() {
  local tag=$1 u=${2:-$url} m=${3:-$model}
  "$bin/cfid-estimator" --model "$m" --config config/estimator.yaml --lcm-url "$u" \
    > "$out/$tag.out" 2> "$out/$tag.err" & estimator_pid=$!
  children+=("$estimator_pid")
  wait_for "$out/$tag.out" ': running on ' 30 || fail "$tag did not start: $(cat "$out/$tag.out" "$out/$tag.err")"
}

run_driver() {
  local csv=$1 tag=$2 u=${3:-$url} config=${4:-config/ft_driver.yaml}
  "$bin/cfid-ft-driver" --config "$config" --transport "sim:$csv" --lcm-url "$u" \
    > "$out/$tag.out" 2> "$out/$tag.err" || fail "$tag failed: $(tail -5 "$out/$tag.err")"
}

# wait_for FILE REGEX TIMEOUT_S: polls until a line of FILE matches (0) or the time is up (1).
wait_for() {
  local file=$1 regex=$2 timeout=$3
  local deadline=$(( $(date +%s) + timeout ))
  while [ "$(date +%s)" -le "$deadline" ]; do
    grep -q -E -- "$regex" "$file" 2>/dev/null && return 0
    sleep 0.05
  done
  return 1
}

# stop_child PID SIGNAL [TIMEOUT_S]: sends SIGNAL, waits (SIGKILL after TIMEOUT_S, status 124),
# prints nothing and returns the child's exit status.
stop_child() {
  local pid=$1 sig=$2 timeout=${3:-30} rc=0 i
  kill "-$sig" "$pid" 2>/dev/null || true
  for ((i = 0; i < timeout * 20; i++)); do
    kill -0 "$pid" 2>/dev/null || break
    # A zombie still answers kill -0; `wait` reaps it below.
    [ "$(ps -o stat= -p "$pid" 2>/dev/null | cut -c1)" = Z ] && break
    sleep 0.05
  done
  if kill -0 "$pid" 2>/dev/null && [ "$(ps -o stat= -p "$pid" 2>/dev/null | cut -c1)" != Z ]; then
    kill -KILL "$pid" 2>/dev/null || true
    wait "$pid" 2>/dev/null || true
    return 124
  fi
  wait "$pid" || rc=$?
  return "$rc"
}

# The CF names of a plan's steps, one per line.
plan_cfs() { sed -n 's/^  - cf: "\(.*\)"$/\1/p; s/^  - cf: \([^"].*\)$/\1/p' "$1"; }

# plan_times PLAN: "t_start t_end" of each step, one per line (the format's 4-space keys).
plan_times() {
  awk '/^  - cf:/ {s=""; e=""} /^    t_start:/ {s=$2} /^    t_end:/ {e=$2; print s, e}' "$1"
}

# plan_spans PLAN: "t_start t_end [gap0 gap1 ...]" of each step (`gaps: [[t0, t1], ...]`
# lists the stretches without contact or input inside a step).
plan_spans() {
  awk 'function out() { if (s != "") print s, e g }
       /^  - cf:/ {out(); s=""; e=""; g=""}
       /^    t_start:/ {s=$2}
       /^    t_end:/ {e=$2}
       /^    gaps:/ {x=$0; sub(/^    gaps: */, "", x); gsub(/[][,]/, " ", x); g=" " x}
       END {out()}' "$1"
}

plan_check() {
  "$bin/cfid" plan check "$1" --model "${2:-$model}" > "$out/plan_check.txt" 2>&1 ||
    fail "plan check of $1: $(cat "$out/plan_check.txt")"
}

# The plans an exporter wrote (its "plan: PATH" lines).
plans_of() { sed -n 's/^plan: //p' "$1"; }

# summary_count FILE WORDS: the number before WORDS in the file's last summary line that has
# them ("... 12 undecodable, ...", "... 3 invalid (1 out of order, 0 implausible), ...").
summary_count() {
  sed -n "s/.*[ (]\([0-9][0-9]*\) $2[ ,)].*/\1/p; s/.*[ (]\([0-9][0-9]*\) $2\$/\1/p" "$1" | tail -1
}

json_field() { "$py" -c 'import json, sys
v = json.load(open(sys.argv[1]))
for k in sys.argv[2:]: v = v[k]
print(v)' "$@"; }
