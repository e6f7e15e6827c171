#!/usr/bin/env bash
# Shows that the working tree behaves as BASE does: the same model files (and hashes) from the
# bundled tasks, the same simulated demonstrations, byte-identical plans (but for `created:`)
# and beliefs from `cfid identify` with every decoder, the same `cfid eval` table, and the
# CTest list of both builds side by side.
#   scripts/check_behaviour.sh BASE [--base-bin DIR] [--tasks "rect_corner_2d block_corner_3d"]
#                              [--particles N]
# BASE (a commit) is exported and its `cfid` built into build-base/ unless --base-bin names
# the bin/ folder of a build of it. The working tree's binaries are build/bin (scripts/setup.sh).
# Exit 0 when everything compared is the same, 1 otherwise.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
root=$PWD
base=""
base_bin=""
tasks="rect_corner_2d block_corner_3d peg_hole_3d"
particles=2000
while [ $# -gt 0 ]; do
  case "$1" in
    --base-bin) base_bin=$2; shift 2 ;;
    --tasks) tasks=$2; shift 2 ;;
    --particles) particles=$2; shift 2 ;;
    -h|--help) sed -n '2,10p' "$0"; exit 0 ;;
    -*) echo "check_behaviour: unknown option $1" >&2; exit 2 ;;
    *) base=$1; shift ;;
  esac
done
[ -n "$base" ] || { echo "usage: scripts/check_behaviour.sh BASE [--base-bin DIR]" >&2; exit 2; }
head_bin=$root/build/bin
[ -x "$head_bin/cfid" ] || { echo "check_behaviour: no $head_bin/cfid: run scripts/setup.sh" >&2; exit 2; }

work=$root/build-base
if [ -z "$base_bin" ]; then
  echo "== building $base's cfid into $work/build"
  rm -rf "$work/src"
  mkdir -p "$work/src"
  git archive "$base" | tar -x -C "$work/src"
  cmake -S "$work/src" -B "$work/build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
  cmake --build "$work/build" --target cfid -j 2 >/dev/null
  base_bin=$work/build/bin
fi
out=$work/check
rm -rf "$out"
mkdir -p "$out/base" "$out/head"
same=0
differ=0
compare() {  # compare WHAT FILE_BASE FILE_HEAD
  if cmp -s "$2" "$3"; then
    echo "same     $1"
    same=$((same + 1))
  else
    echo "DIFFERS  $1 ($2 vs $3)"
    differ=$((differ + 1))
  fi
}
no_created() { grep -v '^created: ' "$1" > "$1.nocreated"; }

# Simulated sequences through each task's graph, as scripts/run_chain.sh uses them.
sequence_of() {
  case "$1" in
    rect_corner_2d) echo "B.v0/A.e2;B.e0/A.e2;B.v1/A.e2;B.v0/A.e3 + B.v1/A.e2;B.e0/A.e2 + B.e3/A.e3" ;;
    block_corner_3d) echo "B.v0/A.f6;B.e0_1/A.f6;B.f0/A.f6;B.f0/A.f6 + B.f5/A.f7;B.f0/A.f6 + B.f2/A.f8 + B.f5/A.f7" ;;
    *) echo "" ;;
  esac
}

