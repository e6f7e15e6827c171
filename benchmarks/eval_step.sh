#!/usr/bin/env bash
# Identification on the step task (config/tasks/step_2d.yaml): 20 simulated demonstrations,
# five seeds each of four walks over the step, scored with `cfid eval` (docs/results.md).
#
#   benchmarks/eval_step.sh [--config estimator.yaml] [--out DIR] [--set "KEY=V ..."] [--motion]
#
#   --motion   each demonstration also gets B's pose in a robot's base frame (`cfid simulate
#              --motion-out`, A at a random pose), scored with `cfid eval --motion`
#
# Binaries from $CFID_BIN (default build/bin); work folder DIR (default build/eval_step).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
bin=${CFID_BIN:-$root/build/bin}
config=$root/config/estimator.yaml out=$root/build/eval_step set="" motion=0
while [ $# -gt 0 ]; do
  case "$1" in
    --config) config=${2:?--config needs a value}; shift 2 ;;
    --out) out=${2:?--out needs a value}; shift 2 ;;
    --set) set=${2:?--set needs a value}; shift 2 ;;
    --motion) motion=1; shift ;;
    -h|--help) sed -n '2,10p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "eval_step: unknown argument $1" >&2; exit 2 ;;
  esac
done
[ -x "$bin/cfid" ] || { echo "eval_step: $bin/cfid: not built" >&2; exit 2; }
mkdir -p "$out/demos"
"$bin/cfid" model build "$root/config/tasks/step_2d.yaml" -o "$out/step_2d.cfm" --quiet
seqs=("B.e0/A.e5;B.e0/A.e5 + B.e1/A.e4;B.v0/A.e5 + B.v1/A.e4;B.v0/A.e5;B.e0/A.v4 + B.v0/A.e5;B.e0/A.v4;B.e0/A.e3"
      "B.v1/A.e5;B.e0/A.e5;B.e0/A.e5 + B.e1/A.e4;B.v0/A.e5 + B.v1/A.e4;B.v0/A.e5;B.e0/A.v4 + B.v0/A.e5;B.e0/A.v4;B.e0/A.e3"
      "B.e0/A.e5;B.v0/A.e5;B.e0/A.v4 + B.v0/A.e5;B.e0/A.v4;B.e0/A.e3"
      "B.e0/A.e5;B.e0/A.e5 + B.e1/A.e4;B.e1/A.e4;B.e1/A.v4;none;B.e0/A.e3")
i=0
for seq in "${seqs[@]}"; do
  for k in 1 2 3 4 5; do
    demo=$out/demos/demo_$(printf %03d $i)
    extra=()
    [ "$motion" = 0 ] || extra=(--motion-out "$demo.motion.csv")
    "$bin/cfid" simulate --model "$out/step_2d.cfm" --sequence "$seq" --seed $((100 + i)) \
      --out "$demo.csv" "${extra[@]}" > /dev/null
    i=$((i + 1))
  done
done
args=(eval --model "$out/step_2d.cfm" --demos "$out/demos" --config "$config" --decoders viterbi,fixed-lag
      --jobs 2 --results "$out/results.csv")
[ -z "$set" ] || args+=(--set "$set")
[ "$motion" = 0 ] || args+=(--motion)
"$bin/cfid" "${args[@]}"
