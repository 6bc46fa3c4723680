#!/usr/bin/env bash
# The fault rostests' flights (test/flight/fault_*.test, floor_wait.test) on N seeds each: the
# same sim.launch args as the rostest (faults, duration, land_at, takeoff_at, laser_odom, ...), scored by the rostest's own criteria (scripts/flight_checks.py) in one table
# (scripts/fault_table.py; docs/flight.md has this round's). Run by make bench with BENCH_FAULTS=1.
# Usage: bench_faults.sh [out_dir]   (default results/faults)
# Environment (optional):
#   BENCH_SEEDS=10                       number of seeds (1..N), or a list "3 7 11"
#   BENCH_FAULT_NAMES="imu_gap baro_step" default: every test/flight/fault_*.test and floor_wait
#   BENCH_ARGS="laser_height:=mirror"    more sim.launch args for every flight
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
OUT="${1:-$ROOT/results/faults}"
T="$ROOT/test/flight"
seeds_spec="${BENCH_SEEDS:-10}"
if [[ "$seeds_spec" =~ ^[0-9]+$ ]]; then seeds=$(seq 1 "$seeds_spec"); else seeds="$seeds_spec"; fi
if [ -n "${BENCH_FAULT_NAMES:-}" ]; then
  faults="$BENCH_FAULT_NAMES"
else
  faults="$(cd "$T" && ls fault_*.test | sed 's/^fault_//; s/\.test$//') floor_wait"
fi
launch_args() {  # the sim.launch args a rostest sets (its <arg name= value=/> lines), but where it writes
  grep -oP '<arg name="\K[a-z_]+" value="[^"]*' "$1" | sed 's/" value="/:=/' |
    grep -vE '^(results_dir|record|exit_when_done):=' | sed "s|\$(find uav_indoor_nav)|$ROOT|g" | tr '\n' ' '
}
port=$(( 13000 + RANDOM % 1000 ))
n_total=$(( $(echo $faults | wc -w) * $(echo $seeds | wc -w) ))
n=0
for f in $faults; do
  t="$T/fault_$f.test"; [ -f "$t" ] || t="$T/$f.test"
  [ -f "$t" ] || { echo "bench_faults: no $T/fault_$f.test or $T/$f.test" >&2; exit 1; }
  args=$(launch_args "$t")
  for seed in $seeds; do
    n=$((n + 1))
    dir="$OUT/$f/s$seed"
    rm -rf "$dir" && mkdir -p "$dir"
    echo "---- fault flight $n/$n_total $f seed $seed: sim.launch $args ${BENCH_ARGS:-}"
    # shellcheck disable=SC2086
    ROS_MASTER_URI="http://localhost:$port" roslaunch -p "$port" uav_indoor_nav sim.launch headless:=true rviz:=false \
        record:=false results_dir:="$dir" seed:="$seed" $args ${BENCH_ARGS:-} > "$dir/log.txt" 2>&1 || true
    [ -f "$dir/metrics.json" ] || echo "fault flight $f seed $seed: no metrics.json (see $dir/log.txt)" >&2
  done
done
# shellcheck disable=SC2086
/usr/bin/python3 "$ROOT/scripts/fault_table.py" "$OUT" $faults | tee "$OUT/faults.md"
