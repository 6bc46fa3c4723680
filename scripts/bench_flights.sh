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
#   BENCH_WORLDS="hall l_room"   world names (worlds/<name>.yaml); default every world
#   BENCH_SIDES="left right"
#   BENCH_HOVER=1         also the hover-with-push flight (hall, 30 s, push at 10 s); 0: not
#   BENCH_DURATION=<s>    override every wall-following flight's length
#   BENCH_ARGS="laser_odom:=true laser_height:=mirror"   more sim.launch args for every flight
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
: > "$rows"
port=$(( 12000 + RANDOM % 1000 ))
n_total=$(( ${#FLIGHTS[@]} * $(echo $seeds | wc -w) * $(echo $realisms | wc -w) ))
n=0
for realism in $realisms; do
  for f in "${FLIGHTS[@]}"; do
    name=${f%%|*}
    args=${f#*|}
    for seed in $seeds; do
      n=$((n + 1))
      dir="$OUT/flights/$realism/${name}_s$seed"
      rm -rf "$dir" && mkdir -p "$dir"
      echo "---- flight $n/$n_total $name seed $seed realism $realism: sim.launch $args ${BENCH_ARGS:-}"
      # shellcheck disable=SC2086
      ROS_MASTER_URI="http://localhost:$port" roslaunch -p "$port" uav_indoor_nav sim.launch start:=air \
          headless:=true rviz:=false record:=false results_dir:="$dir" seed:="$seed" realism:="$realism" $args ${BENCH_ARGS:-} \
          > "$dir/launch.log" 2>&1 || true
      if [ ! -f "$dir/metrics.json" ]; then
        echo "flight $name seed $seed ($realism): no metrics.json (see $dir/launch.log)" >&2
        echo "{\"flight\": \"$name\", \"seed\": $seed, \"realism\": \"$realism\", \"missing\": true}" >> "$rows"
        continue
      fi
      grep -E '^\[metrics\] (t |---)' "$dir/launch.log" | tail -n 2 || true
      /usr/bin/python3 -c "import json,sys; m=json.load(open(sys.argv[1])); m.update(flight=sys.argv[2], seed=int(sys.argv[3]), realism=sys.argv[4]); print(json.dumps(m))" \
          "$dir/metrics.json" "$name" "$seed" "$realism" >> "$rows"
    done
  done
done
/usr/bin/python3 "$ROOT/scripts/flight_rows.py" "$rows" "$OUT/bench_flights.json"
