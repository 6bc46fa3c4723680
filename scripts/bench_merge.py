#!/usr/bin/env python3
"""Merges results/bench_*.json (lists of rows) into results/bench.json and prints a table."""
import glob
import json
import os
import sys


def main(out_dir):
    rows = []
    for path in sorted(glob.glob(os.path.join(out_dir, "bench_*.json"))):
        with open(path) as f:
            try:
                part = json.load(f)
            except json.JSONDecodeError as e:
                sys.exit("bench_merge: %s is not valid JSON: %s" % (path, e))
        if not isinstance(part, list):
            sys.exit("bench_merge: %s must hold a list of rows" % path)
        rows.extend(part)
    with open(os.path.join(out_dir, "bench.json"), "w") as f:
        json.dump(rows, f, indent=1)
    # Flight rows (median and worst over seeds) get their own compact table.
    flights = [r for r in rows if r["stage"].startswith("flight ")]
    stages = [r for r in rows if not r["stage"].startswith("flight ")]
    w = max([len(r["stage"]) for r in stages] + [5])
    m = max([len(r["metric"]) for r in stages] + [6])
    print("%-*s  %-*s  %12s  %-6s  %-10s  %s" % (w, "stage", m, "metric", "value", "unit", "target", "ok"))
    for r in stages:
        print("%-*s  %-*s  %12.4g  %-6s  %-10s  %s" % (w, r["stage"], m, r["metric"], r["value"], r["unit"],
                                                     r.get("target", ""), "yes" if r.get("pass", True) else "NO"))
    if flights:
        sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
        import flight_rows
        print()
        flight_rows.print_tables(flights)
    failed = [r for r in rows if not r.get("pass", True)]
    print("bench: %d rows, %d missed their target -> %s" % (len(rows), len(failed),
                                                           os.path.join(out_dir, "bench.json")))


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "results")
