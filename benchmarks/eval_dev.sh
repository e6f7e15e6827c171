#!/usr/bin/env bash
# Identification accuracy on the physics development sets, cross-validated.
#
#   benchmarks/eval_dev.sh --data DIR [--grid "KEY=V1,V2 KEY=V1,V2 ..."] [--seeds "1 2 3 4 5"]
#                          [--sets "rect_corner_2d box_corner_3d"] [--decoders viterbi,...]
#                          [--folds 5] [--jobs 2] [--config estimator.yaml] [--out DIR]
#                          [--motion]
#
#   --data DIR    holds physics-dev-2/ (the cross-validation set) and physics-dev/ (the
#                 untouched second check), each with one folder per set
#   --grid        candidate settings: every combination of the listed values is one point;
#                 KEY is section.key of the estimator config (filter.x, decoder.y). Without a
#                 grid the config alone is scored. Decoder keys are scored on the same
#                 filter run (`cfid eval --decoder-grid`).
#   --seeds       filter seeds; each point's figure per demonstration is the mean over them
#   --motion      the robot's motion as a second witness (`cfid eval --motion`) on
#                 physics-dev-2, which has a motion file per demonstration; physics-dev has
#                 none, so its check runs on the wrench alone
#
# For every point, set and seed: `cfid eval --results` over physics-dev-2 (and physics-dev).
# Then, per set and decoder: benchmarks/cv.py picks the point on K-1 folds of physics-dev-2
# and scores the held-out fold (the cross-validated figure, and per demonstrated sequence);
# the point it picks on all of physics-dev-2 is then scored on physics-dev.
# Binaries from $CFID_BIN (default build/bin). Result CSVs stay in --out (default
# build/eval_dev).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
bin=${CFID_BIN:-$root/build/bin}
usage() { sed -n '2,24p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; }

data="" grid="" seeds="1 2 3 4 5" sets="rect_corner_2d box_corner_3d" decoders="viterbi"
folds=5 jobs=2 config=$root/config/estimator.yaml out=$root/build/eval_dev motion=0
while [ $# -gt 0 ]; do
  case "$1" in
    --data) data=${2:?--data needs a value}; shift 2 ;;
    --grid) grid=${2:?--grid needs a value}; shift 2 ;;
    --seeds) seeds=${2:?--seeds needs a value}; shift 2 ;;
    --sets) sets=${2:?--sets needs a value}; shift 2 ;;
    --decoders) decoders=${2:?--decoders needs a value}; shift 2 ;;
    --folds) folds=${2:?--folds needs a value}; shift 2 ;;
    --jobs) jobs=${2:?--jobs needs a value}; shift 2 ;;
    --config) config=${2:?--config needs a value}; shift 2 ;;
    --out) out=${2:?--out needs a value}; shift 2 ;;
    --motion) motion=1; shift ;;
    -h|--help) usage; exit 0 ;;
    *) echo "eval_dev: unknown argument $1" >&2; usage >&2; exit 2 ;;
  esac
done
[ -n "$data" ] || { echo "eval_dev: --data DIR is required (it holds physics-dev-2/ and physics-dev/)" >&2; exit 2; }
[ -d "$data/physics-dev-2" ] || { echo "eval_dev: --data $data: no physics-dev-2/ in it" >&2; exit 2; }
[ -f "$config" ] || { echo "eval_dev: --config $config: no such file" >&2; exit 2; }
[ -x "$bin/cfid" ] || { echo "eval_dev: $bin/cfid: not built (ninja -C build cfid, or set CFID_BIN)" >&2; exit 2; }
[[ "$folds" =~ ^[0-9]+$ ]] && [ "$folds" -ge 2 ] || { echo "eval_dev: --folds: an integer >= 2" >&2; exit 2; }
for s in $seeds; do [[ "$s" =~ ^[0-9]+$ ]] || { echo "eval_dev: --seeds: '$s' is not an integer" >&2; exit 2; }; done
for kv in $grid; do
  [[ "$kv" =~ ^(filter|decoder)\.[a-z_]+=[^=]+$ ]] ||
    { echo "eval_dev: --grid: '$kv': expected filter.KEY=V1,V2 or decoder.KEY=V1,V2" >&2; exit 2; }
