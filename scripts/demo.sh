#!/usr/bin/env bash
# make demo: a whole flight in the default hall on the vehicle's own estimates: take off from
# the floor, one wall-following loop, land and disarm (the flight manager's auto sequence),
# with a progress line every 5 sim seconds, the flight states, and the metrics at the end.
# Extra args go to sim.launch (e.g. `bash scripts/demo.sh side:=right`).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
OUT="$ROOT/results/demo"
mkdir -p "$OUT"
echo "demo: take-off, the default hall's loop (about 100 m), landing (150 sim s); results in $OUT"
rm -f "$OUT/metrics.json"
# scripts/fly: roslaunch with an exit code (non-zero when the simulator refused the world, etc.).
set +e
"$ROOT/scripts/fly" uav_indoor_nav sim.launch headless:=true rviz:=false duration:=150 results_dir:="$OUT" "$@" 2>&1 |
  grep --line-buffered -E '^\[metrics\]|ERROR|FATAL|WARN|simulator: t =|^fly:|flight: state [a-z_]+ '
rc=${PIPESTATUS[0]}
set -e
if [ "$rc" -ne 0 ]; then
  echo "demo: the flight failed (exit $rc); see the lines above and ~/.ros/log/latest/" >&2
  exit "$rc"
fi
if [ ! -f "$OUT/metrics.json" ]; then
  echo "demo: the flight wrote no metrics.json; see ~/.ros/log/latest/" >&2
  exit 1
fi
echo "demo: $OUT/metrics.json, $OUT/trajectory.png, $OUT/flight.bag"
