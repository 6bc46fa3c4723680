#!/usr/bin/env bash
# Full wall-following loops on ground truth in the real simulator, for the report (not CI):
# the three shipped worlds, following the left and the right wall. Prints one line per flight
# (loop_closed, collisions, min_clearance_m, distance_flown_m) and writes each flight's
# metrics.json / trajectory.png under $OUT/<world>_<side>/.
#   bash test/planner/run_loops.sh [duration_s=180] [out_dir=/tmp/uav_planner_loops]
# Needs a build (make build) and scripts/env.sh; uses its own ROS master port (ROS_PORT, 11811).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
DURATION="${1:-180}"
OUT="${2:-/tmp/uav_planner_loops}"
PORT="${ROS_PORT:-11811}"
set +u; source "$ROOT/scripts/env.sh"; set -u
export ROS_MASTER_URI="http://localhost:$PORT"
mkdir -p "$OUT"
fail=0
for world in hall corridor_loop l_room; do
  for side in left right; do
    dir="$OUT/${world}_${side}"
    rm -rf "$dir" && mkdir -p "$dir"
    roslaunch -p "$PORT" "$ROOT/test/planner/wall_follow_flight.launch" world:="$ROOT/worlds/$world.yaml" \
      side:="$side" duration:="$DURATION" results_dir:="$dir" > "$dir/log.txt" 2>&1 || true
    if [ ! -f "$dir/metrics.json" ]; then
      echo "$world $side: no metrics.json (see $dir/log.txt)"; fail=1; continue
    fi
    /usr/bin/python3 - "$dir/metrics.json" "$world" "$side" <<'PY' || fail=1
import json, sys
m = json.load(open(sys.argv[1]))
ok = m["loop_closed"] and m["collisions"] == 0 and m["min_clearance_m"] >= 0.6
print("%-14s %-5s loop_closed=%-5s collisions=%d min_clearance_m=%.3f distance_flown_m=%.1f sim_time_s=%.0f rtf=%.1f %s"
      % (sys.argv[2], sys.argv[3], m["loop_closed"], m["collisions"], m["min_clearance_m"],
         m["distance_flown_m"], m["sim_time_s"], m["real_time_factor"], "PASS" if ok else "FAIL"))
sys.exit(0 if ok else 1)
PY
  done
done
exit $fail
