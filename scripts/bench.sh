#!/usr/bin/env bash
# Runs every stage benchmark (devel/lib/uav_indoor_nav/bench_*), then merges their rows
# into results/bench.json and prints one table. Flight benchmarks are in scripts/bench_flights.sh.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
OUT="$ROOT/results"
mkdir -p "$OUT"
rm -f "$OUT"/bench_*.json
shopt -s nullglob
benches=("$ROOT"/catkin_ws/devel/lib/uav_indoor_nav/bench_*)
if [ ${#benches[@]} -eq 0 ]; then
  echo "bench: no bench_* executables built" >&2
  exit 1
fi
for b in "${benches[@]}"; do
  name=$(basename "$b")
  echo "==== $name"
  "$b" --out "$OUT/$name.json"
done
if [ -f "$ROOT/scripts/bench_flights.sh" ] && [ "${BENCH_FLIGHTS:-1}" = "1" ]; then
  bash "$ROOT/scripts/bench_flights.sh" "$OUT"
fi
/usr/bin/python3 "$ROOT/scripts/bench_merge.py" "$OUT"
