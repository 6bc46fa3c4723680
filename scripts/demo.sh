#!/usr/bin/env bash
# make demo: fly the default hall (full loop), printing progress and the metrics.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
if [ ! -f "$ROOT/launch/sim.launch" ]; then
  echo "demo: launch/sim.launch is not there yet" >&2
  exit 1
fi
mkdir -p "$ROOT/results/demo"
roslaunch uav_indoor_nav sim.launch headless:=true rviz:=false results_dir:="$ROOT/results/demo" "$@"
