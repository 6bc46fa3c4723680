#!/usr/bin/env bash
# In-simulator accuracy of the flow sensor (sim.launch with flow, estimator, planner): the hall with its default floor (concrete) and two
# other textures (carpet, low_contrast), each with the three translation estimators and both
# rotation sources (ROTATIONS="attitude gyro"), in a
# hover flight with a 1 m/s push (flow_in_sim.launch). Prints flow_velocity_rmse_mps and
# flow_valid_fraction from each metrics.json.
#   bash test/flow/run_sim_accuracy.sh [duration_s] [push_at_s] [port]
#   MODE=wall_follow STATE=estimate ROTATIONS=gyro bash test/flow/run_sim_accuracy.sh 60 -1
set -eo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
DURATION="${1:-20}"
PUSH_AT="${2:-4}"
PORT="${3:-11611}"
OUT="${OUT:-/tmp/uav_flow_sim}"
source "$ROOT/scripts/env.sh"
source "$ROOT/catkin_ws/devel/setup.bash"
export ROS_MASTER_URI="http://localhost:$PORT"
ROTATIONS="${ROTATIONS:-attitude gyro}"
MODE="${MODE:-hover}"            # wall_follow: the planner flies along the walls
STATE="${STATE:-truth}"          # estimate: the planner and controller are fed odom
printf "%-14s %-12s %-9s %10s %8s %8s\n" texture method rotation rmse_mps valid twists
for tex in default carpet low_contrast; do
  for rot in $ROTATIONS; do
  for method in paper constrained joint; do
    dir="$OUT/$tex-$method-$rot"
    mkdir -p "$dir"
    args=(duration:="$DURATION" push_at:="$PUSH_AT" method:="$method" rotation_source:="$rot"
          mode:="$MODE" state_source:="$STATE" results_dir:="$dir")
    [ "$tex" != default ] && args+=(floor_texture:="$ROOT/worlds/textures/$tex.png")
    roslaunch -p "$PORT" "$ROOT/test/flow/flow_in_sim.launch" "${args[@]}" > "$dir/launch.log" 2>&1 || true
    /usr/bin/python3 - "$dir/metrics.json" "$tex" "$method" "$rot" <<'PY'
import json, sys
m = json.load(open(sys.argv[1]))
print("%-14s %-12s %-9s %10s %8s %8s" % (sys.argv[2], sys.argv[3], sys.argv[4],
      m["flow_velocity_rmse_mps"], m["flow_valid_fraction"], m["samples"]["flow_twist"]))
PY
  done
  done
done
