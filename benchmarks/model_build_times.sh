#!/usr/bin/env bash
# Model build times and sizes per task (targets: a 3D task of ~200 CFs in 20 s on 2 cores, 2D
# in 10 s, model files within 15 MB): builds each task RUNS times (default 1; 3 for a median) and
# prints per task the median wall time and its ratio to the target, the median CPU time (all
# threads: on a shared machine the wall time follows the load, the CPU time much less), the
# per-stage wall times of the median run (enumeration; voxmap-pointshell contacts: the voxel
# map and the contacts; wrench cones; similarity), the file size and its ratio to 15 MB.
#   benchmarks/model_build_times.sh [RUNS] [TASK.yaml ...]
# Binaries from $CFID_BIN (default build/bin). No model cache is used.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
bin=${CFID_BIN:-build/bin}
runs=${1:-1}
shift || true
tasks=("$@")
[ ${#tasks[@]} -gt 0 ] || tasks=(config/tasks/rect_corner_2d.yaml config/tasks/block_corner_3d.yaml config/tasks/peg_hole_3d.yaml)
out=$(mktemp -d /tmp/cfid_build_times_XXXXXX)
trap 'rm -rf "$out"' EXIT
echo "machine: $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg); commit $(git rev-parse --short HEAD 2>/dev/null || echo ?); $(date -u +%Y-%m-%dT%H:%MZ)"
printf '%-22s %4s %5s %8s %6s %6s %8s %8s %8s %8s %8s %7s %6s\n' task CFs edges "median s" target ratio "cpu s" enum vps cones similar MB ratio
# The wall seconds in a stage line's parentheses: "(12.53 s, cpu 12.40 s)" -> 12.53; the
# similarity line adds its parts: "(force 1.8 s, hulls 20.1 s, pairs 30.2 s, cpu ...)".
stage_s() {
  local line
  line=$(grep -E "^$1: " "$2" | tail -1 || true)
  [ -n "$line" ] || { echo 0; return; }
  [[ "$line" != *"not computed"* ]] || { echo 0; return; }  # 3D by default: --similarity off
  if [ "$1" = similarity ]; then
    echo "$line" | sed -E 's/.*\(force ([0-9.]+) s, hulls ([0-9.]+) s, pairs ([0-9.]+) s.*/\1 \2 \3/' |
      awk '{print $1 + $2 + $3}'
  else
    echo "$line" | sed -E 's/.*\(([0-9.]+) s[,)].*/\1/'
  fi
}
for task in "${tasks[@]}"; do
  name=$(basename "$task" .yaml)
  case "$task" in */physics-dev*/*) name="$(basename "$(dirname "$task")")/$name" ;; esac
  target=20
  grep -q '^dim: *2' "$task" && target=10
  rows=()
  for ((r = 0; r < runs; ++r)); do
    log="$out/run$r.log"
    start=$(date +%s.%N)
    /usr/bin/time -f 'cputime %U %S' "$bin/cfid" model build "$task" -o "$out/m.cfm" > "$log" 2> "$out/run$r.err" ||
      { cat "$out/run$r.err" >&2; exit 1; }
    end=$(date +%s.%N)
    wall=$(echo "$end - $start" | bc -l)
    cpu=$(sed -n 's/^cputime \([0-9.]*\) \([0-9.]*\)$/\1 \2/p' "$out/run$r.err" | awk '{print $1 + $2}')
    mb=$(stat -c %s "$out/m.cfm" | awk '{printf "%.2f", $1 / 1e6}')
    vps=$(echo "$(stage_s voxmap "$log") + $(stage_s contacts "$log")" | bc -l)
    rows+=("$wall $cpu $(stage_s enumerate "$log") $vps $(stage_s cones "$log") $(stage_s similarity "$log") $mb $r")
  done
  # The median run by wall time (the lower middle one for an even count).
  med=$(printf '%s\n' "${rows[@]}" | sort -g | awk '{a[NR]=$0} END {print a[int((NR+1)/2)]}')
  read -r wall cpu enum vps cones sim mb r <<< "$med"
  cfs=$(sed -n 's/^enumerate: \([0-9]*\) CFs.*/\1/p' "$out/run$r.log")
  edges=$(sed -n 's/^enumerate: [0-9]* CFs, \([0-9]*\) edges.*/\1/p' "$out/run$r.log")
  printf '%-22s %4s %5s %8.2f %6s %6.2f %8.2f %8.2f %8.2f %8.2f %8.2f %7.2f %6.2f\n' "$name" "$cfs" "$edges" \
    "$wall" "$target" "$(echo "$wall / $target" | bc -l)" "$cpu" "$enum" "$vps" "$cones" "$sim" "$mb" \
    "$(echo "$mb / 15" | bc -l)"
done
