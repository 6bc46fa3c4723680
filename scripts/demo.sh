#!/usr/bin/env bash
# make demo: one full loop of the default hall, wall following on the vehicle's own estimates,
# with a progress line every 5 sim seconds and the metrics at the end. Extra args go to
# sim.launch (e.g. `bash scripts/demo.sh side:=right`).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
OUT="$ROOT/results/demo"
mkdir -p "$OUT"
echo "demo: flying the default hall (about 100 m, 130 sim s); results in $OUT"
roslaunch uav_indoor_nav sim.launch headless:=true rviz:=false duration:=130 results_dir:="$OUT" "$@" 2>&1 |
  grep --line-buffered -E '^\[metrics\]|ERROR|FATAL|WARN|simulator: t =' || true
if [ ! -f "$OUT/metrics.json" ]; then
  echo "demo: the flight wrote no metrics.json; see ~/.ros/log/latest/" >&2
  exit 1
fi
echo "demo: $OUT/metrics.json, $OUT/trajectory.png, $OUT/flight.bag"
