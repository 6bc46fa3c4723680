#!/usr/bin/env bash
# Flights on estimates in every world of worlds/, both sides, plus hover with a push, on N seeds
# each and for each realism profile, scored against ground truth (docs/realism.md, "Bench").
# Writes results/flights/<realism>/<flight>_s<seed>/ (metrics.json, launch.log),
# results/flights/rows.jsonl (one metrics object a line) and results/bench_flights.json
# (median and worst per world, side and realism), and prints the table.
# Usage: bench_flights.sh [out_dir]
# Environment (all optional; the defaults are the full bench):
#   BENCH_SEEDS=10        number of seeds (1..N), or a list "3 7 11"
#   BENCH_REALISM="real ideal"
#   BENCH_VARIANTS="filter:=paper literal:=true"   one sim.launch arg each: the wall-following
#                         flights again on realism real with it (the paper's filter, the planner's
#                         literal law), rows "real filter:=paper" etc.; "" for none
#   BENCH_WORLDS="hall l_room"   world names (worlds/<name>.yaml); default every world
#   BENCH_SIDES="left right"
#   BENCH_HOVER=1         also the hover-with-push flight (hall, 30 s, push at 10 s); 0: not
#   BENCH_DURATION=<s>    override every wall-following flight's length
#   BENCH_ARGS="laser_odom:=true laser_height:=mirror"   more sim.launch args for every flight
#   BENCH_JOBS=1          flights run at once (each its own ROS master); 2 on the 2-core machine
#                         halves each flight's real-time factor, not the bench's wall time much
#   BENCH_RESUME=0        1: keep a flight whose directory already holds metrics.json from the
#                         same code (the content of src, launch, config, ...), realism, seed and launch args (a bench cut short goes on)
#   BENCH_ARCHIVE=docs/bench/flights   where each finished flight's metrics.json and bench_key are
#                         also kept (in git: the flights behind the tables outlive results/ and the
#                         machine); with BENCH_RESUME=1 a flight found there with the same key is
#                         restored instead of flown; "" for no archive
#   BENCH_FLY=1           0: fly nothing, only gather the rows and tables from the flights kept
#                         (with BENCH_RESUME=1: the tables of docs/bench/flights; the rest missing)
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
OUT="${1:-$ROOT/results}"
W="$ROOT/worlds"
seeds_spec="${BENCH_SEEDS:-10}"
if [[ "$seeds_spec" =~ ^[0-9]+$ ]]; then seeds=$(seq 1 "$seeds_spec"); else seeds="$seeds_spec"; fi
realisms="${BENCH_REALISM:-real ideal}"
sides="${BENCH_SIDES:-left right}"
if [ -n "${BENCH_WORLDS:-}" ]; then
  worlds="$BENCH_WORLDS"
else
  worlds=$(cd "$W" && ls *.yaml | sed 's/\.yaml$//')
fi
duration_of() {  # one lap and a bit of each shipped world at the planner's speed
  if [ -n "${BENCH_DURATION:-}" ]; then echo "$BENCH_DURATION"; return; fi
  case "$1" in
    hall) echo 130 ;; corridor_loop) echo 170 ;; l_room) echo 150 ;; *) echo 150 ;;
  esac
}
# name | launch args
FLIGHTS=()
for w in $worlds; do
  [ -f "$W/$w.yaml" ] || { echo "bench_flights: no world $W/$w.yaml" >&2; exit 1; }
  for side in $sides; do
    FLIGHTS+=("${w}_${side}|world:=$W/$w.yaml side:=$side duration:=$(duration_of "$w")")
  done
