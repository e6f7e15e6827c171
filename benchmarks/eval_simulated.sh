#!/usr/bin/env bash
# Identification accuracy on simulated demonstrations (docs/results.md): builds the task's
# model (or reuses it), simulates N random walks through its CF graph, and scores every decoder
# with `cfid eval`.
#
#   benchmarks/eval_simulated.sh TASK.yaml [N=50] [SEED=1] [--model M.cfm] [--out DIR]
#                                [--config estimator.yaml] [--particles P] [--verbose]
#
#   --model M.cfm   use this model instead of building one (it must be TASK's model)
#   --out DIR       work folder (default build/eval_simulated/<task>): the model, a key file
#                   saying which task it was built from, and demos/ (demo_XXX.csv + labels)
#   --config, --particles, --verbose: passed to `cfid eval`
# Binaries from $CFID_BIN (default build/bin). The model in DIR is reused while the task file
# is byte-identical to the one it was built from; delete DIR/<task>.cfm to force a rebuild
# (after a change of the model builder, for example).
set -euo pipefail
# Paths given are relative to the caller's folder; the defaults to the repository.
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
bin=${CFID_BIN:-$root/build/bin}
usage() { sed -n '2,15p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; }

task="" n="" seed="" model="" out="" config=$root/config/estimator.yaml particles="" verbose=0
positional=()
while [ $# -gt 0 ]; do
  case "$1" in
    --model) model=${2:?--model needs a value}; shift 2 ;;
    --out) out=${2:?--out needs a value}; shift 2 ;;
    --config) config=${2:?--config needs a value}; shift 2 ;;
    --particles) particles=${2:?--particles needs a value}; shift 2 ;;
    --verbose) verbose=1; shift ;;
    -h|--help) usage; exit 0 ;;
    -*) echo "eval_simulated: unknown option $1" >&2; usage >&2; exit 2 ;;
    *) positional+=("$1"); shift ;;
  esac
done
[ ${#positional[@]} -ge 1 ] && [ ${#positional[@]} -le 3 ] || { usage >&2; exit 2; }
task=${positional[0]}
n=${positional[1]:-50}
seed=${positional[2]:-1}

# Everything is checked before anything slow runs.
[ -f "$task" ] || { echo "eval_simulated: $task: no such task file" >&2; exit 2; }
[[ "$n" =~ ^[0-9]+$ ]] && [ "$n" -ge 1 ] && [ "$n" -le 100000 ] ||
  { echo "eval_simulated: N: must be an integer in 1..100000, got '$n'" >&2; exit 2; }
[[ "$seed" =~ ^[0-9]+$ ]] || { echo "eval_simulated: SEED: must be a non-negative integer, got '$seed'" >&2; exit 2; }
[ -f "$config" ] || { echo "eval_simulated: --config $config: no such file" >&2; exit 2; }
[ -z "$model" ] || [ -f "$model" ] || { echo "eval_simulated: --model $model: no such file" >&2; exit 2; }
[ -z "$particles" ] || [[ "$particles" =~ ^[0-9]+$ ]] ||
  { echo "eval_simulated: --particles: must be a positive integer, got '$particles'" >&2; exit 2; }
for b in cfid; do
  [ -x "$bin/$b" ] || { echo "eval_simulated: $bin/$b: not built (ninja -C build $b, or set CFID_BIN)" >&2; exit 2; }
done

name=$(basename "$task" .yaml)
out=${out:-$root/build/eval_simulated/$name}
mkdir -p "$out"
out=$(cd "$out" && pwd)

now() { date +%s.%N; }
elapsed() { awk -v a="$1" -v b="$(now)" 'BEGIN { printf "%.1f s", b - a }'; }

echo "== eval_simulated: task $task, $n demonstrations, seed $seed"
echo "load: $(uptime | sed 's/.*load average/load average/')"

# The model: given, or reused while the task file is unchanged, or built once.
if [ -z "$model" ]; then
  model=$out/$name.cfm
  key="task-sha256 $(sha256sum < "$task" | cut -d' ' -f1)"
  if [ -f "$model" ] && [ -f "$model.key" ] && [ "$(cat "$model.key")" = "$key" ]; then
    echo "model: reusing $model (built from this task file)"
  else
    t0=$(now)
    rm -f "$model.key"
    "$bin/cfid" model build "$task" -o "$model" --quiet
    echo "$key" > "$model.key"
    echo "model: built $model in $(elapsed "$t0")"
  fi
else
  echo "model: $model (given)"
fi

# N random walks: `cfid simulate --random N` writes demo_000.csv ... with labels and truth.
demos=$out/demos
rm -rf "$demos"
mkdir -p "$demos"
t0=$(now)
"$bin/cfid" simulate --model "$model" --random "$n" --seed "$seed" --out "$demos/demo.csv" \
  --labels "$demos/demo.labels.csv" --truth "$demos/demo.truth.json" > "$out/simulate.log"
made=$(find "$demos" -maxdepth 1 -name 'demo_*.labels.csv' | wc -l)
[ "$made" -eq "$n" ] || { echo "eval_simulated: expected $n demonstrations, simulate made $made" >&2; exit 1; }
seconds=$(awk -F'[:,]' '{ split($2, a, " "); s += a[1] } END { printf "%.1f", s }' "$out/simulate.log")
echo "demos: $n in $demos ($seconds s of demonstration in all, simulated in $(elapsed "$t0"))"

# Score every decoder.
args=(--model "$model" --demos "$demos" --config "$config")
[ -z "$particles" ] || args+=(--particles "$particles")
[ "$verbose" = 0 ] || args+=(--verbose)
t0=$(now)
"$bin/cfid" eval "${args[@]}"
echo "eval: $(elapsed "$t0") (load: $(uptime | sed 's/.*load average: //'))"
