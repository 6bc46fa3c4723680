#!/usr/bin/env bash
# Renders the off-board rviz view of a simulated wall-following flight to a PNG, headless:
# Xvfb + rviz (config/uav_indoor_nav.rviz) + sim.launch, screenshot once the flight has run
# `at` sim seconds.   Usage: render_rviz.sh [out.png] [at_sim_s]
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
OUT="${1:-$ROOT/docs/rviz.png}"
AT="${2:-40}"
DISP=":$(( 90 + RANDOM % 9 ))"
PORT=$(( 14000 + RANDOM % 1000 ))
work=$(mktemp -d)
Xvfb "$DISP" -screen 0 1400x900x24 >/dev/null 2>&1 &
xvfb=$!
trap 'kill $launch $xvfb 2>/dev/null || true; wait 2>/dev/null || true' EXIT
export DISPLAY="$DISP" ROS_MASTER_URI="http://localhost:$PORT"
roslaunch -p "$PORT" uav_indoor_nav sim.launch rviz:=true headless:=false record:=false \
    duration:=$(( AT + 30 )) results_dir:="$work" > "$work/launch.log" 2>&1 &
launch=$!
# Wait (bounded) for the metrics progress line at or past AT sim seconds.
for _ in $(seq 1 600); do
  t=$(grep -oE '^\[metrics\] t +[0-9.]+' "$work/launch.log" | tail -n 1 | awk '{print $3}' || true)
  if [ -n "$t" ] && awk -v t="$t" -v at="$AT" 'BEGIN{exit !(t >= at)}'; then break; fi
  kill -0 $launch 2>/dev/null || { echo "render_rviz: the flight ended early, see $work/launch.log" >&2; exit 1; }
  sleep 0.5
done
import -window root "$OUT"
echo "render_rviz: wrote $OUT (flight log in $work/launch.log)"
