#!/usr/bin/env python3
"""Turns flight metrics (one JSON object a line: flight, seed, realism and metrics.json's keys)
into bench rows: median and worst over the seeds per flight (world and side) and realism, with
the issues' targets checked on the worst seed. Prints one table per realism profile.
Usage: flight_rows.py rows.jsonl bench_flights.json"""
import json
import math
import statistics
import sys

# metric: (worse is "max" | "min", target text, check on the worst value)
WALL = {
    "flow_velocity_rmse_mps": ("max", "<= 0.05", lambda v: v <= 0.05),
    "est_velocity_rmse_mps": ("max", "<= 0.05", lambda v: v <= 0.05),
    "est_height_rmse_m": ("max", "<= 0.10", lambda v: v <= 0.10),
    "drift_percent": ("max", "<= 1.0", lambda v: v <= 1.0),
    "ate_rmse_m": ("max", "", None),
    "collisions": ("max", "0", lambda v: v == 0),
    "min_clearance_m": ("min", ">= 0.6", lambda v: v >= 0.6),
    "loop_closed": ("min", "true", lambda v: v == 1.0),
    "flow_valid_fraction": ("min", ">= 0.95", lambda v: v >= 0.95),
    "real_time_factor": ("min", ">= 2", lambda v: v >= 2.0),
    "lockstep_timeouts": ("max", "0", lambda v: v == 0),
}
HOVER = {
    "hover_rms_m": ("max", "<= 0.10", lambda v: v <= 0.10),
    "push_recovery_s": ("max", "<= 6", lambda v: v <= 6.0),
    "est_velocity_rmse_mps": ("max", "<= 0.05", lambda v: v <= 0.05),
    "est_height_rmse_m": ("max", "<= 0.10", lambda v: v <= 0.10),
    "real_time_factor": ("min", ">= 2", lambda v: v >= 2.0),
    "lockstep_timeouts": ("max", "0", lambda v: v == 0),
}


def value(v):
    """Numbers as float, booleans as 0/1; None (not measured) as NaN."""
    if isinstance(v, bool):
        return float(v)
    if isinstance(v, (int, float)):
        return float(v)
    return float("nan")


def summarise(flights):
    """{(realism, flight): [metrics, ...]} -> rows (one per metric and statistic)."""
    rows = []
    for (realism, flight), ms in sorted(flights.items()):
        stage = "flight %s [%s]" % (flight, realism)
        present = [m for m in ms if not m.get("missing")]
        missing = len(ms) - len(present)
        rows.append({"stage": stage, "metric": "seeds_flown", "value": float(len(present)), "unit": "count",
                     "target": "all %d" % len(ms), "pass": missing == 0,
                     "seeds": sorted(m.get("seed") for m in ms)})
        if not present:
            continue
        table = HOVER if present[0].get("mode") == "hover" else WALL
        for key, (worse, target, ok) in table.items():
            vals = [(value(m.get(key)), m.get("seed")) for m in present]
            finite = [(v, s) for v, s in vals if not math.isnan(v)]
            med = statistics.median([v for v, _ in finite]) if finite else float("nan")
            if finite:
                worst_v, worst_seed = (max if worse == "max" else min)(finite, key=lambda x: x[0])
            else:
                worst_v, worst_seed = float("nan"), None
            unmeasured = len(vals) - len(finite)
            passed = True if ok is None else (bool(finite) and unmeasured == 0 and ok(worst_v))
            rows.append({"stage": stage, "metric": key + " median", "value": med, "unit": "", "target": "",
                         "pass": True})
            row = {"stage": stage, "metric": key + " worst", "value": worst_v, "unit": "", "target": target,
                   "pass": passed, "worst_seed": worst_seed}
            if key == "drift_percent":
                row["seeds_over_1_percent"] = sorted(s for v, s in finite if v > 1.0)
            rows.append(row)
    return rows


def print_tables(rows):
    by_stage = {}
    for r in rows:
        by_stage.setdefault(r["stage"], {})[r["metric"]] = r
    keys = list(WALL.keys())
    short = {"flow_velocity_rmse_mps": "flow_v", "est_velocity_rmse_mps": "est_v", "est_height_rmse_m": "est_h",
             "drift_percent": "drift%", "ate_rmse_m": "ate", "collisions": "coll", "min_clearance_m": "min_clr",
             "loop_closed": "loop", "flow_valid_fraction": "flow_ok", "real_time_factor": "rtf",
             "lockstep_timeouts": "lk_to", "hover_rms_m": "hover", "push_recovery_s": "recov"}
    for hover in (False, True):
        ks = list(HOVER.keys()) if hover else keys
        stages = [s for s, d in by_stage.items() if (ks[0] + " median" in d)]
        if not stages:
            continue
        head = "%-34s %5s " % ("flight [realism]", "seeds") + " ".join("%15s" % short[k] for k in ks)
        print(head)
        print("%-34s %5s " % ("", "") + " ".join("%15s" % "median/worst" for _ in ks))
        for s in stages:
            d = by_stage[s]
            cells = []
            for k in ks:
                med, worst = d[k + " median"]["value"], d[k + " worst"]["value"]
                flag = "" if d[k + " worst"]["pass"] else "!"
                cells.append("%15s" % ("%.3g/%.3g%s" % (med, worst, flag)))
            print("%-34s %5d " % (s[len("flight "):], int(d["seeds_flown"]["value"])) + " ".join(cells))
        print()
    for s, d in by_stage.items():
        r = d.get("drift_percent worst")
        if r is not None and r.get("seeds_over_1_percent"):
            print("%s: drift_percent > 1 %% on seeds %s" % (s, r["seeds_over_1_percent"]))
    print("('!': the worst seed misses the target; figures over the seeds flown)")


def main(src, dst):
    flights = {}
    with open(src) as f:
        for n, line in enumerate(f, 1):
            line = line.strip()
            if not line:
                continue
            try:
                m = json.loads(line)
            except json.JSONDecodeError as e:
                sys.exit("flight_rows: %s line %d is not JSON: %s" % (src, n, e))
            if "flight" not in m:
                sys.exit("flight_rows: %s line %d has no 'flight' key" % (src, n))
            flights.setdefault((m.get("realism", "real"), m["flight"]), []).append(m)
    rows = summarise(flights)
    print_tables(rows)
    with open(dst, "w") as f:
        json.dump(rows, f, indent=1)


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