done
mkdir -p "$out"

# The points: every combination of the filter grid's values, as `--set` texts; the decoder
# grid goes to `cfid eval --decoder-grid` (its variants share the filter's run).
points=("")
decoder_grid=""
for kv in $grid; do
  if [[ "$kv" == decoder.* ]]; then decoder_grid="${decoder_grid:+$decoder_grid }${kv#decoder.}"; continue; fi
  key=${kv%%=*} values=${kv#*=} next=()
  IFS=, read -r -a vs <<< "$values"
  for p in "${points[@]}"; do for v in "${vs[@]}"; do next+=("${p:+$p }$key=$v"); done; done
  points=("${next[@]}")
done
point_name() { local n=${1:-config}; n=${n//filter./}; n=${n//decoder./}; echo "${n// /+}"; }  # "+": commas separate files

echo "== eval_dev: ${#points[@]} point(s), sets: $sets, seeds: $seeds, $folds folds"
echo "machine: $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg); commit $(git -C "$root" rev-parse --short HEAD 2>/dev/null || echo '?')"
run_set() {  # run_set SETDIR POINT SEED CSV [motion]
  local args=(eval --task-per-demo --demos "$1" --config "$config" --decoders "$decoders"
              --seed "$3" --jobs "$jobs" --results "$4")
  [ -z "$2" ] || args+=(--set "$2")
  [ "${5:-0}" = 0 ] || args+=(--motion)
  [ -z "$decoder_grid" ] || args+=(--decoder-grid "$decoder_grid")
  "$bin/cfid" "${args[@]}" > "${4%.csv}.log" 2>&1 ||
    { echo "eval_dev: cfid eval failed, see ${4%.csv}.log" >&2; tail -3 "${4%.csv}.log" >&2; exit 1; }
}
for set in $sets; do
  for p in "${points[@]}"; do
    name=$(point_name "$p")
    for s in $seeds; do
      csv=$out/$set/$name/dev2_s$s.csv
      mkdir -p "$(dirname "$csv")"
      [ -f "$csv" ] || run_set "$data/physics-dev-2/$set" "$p" "$s" "$csv" "$motion"
    done
  done
done

IFS=, read -r -a decoder_list <<< "$decoders"
for set in $sets; do
  for dec in "${decoder_list[@]}"; do
    echo
    echo "== $set, decoder $dec: physics-dev-2, cross-validated"
    specs=()
    for p in "${points[@]}"; do
      name=$(point_name "$p")
      files=$(ls "$out/$set/$name"/dev2_s*.csv | paste -sd, -)
      specs+=("$name::$files")
    done
    python3 "$root/benchmarks/cv.py" --folds "$folds" --decoder "$dec" "${specs[@]}"
    # The point chosen on all of physics-dev-2, scored on physics-dev (untouched).
    best=$(python3 "$root/benchmarks/cv.py" --folds "$folds" --decoder "$dec" --best "${specs[@]}")
    [ -d "$data/physics-dev/$set" ] || continue
    best_filter=${best%%|*} pick=""
    for p in "${points[@]}"; do [ "$(point_name "$p")" = "$best_filter" ] && pick=$p; done
    for s in $seeds; do
      csv=$out/$set/$best_filter/dev1_s$s.csv
      [ -f "$csv" ] || run_set "$data/physics-dev/$set" "$pick" "$s" "$csv"
    done
    echo "== $set, decoder $dec: physics-dev (untouched), point $best chosen on all of physics-dev-2"
    python3 "$root/benchmarks/cv.py" --folds 2 --decoder "$dec" --summary --only "$best" \
      "$best_filter::$(ls "$out/$set/$best_filter"/dev1_s*.csv | paste -sd, -)"
  done
done