done
if [ "${BENCH_HOVER:-1}" = "1" ]; then FLIGHTS+=("hall_hover_push|world:=$W/hall.yaml mode:=hover duration:=30 push_at:=10"); fi
mkdir -p "$OUT/flights"
rows="$OUT/flights/rows.jsonl"
archive="${BENCH_ARCHIVE-$ROOT/docs/bench/flights}"
jobs_max="${BENCH_JOBS:-1}"
[[ "$jobs_max" =~ ^[1-9][0-9]*$ ]] || { echo "bench_flights: BENCH_JOBS must be a positive integer, not '$jobs_max'" >&2; exit 1; }
# what a flight runs, by content (docs, tests and these bench scripts may change between parts;
# the identification and, without mavlink in BENCH_ARGS, the MAVLink code are not hashed)
rev=$("$ROOT/scripts/bench_key.sh" "$ROOT")
port0=$(( 12000 + RANDOM % 500 ))
# runs: label | realism | args of the run (the variants: realism real, wall following only)
RUNS=()
for realism in $realisms; do RUNS+=("$realism|$realism|"); done
for v in ${BENCH_VARIANTS-filter:=paper literal:=true}; do RUNS+=("real $v|real|$v"); done
holds() {  # dir key: the directory holds a finished flight of that key
  [ -f "$1/metrics.json" ] && [ "$(cat "$1/bench_key" 2>/dev/null)" = "$2" ]
}
fly_one() {  # n name args seed realism dir key label kept
  local n=$1 name=$2 args=$3 seed=$4 realism=$5 dir=$6 key=$7 label=$8 kept=$9 port=$(( port0 + $1 ))
  rm -rf "$dir" && mkdir -p "$dir"
  echo "---- flight $n/$n_total $name seed $seed [$label]: sim.launch $args ${BENCH_ARGS:-}"
  # shellcheck disable=SC2086
  ROS_MASTER_URI="http://localhost:$port" roslaunch -p "$port" uav_indoor_nav sim.launch start:=air \
      headless:=true rviz:=false record:=false results_dir:="$dir" seed:="$seed" realism:="$realism" $args ${BENCH_ARGS:-} \
      > "$dir/launch.log" 2>&1 || true
  if [ -f "$dir/metrics.json" ]; then
    echo "$key" > "$dir/bench_key"
    if [ -n "$archive" ]; then mkdir -p "$kept" && cp "$dir/metrics.json" "$dir/bench_key" "$kept/"; fi
    echo "---- done $n/$n_total $name seed $seed [$label]: $(grep -E '^\[metrics\] (t |---)' "$dir/launch.log" | tail -n 1)"
  else
    echo "flight $name seed $seed [$label]: no metrics.json (see $dir/launch.log)" >&2
  fi
}
# The plan first (its count is the progress lines' total), then the flights.
planned=()  # name | seed | label | realism | args | dir | key
for r in "${RUNS[@]}"; do
  IFS='|' read -r label realism extra <<< "$r"
  for f in "${FLIGHTS[@]}"; do
    name=${f%%|*}
    args="${f#*|} $extra"
    if [ -n "$extra" ] && [ "$name" = hall_hover_push ]; then continue; fi
    for seed in $seeds; do
      dir="$OUT/flights/$(echo "$label" | sed 's/ /+/g; s/:=/=/g')/${name}_s$seed"
      # the key names the worlds relative to the checkout (kept flights hold wherever it is cloned)
      rel_args="${args% }"
      rel_args="${rel_args//"$ROOT/"/}"
      planned+=("$name|$seed|$label|$realism|$args|$dir|$rev $realism $seed $rel_args ${BENCH_ARGS:-}")
    done
  done
done
n_total=${#planned[@]}
n=0
skipped=0
for p in "${planned[@]}"; do
  IFS='|' read -r name seed label realism args dir key <<< "$p"
  n=$((n + 1))
  kept="$archive/${dir#"$OUT/flights/"}"
  if [ "${BENCH_RESUME:-0}" = "1" ]; then
    if [ -n "$archive" ] && ! holds "$dir" "$key" && holds "$kept" "$key"; then
      rm -rf "$dir" && mkdir -p "$dir" && cp "$kept/metrics.json" "$kept/bench_key" "$dir/"
    fi
    if holds "$dir" "$key"; then
      skipped=$((skipped + 1))
      continue
    fi
  fi
  if [ "${BENCH_FLY:-1}" = "0" ]; then continue; fi  # missing in the rows
  while [ "$(jobs -rp | wc -l)" -ge "$jobs_max" ]; do wait -n || true; done
  fly_one "$n" "$name" "$args" "$seed" "$realism" "$dir" "$key" "$label" "$kept" &
done
wait
[ "$skipped" -eq 0 ] || echo "bench_flights: $skipped of $n_total flights kept from an earlier run or ${archive#"$ROOT/"} (BENCH_RESUME=1, code $rev)"
: > "$rows"
for p in "${planned[@]}"; do
  IFS='|' read -r name seed label _ _ dir key <<< "$p"
  if holds "$dir" "$key"; then  # not another code's
    /usr/bin/python3 -c "import json,sys; m=json.load(open(sys.argv[1])); m.update(flight=sys.argv[2], seed=int(sys.argv[3]), realism=sys.argv[4]); print(json.dumps(m))" \
        "$dir/metrics.json" "$name" "$seed" "$label" >> "$rows"
  else
    echo "{\"flight\": \"$name\", \"seed\": $seed, \"realism\": \"$label\", \"missing\": true}" >> "$rows"
  fi
done
/usr/bin/python3 "$ROOT/scripts/flight_rows.py" "$rows" "$OUT/bench_flights.json"
