#!/usr/bin/env bash
# Runs every stage benchmark (devel/lib/uav_indoor_nav/bench_*), then merges their rows
# into results/bench.json and prints one table. Flight benchmarks are in scripts/bench_flights.sh:
# every world, both sides, BENCH_SEEDS (default 10) seeds, realism real and ideal, and on real the
# paper's filter and the literal planner beside the default (see there
# for BENCH_SEEDS, BENCH_WORLDS, BENCH_SIDES, BENCH_REALISM, BENCH_VARIANTS, BENCH_HOVER, BENCH_JOBS,
# BENCH_RESUME; BENCH_FLIGHTS=0 skips them).
# BENCH_FAULTS=1 adds the fault rostests' flights on BENCH_SEEDS seeds (scripts/bench_faults.sh).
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
  if [ "$name" = bench_simulator ]; then  # the default twin above; the ideal one for comparison
    "$b" --realism "" --vehicle "" --out "$OUT/${name}_ideal.json"
  fi
done
if [ -f "$ROOT/scripts/bench_flights.sh" ] && [ "${BENCH_FLIGHTS:-1}" = "1" ]; then
  bash "$ROOT/scripts/bench_flights.sh" "$OUT"
fi
if [ "${BENCH_FAULTS:-0}" = "1" ]; then  # the fault rostests' flights on BENCH_SEEDS seeds (docs/flight.md)
  bash "$ROOT/scripts/bench_faults.sh" "$OUT/faults"
fi
/usr/bin/python3 "$ROOT/scripts/bench_merge.py" "$OUT"
