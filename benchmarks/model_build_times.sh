#!/usr/bin/env bash
# Model build times per bundled task (issue: rect_corner_2d under 10 s, each 3D task under
# 2 minutes on 2 cores): builds each task RUNS times (default 1; 3 for a median) and prints
# the median wall time, the per-stage times of the last build, the graph size and the ratio
# to the target.
#   benchmarks/model_build_times.sh [RUNS] [TASK.yaml ...]
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
bin=${CFID_BIN:-build/bin}
runs=${1:-1}
shift || true
tasks=("$@")
[ ${#tasks[@]} -gt 0 ] || tasks=(config/tasks/rect_corner_2d.yaml config/tasks/block_corner_3d.yaml config/tasks/peg_hole_3d.yaml)
out=$(mktemp -d /tmp/cfid_build_times_XXXXXX)
trap 'rm -rf "$out"' EXIT
echo "machine: $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg)"
printf '%-18s %6s %6s %10s %8s %8s  %s\n' task CFs edges "median s" target ratio stages
for task in "${tasks[@]}"; do
  name=$(basename "$task" .yaml)
  target=120
  grep -q '^dim: *2' "$task" && target=10
  times=()
  for ((r = 0; r < runs; ++r)); do
    start=$(date +%s.%N)
    "$bin/cfid" model build "$task" -o "$out/$name.cfm" > "$out/$name.log" 2>&1
    end=$(date +%s.%N)
    times+=("$(echo "$end - $start" | bc -l)")
  done
  median=$(printf '%s\n' "${times[@]}" | sort -g | awk '{a[NR]=$1} END {print (NR % 2) ? a[(NR+1)/2] : (a[NR/2] + a[NR/2+1]) / 2}')
  cfs=$(sed -n 's/^enumerate: \([0-9]*\) CFs.*/\1/p' "$out/$name.log")
  edges=$(sed -n 's/^enumerate: [0-9]* CFs, \([0-9]*\) edges.*/\1/p' "$out/$name.log")
  stages=$(grep -oE '^[a-z]+: .*\(([^)]*s)\)$' "$out/$name.log" | sed -E 's/^([a-z]+): .*\((.*)\)$/\1 \2/' | paste -sd';' -)
  printf '%-18s %6s %6s %10.1f %8s %8.2f  %s\n' "$name" "$cfs" "$edges" "$median" "$target" \
    "$(echo "$median / $target" | bc -l)" "$stages"
done
