#!/usr/bin/env bash
# Runs the chain once on built binaries (scripts/demo.sh builds first). Used by the main job
# and by the chain tests.
#   scripts/run_chain.sh [TASK] [--sequence "CF;CF;..."] [--out DIR] [--seed N] [--quiet] [--motion]
# --motion: B's pose too, as a robot would give it (cfid robot-state -> ROBOT_STATE -> the
# driver's OBJECT_POSE -> the estimator's motion witness).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
root=$PWD
bin=${CFID_BIN:-$root/build/bin}   # CFID_BIN: the binaries of another build (the tests)
task=config/tasks/rect_corner_2d.yaml
sequence=""
out=out
seed=1
quiet=0
motion=0
while [ $# -gt 0 ]; do
  case "$1" in
    --sequence) sequence=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --seed) seed=$2; shift 2 ;;
    --quiet) quiet=1; shift ;;
    --motion) motion=1; shift ;;
    -h|--help) sed -n '2,7p' "$0"; exit 0 ;;
    -*) echo "run_chain: unknown option $1" >&2; exit 2 ;;
    *) task=$1; shift ;;
  esac
done
[ -f "$task" ] || { echo "run_chain: $task: no such task file" >&2; exit 2; }
name=$(basename "$task" .yaml)
mkdir -p "$out"
out=$(cd "$out" && pwd)
url=${CFID_LCM_URL:-udpm://239.255.76.67:7690?ttl=0}
say() { [ "$quiet" = 1 ] || echo "$@"; }

# A sequence of the paper's kind (Fig. 7: five CFs ending in the goal) per bundled task.
if [ -z "$sequence" ]; then
  case "$name" in
    rect_corner_2d) sequence="B.v0/A.e2;B.e0/A.e2;B.v1/A.e2;B.v0/A.e3 + B.v1/A.e2;B.e0/A.e2 + B.e3/A.e3" ;;
    block_corner_3d) sequence="B.v0/A.f6;B.e0_1/A.f6;B.f0/A.f6;B.f0/A.f6 + B.f5/A.f7;B.f0/A.f6 + B.f2/A.f8 + B.f5/A.f7" ;;
    *) echo "run_chain: give --sequence for task $name" >&2; exit 2 ;;
  esac
fi

say "== model: $task"
# CFID_MODEL_CACHE: reuse the model cache (the tests share build/cache with the filter's).
"$bin/cfid" model build "$task" -o "$out/$name.cfm" $([ "$quiet" = 1 ] && echo --quiet) \
  ${CFID_MODEL_CACHE:+--cache-dir "$CFID_MODEL_CACHE"}
# The graph picture is a nicety: graphviz takes minutes on the 3D graphs (2000 edges).
timeout 20 "$bin/cfid" model show "$out/$name.cfm" --png "$out/${name}_graph.png" >/dev/null 2>&1 || true

say "== demonstration: $sequence"
driver_config=config/ft_driver.yaml
motion_args=()
if [ "$motion" = 1 ]; then
  # B's pose in a base frame beside the wrench; the driver publishes it as OBJECT_POSE.
  motion_args=(--motion-out "$out/demo.motion.csv")
  driver_config=$out/ft_driver_motion.yaml
  sed 's/^publish_object_pose: false$/publish_object_pose: true/' config/ft_driver.yaml > "$driver_config"
fi
"$bin/cfid" simulate --model "$out/$name.cfm" --sequence "$sequence" --seed "$seed" \
  --out "$out/demo.csv" --labels "$out/demo.labels.csv" "${motion_args[@]}" >/dev/null

pids=()
cleanup() { for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done; }
trap cleanup EXIT

rm -rf "$out/plans" "$out/run.lcmlog" "$out/offline_plan.yaml" "$out/belief.png"
say "== chain over LCM ($url)"
lcm-logger --lcm-url="$url" -q "$out/run.lcmlog" & logger=$!; pids+=($logger)
"$bin/cfid-exporter" --model "$out/$name.cfm" --out-dir "$out/plans" --end-after 0.5 --lcm-url "$url" \
  --quiet > "$out/exporter.out" 2> "$out/exporter.err" & exporter=$!; pids+=($exporter)
"$bin/cfid-estimator" --model "$out/$name.cfm" --config config/estimator.yaml --lcm-url "$url" \
  > "$out/estimator.out" 2> "$out/estimator.err" & estimator=$!; pids+=($estimator)
