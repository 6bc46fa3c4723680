#!/usr/bin/env python3
"""Turns flight metrics (one JSON object a line: flight, seed, realism and metrics.json's keys)
into bench rows: median and worst over the seeds per flight (world and side) and realism, with
the issues' targets checked on the worst seed (the median where a target says so). Prints
the tables (estimation, planner, hover) and writes them in Markdown beside the JSON (.md).
Usage: flight_rows.py rows.jsonl bench_flights.json"""
import json
import math
import os
import statistics
import sys

# metric: (worse is "max" | "min", target text, check, checked on "worst" | "median")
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
    # how well it follows a wall (the real-floors issue; docs/planner_floors.md)
    "wall_hold_fraction": ("min", "median >= 0.8", lambda v: v >= 0.8, "median"),
    "standoff_rms_m": ("max", "", None),
    "stuck_events": ("max", "0", lambda v: v == 0),
    "island_orbits": ("max", "0", lambda v: v == 0),
    "perimeter_coverage": ("min", "", None),
}
# The real-floor worlds' clearance target is 0.55 m (passages of 1.6 m), the clean ones' 0.6 m.
CLEAN_WORLDS = ("hall", "corridor_loop", "l_room")
FLOOR_CLEARANCE = ("min", ">= 0.55", lambda v: v >= 0.55)
# Column groups of the printed tables (every key is in WALL or HOVER).
ESTIMATION = ["flow_velocity_rmse_mps", "est_velocity_rmse_mps", "est_height_rmse_m", "drift_percent",
              "ate_rmse_m", "flow_valid_fraction", "real_time_factor", "lockstep_timeouts"]
PLANNER = ["collisions", "min_clearance_m", "loop_closed", "wall_hold_fraction", "standoff_rms_m",
           "stuck_events", "island_orbits", "perimeter_coverage"]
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
        table = dict(HOVER if present[0].get("mode") == "hover" else WALL)
        if "min_clearance_m" in table and not flight.startswith(CLEAN_WORLDS):
            table["min_clearance_m"] = FLOOR_CLEARANCE
        for key, spec in table.items():
            worse, target, ok = spec[:3]
            on = spec[3] if len(spec) > 3 else "worst"
            vals = [(value(m.get(key)), m.get("seed")) for m in present]
            finite = [(v, s) for v, s in vals if not math.isnan(v)]
            med = statistics.median([v for v, _ in finite]) if finite else float("nan")
            if finite:
                worst_v, worst_seed = (max if worse == "max" else min)(finite, key=lambda x: x[0])
            else:
                worst_v, worst_seed = float("nan"), None
            unmeasured = len(vals) - len(finite)
            checked = med if on == "median" else worst_v
            passed = True if ok is None else (bool(finite) and unmeasured == 0 and ok(checked))
            rows.append({"stage": stage, "metric": key + " median", "value": med, "unit": "",
                         "target": target if on == "median" else "", "pass": passed if on == "median" else True})
            row = {"stage": stage, "metric": key + " worst", "value": worst_v, "unit": "",
                   "target": target if on == "worst" else "", "pass": passed if on == "worst" else True,
                   "worst_seed": worst_seed}
            if key == "drift_percent":
                row["seeds_over_1_percent"] = sorted(s for v, s in finite if v > 1.0)
            rows.append(row)
    return rows


SHORT = {"flow_velocity_rmse_mps": "flow_v", "est_velocity_rmse_mps": "est_v", "est_height_rmse_m": "est_h",
         "drift_percent": "drift%", "ate_rmse_m": "ate", "collisions": "coll", "min_clearance_m": "min_clr",
         "loop_closed": "loop", "flow_valid_fraction": "flow_ok", "real_time_factor": "rtf",
         "lockstep_timeouts": "lk_to", "hover_rms_m": "hover", "push_recovery_s": "recov",
         "wall_hold_fraction": "hold", "standoff_rms_m": "standoff", "stuck_events": "stuck",
         "island_orbits": "orbits", "perimeter_coverage": "perim"}


def tables(rows):
    """[(title, keys, [(flight [realism], seeds, [(median, worst, missed), ...]), ...]), ...]"""
    by_stage = {}
    for r in rows:
        by_stage.setdefault(r["stage"], {})[r["metric"]] = r
    out = []
    for title, ks in (("estimation", ESTIMATION), ("planner", PLANNER), ("hover with a push", list(HOVER))):
        lines = []
        for s, d in by_stage.items():
            if ks[0] + " median" not in d or (title != "hover with a push") == ("hover_rms_m median" in d):
                continue
            cells = [(d[k + " median"]["value"], d[k + " worst"]["value"],
                      not (d[k + " median"]["pass"] and d[k + " worst"]["pass"])) for k in ks]
            lines.append((s[len("flight "):], int(d["seeds_flown"]["value"]), cells))
        if lines:
            out.append((title, ks, lines))
    return out, by_stage


def print_tables(rows):
    out, by_stage = tables(rows)
    for title, ks, lines in out:
        print("%-34s %5s " % ("flight [realism]: " + title, "seeds") + " ".join("%15s" % SHORT[k] for k in ks))
        print("%-34s %5s " % ("", "") + " ".join("%15s" % "median/worst" for _ in ks))
        for name, n, cells in lines:
            print("%-34s %5d " % (name, n) + " ".join("%15s" % ("%.3g/%.3g%s" % (m, w, "!" if bad else ""))
                                                       for m, w, bad in cells))
        print()
    for s, d in by_stage.items():
        r = d.get("drift_percent worst")
        if r is not None and r.get("seeds_over_1_percent"):
            print("%s: drift_percent > 1 %% on seeds %s" % (s, r["seeds_over_1_percent"]))
    print("('!': the target is missed (on the worst seed, or the median where the target says so);"
          " figures over the seeds flown)")


def markdown(rows):
    """The same tables in Markdown (median / worst; missed targets in bold)."""
    out, _ = tables(rows)
    text = []
    for title, ks, lines in out:
        text.append("| %s | seeds | %s |" % (title, " | ".join(ks)))
        text.append("|---" * (len(ks) + 2) + "|")
        for name, n, cells in lines:
            text.append("| %s | %d | %s |" % (name, n, " | ".join(
                ("**%.3g / %.3g**" if bad else "%.3g / %.3g") % (m, w) for m, w, bad in cells)))
        text.append("")
    return "\n".join(text)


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
    with open(os.path.splitext(dst)[0] + ".md", "w") as f:
        f.write(markdown(rows))


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
