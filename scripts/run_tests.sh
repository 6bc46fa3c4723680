#!/usr/bin/env bash
# Builds and runs every gtest and rostest of the package, then prints the counts.
# Exits non-zero on any failure or error (catkin_test_results).
set -uo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
WS="$ROOT/catkin_ws"
RESULTS="$WS/build/test_results"
rm -rf "$RESULTS"
start=$(date +%s)
catkin_make -C "$WS" -j"$(nproc)" run_tests 2>&1 | grep --line-buffered -E '^(\[ RUN|\[  FAILED|\[       OK|\[==========|\[  PASSED|.*FAILURE|.*ERROR|-- run_tests|\[ROSTEST\]|\[uav_indoor_nav|SUMMARY|  \* RESULT|.*error:|.*warning:)'
build_rc=${PIPESTATUS[0]}
echo "---- test results ($(( $(date +%s) - start )) s) ----"
catkin_test_results --verbose "$RESULTS" > /tmp/uav_test_results.txt 2>&1
rc=$?
grep -vE '^Skipping' /tmp/uav_test_results.txt | tail -n 40
/usr/bin/python3 "$ROOT/scripts/test_summary.py" "$RESULTS/uav_indoor_nav" || rc=1
if [ "$build_rc" -ne 0 ]; then
  echo "run_tests: building or running the tests failed (catkin_make exit $build_rc)" >&2
  rc=1
fi
exit $rc