# Subscribers up before the sensor starts: the estimator says "running on" once its filter is
# set up (well under a second in 2D, tens of seconds for a 3D model on a loaded machine).
for ((i = 0; i < 1200; ++i)); do
  grep -q 'running on' "$out/estimator.out" 2>/dev/null && break
  kill -0 "$estimator" 2>/dev/null || { echo "run_chain: cfid-estimator failed to start:" >&2; tail "$out/estimator.err" >&2; exit 1; }
  sleep 0.25
done
grep -q 'running on' "$out/estimator.out" || { echo "run_chain: cfid-estimator did not start within 300 s" >&2; exit 1; }
sleep 0.5
if [ "$motion" = 1 ]; then
  # The robot's flange state from the motion file, as the robot stack would publish it.
  "$bin/cfid" robot-state --motion "$out/demo.motion.csv" --driver-config "$driver_config" \
    --lcm-url "$url" > "$out/robot_state.out" 2>&1 & robot_state=$!; pids+=($robot_state)
fi
"$bin/cfid-ft-driver" --config "$driver_config" --transport "sim:$out/demo.csv" --lcm-url "$url" \
  > "$out/driver.out" 2> "$out/driver.err"
sleep 1.0   # the last samples through the estimator
kill -TERM "$estimator" 2>/dev/null || true; wait "$estimator" || { echo "run_chain: cfid-estimator failed:" >&2; tail "$out/estimator.err" >&2; exit 1; }
sleep 0.5   # the final CF_PATH reaches the exporter
kill -TERM "$exporter" 2>/dev/null || true; wait "$exporter" || { echo "run_chain: cfid-exporter failed:" >&2; tail "$out/exporter.err" >&2; exit 1; }
kill -INT "$logger"; wait "$logger" || true
trap - EXIT

plan=$(sed -n 's/^plan: //p' "$out/exporter.out" | tail -1)
[ -n "$plan" ] && [ -f "$plan" ] || { echo "run_chain: no plan was written" >&2; cat "$out/exporter.err" >&2; exit 1; }
cp "$plan" "$out/plan.yaml"
check=$("$bin/cfid" plan check "$out/plan.yaml" --model "$out/$name.cfm" 2>&1) || true
# The picture: the recorded wrenches through the same filter and decoder as the live
# estimator (so it shows what the chain saw). A log's times count from its first event, the
# labels from the demonstration's start: the first contact of each lines them up.
identify=("$bin/cfid" identify --model "$out/$name.cfm" --demo "$out/run.lcmlog"
          --plan "$out/offline_plan.yaml" --config config/estimator.yaml --decoder fixed-lag)
"${identify[@]}" >/dev/null 2>"$out/identify.err" || true
first_log=$(sed -n 's/^ *t_start: //p' "$out/offline_plan.yaml" 2>/dev/null | sed -n 1p || true)
first_truth=$(sed -n 's/^ *"t_start": \([0-9.eE+-]*\).*/\1/p' "$out/demo.truth.json" | sed -n 1p)
shift_s=$(awk -v a="$first_log" -v b="$first_truth" 'BEGIN { printf "%.6f", (a == "" || b == "") ? 0 : a - b }')
"${identify[@]}" --plot "$out/belief.png" --labels "$out/demo.labels.csv" --label-shift "$shift_s" \
  >/dev/null 2>"$out/identify.err" ||
  say "(no belief plot: $(tail -1 "$out/identify.err"); scripts/setup.sh installs matplotlib)"

identified=$(sed -n 's/^  - cf: "\(.*\)"$/\1/p; s/^  - cf: \(.*\)$/\1/p' "$out/plan.yaml" | paste -sd';' -)
echo "demonstrated: $sequence"
echo "identified:   $identified"
echo "plan:         $out/plan.yaml"
echo "pictures:     $out/belief.png, $out/${name}_graph.png"
echo "plan check:   $(echo "$check" | head -3)"
echo "LCM log:      $out/run.lcmlog (replay: lcm-logplayer --lcm-url='$url' $out/run.lcmlog)"
[ "$identified" = "$sequence" ] && echo "result:       the chain identified the demonstrated sequence" \
  || echo "result:       identified sequence differs from the demonstrated one"
