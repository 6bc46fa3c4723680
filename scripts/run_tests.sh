#!/usr/bin/env bash
# Builds and runs every gtest and rostest of the package, then prints the counts.
# Exits non-zero on any failure or error (catkin_test_results).
set -uo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
WS="$ROOT/catkin_ws"
RESULTS="$WS/build/test_results"
rm -rf "$RESULTS/uav_indoor_nav"
start=$(date +%s)
catkin_make -C "$WS" -j"$(nproc)" run_tests 2>&1 | grep --line-buffered -E '^(\[ RUN|\[  FAILED|\[       OK|\[==========|\[  PASSED|.*FAILURE|.*ERROR|-- run_tests|\[ROSTEST\]|\[uav_indoor_nav|SUMMARY|  \* RESULT|.*error:|.*warning:)' || true
echo "---- test results ($(( $(date +%s) - start )) s) ----"
catkin_test_results --verbose "$RESULTS" > /tmp/uav_test_results.txt 2>&1
rc=$?
grep -vE '^Skipping' /tmp/uav_test_results.txt | tail -n 40
summary=$(grep -E '^Summary:' /tmp/uav_test_results.txt | tail -n 1)
# "Summary: N tests, E errors, F failures, S skipped"
n=$(sed -E 's/Summary: ([0-9]+) tests.*/\1/' <<<"$summary")
e=$(sed -E 's/.* ([0-9]+) errors.*/\1/' <<<"$summary")
f=$(sed -E 's/.* ([0-9]+) failures.*/\1/' <<<"$summary")
s=$(sed -E 's/.* ([0-9]+) skipped.*/\1/' <<<"$summary")
if [ -z "$summary" ] || [ "${n:-0}" -eq 0 ]; then
  echo "run_tests: no test results found in $RESULTS" >&2
  echo "tests: 0 passed, 1 failed"
  exit 1
fi
echo "tests: $(( n - e - f - s )) passed, $(( e + f )) failed, $s skipped"
exit $rc