for task in $tasks; do
  echo "== $task"
  for side in base head; do
    bin=$base_bin
    [ "$side" = head ] && bin=$head_bin
    d=$out/$side
    "$bin/cfid" model build "config/tasks/$task.yaml" -o "$d/$task.cfm" --quiet > "$d/$task.build.txt"
    "$bin/cfid" model show "$d/$task.cfm" --json > "$d/$task.json"
    grep -m1 '"hash"' "$d/$task.json" > "$d/$task.hash"
  done
  compare "$task: model file" "$out/base/$task.cfm" "$out/head/$task.cfm"
  compare "$task: model hash $(sed 's/.*"hash": "\([0-9a-f]\{12\}\).*/\1/' "$out/head/$task.hash")..." \
    "$out/base/$task.hash" "$out/head/$task.hash"
  seq=$(sequence_of "$task")
  model=$out/base/$task.cfm  # both sides identify on the same model file
  for side in base head; do
    bin=$base_bin
    [ "$side" = head ] && bin=$head_bin
    d=$out/$side
    if [ -n "$seq" ]; then
      "$bin/cfid" simulate --model "$model" --sequence "$seq" --seed 1 --out "$d/$task.demo.csv" >/dev/null
    else
      "$bin/cfid" simulate --model "$model" --random 1 --seed 1 --out "$d/walk.csv" >/dev/null
      for ext in csv labels.csv truth.json; do mv "$d/walk_000.$ext" "$d/$task.demo.$ext"; done
    fi
  done
  compare "$task: simulated demonstration" "$out/base/$task.demo.csv" "$out/head/$task.demo.csv"
  compare "$task: its labels" "$out/base/$task.demo.labels.csv" "$out/head/$task.demo.labels.csv"
  compare "$task: its truth.json" "$out/base/$task.demo.truth.json" "$out/head/$task.demo.truth.json"
  for decoder in paper viterbi fixed-lag; do
    for side in base head; do
      bin=$base_bin
      [ "$side" = head ] && bin=$head_bin
      d=$out/$side
      "$bin/cfid" identify --model "$model" --demo "$out/base/$task.demo.csv" \
        --labels "$out/base/$task.demo.labels.csv" --config config/estimator.yaml \
        --particles "$particles" --decoder "$decoder" --plan "$d/$task.$decoder.plan.yaml" \
        --beliefs "$d/$task.$decoder.beliefs.csv" > "$d/$task.$decoder.out.txt" 2>/dev/null
      no_created "$d/$task.$decoder.plan.yaml"
      grep -v '^plan: \|^beliefs: ' "$d/$task.$decoder.out.txt" > "$d/$task.$decoder.out.txt.cut"
    done
    compare "$task: plan ($decoder, all but created:)" \
      "$out/base/$task.$decoder.plan.yaml.nocreated" "$out/head/$task.$decoder.plan.yaml.nocreated"
    compare "$task: beliefs ($decoder)" \
      "$out/base/$task.$decoder.beliefs.csv" "$out/head/$task.$decoder.beliefs.csv"
    compare "$task: identify's report ($decoder)" \
      "$out/base/$task.$decoder.out.txt.cut" "$out/head/$task.$decoder.out.txt.cut"
  done
done

echo "== cfid eval over three simulated walks of rect_corner_2d"
mkdir -p "$out/demos"
"$base_bin/cfid" model build config/tasks/rect_corner_2d.yaml -o "$out/demos.cfm" --quiet >/dev/null
"$base_bin/cfid" simulate --model "$out/demos.cfm" --random 3 --seed 5 --out "$out/demos/demo.csv" >/dev/null
for side in base head; do
  bin=$base_bin
  [ "$side" = head ] && bin=$head_bin
  "$bin/cfid" eval --model "$out/demos.cfm" --demos "$out/demos" --config config/estimator.yaml \
    --particles "$particles" --verbose > "$out/$side/eval.txt" 2>/dev/null
done
compare "cfid eval table" "$out/base/eval.txt" "$out/head/eval.txt"

echo "== CTest lists (base: $work/build or beside --base-bin; head: build/)"
list() { (cd "$1" && ctest -N 2>/dev/null | sed -n 's/^ *Test *#[0-9]*: //p' | sort); }
base_build=$(dirname "$base_bin")
if [ -f "$base_build/CTestTestfile.cmake" ]; then
  list "$base_build" > "$out/base/ctest.txt"
  list "$root/build" > "$out/head/ctest.txt"
  echo "$(wc -l < "$out/base/ctest.txt") tests in base, $(wc -l < "$out/head/ctest.txt") in head; renamed or new:"
  diff "$out/base/ctest.txt" "$out/head/ctest.txt" | sed -n 's/^[<>]/  &/p' || true
fi

echo "== $same the same, $differ different (outputs in $out)"
[ "$differ" = 0 ]
