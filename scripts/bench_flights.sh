#!/usr/bin/env bash
# Full-length flights on estimates in every shipped world, both sides, plus hover with a push,
# scored against ground truth (DESIGN.md "Running a flight"). Writes results/flights/<name>/
# (metrics.json, trajectory.png) and results/bench_flights.json rows with the issue targets.
# Usage: bench_flights.sh [out_dir] [name ...]   (names: see FLIGHTS below; default all)
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
OUT="${1:-$ROOT/results}"
shift || true
W="$ROOT/worlds"
# name | launch args
FLIGHTS=(
  "hall_left|world:=$W/hall.yaml side:=left duration:=130"
  "hall_right|world:=$W/hall.yaml side:=right duration:=130"
  "corridor_left|world:=$W/corridor_loop.yaml side:=left duration:=170"
  "corridor_right|world:=$W/corridor_loop.yaml side:=right duration:=170"
  "lroom_left|world:=$W/l_room.yaml side:=left duration:=150"
  "lroom_right|world:=$W/l_room.yaml side:=right duration:=150"
  "hall_hover_push|world:=$W/hall.yaml mode:=hover duration:=30 push_at:=10"
)
want=("$@")
mkdir -p "$OUT/flights"
rows="$OUT/flights/rows.jsonl"
: > "$rows"
port=$(( 12000 + RANDOM % 1000 ))
for f in "${FLIGHTS[@]}"; do
  name=${f%%|*}
  args=${f#*|}
  if [ ${#want[@]} -gt 0 ] && [[ ! " ${want[*]} " =~ " $name " ]]; then continue; fi
  dir="$OUT/flights/$name"
  rm -rf "$dir" && mkdir -p "$dir"
  echo "---- flight $name: sim.launch $args"
  # shellcheck disable=SC2086
  ROS_MASTER_URI="http://localhost:$port" roslaunch -p "$port" uav_indoor_nav sim.launch start:=air \
      headless:=true rviz:=false record:=false results_dir:="$dir" $args > "$dir/launch.log" 2>&1 || true
  if [ ! -f "$dir/metrics.json" ]; then
    echo "flight $name: no metrics.json (see $dir/launch.log)" >&2
    echo "{\"flight\": \"$name\", \"missing\": true}" >> "$rows"
    continue
  fi
  grep -E '^\[metrics\] (t |---)' "$dir/launch.log" | tail -n 3 || true
  /usr/bin/python3 -c "import json,sys; m=json.load(open(sys.argv[1])); m['flight']=sys.argv[2]; print(json.dumps(m))" \
      "$dir/metrics.json" "$name" >> "$rows"
done
/usr/bin/python3 "$ROOT/scripts/flight_rows.py" "$rows" "$OUT/bench_flights.json"
