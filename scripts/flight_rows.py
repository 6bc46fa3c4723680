#!/usr/bin/env python3
"""Turns flight metrics (one JSON object a line) into bench rows with the issues' targets."""
import json
import sys

# metric: (target text, check)
WALL = {
    "loop_closed": ("true", lambda v: v is True),
    "collisions": ("0", lambda v: v == 0),
    "min_clearance_m": (">= 0.6", lambda v: v is not None and v >= 0.6),
    "drift_percent": ("<= 1.0", lambda v: v is not None and v <= 1.0),
    "flow_velocity_rmse_mps": ("<= 0.05", lambda v: v is not None and v <= 0.05),
    "flow_valid_fraction": (">= 0.95", lambda v: v is not None and v >= 0.95),
    "est_velocity_rmse_mps": ("<= 0.05", lambda v: v is not None and v <= 0.05),
    "est_height_rmse_m": ("<= 0.10", lambda v: v is not None and v <= 0.10),
    "ate_rmse_m": ("", lambda v: True),
    "distance_flown_m": ("", lambda v: True),
    "real_time_factor": (">= 1.5", lambda v: v is not None and v >= 1.5),
}
HOVER = {
    "hover_rms_m": ("<= 0.10", lambda v: v is not None and v <= 0.10),
    "push_recovery_s": ("<= 6", lambda v: v is not None and v <= 6.0),
    "est_velocity_rmse_mps": ("<= 0.05", lambda v: v is not None and v <= 0.05),
    "est_height_rmse_m": ("<= 0.10", lambda v: v is not None and v <= 0.10),
    "real_time_factor": (">= 1.5", lambda v: v is not None and v >= 1.5),
}


def main(src, dst):
    rows = []
    with open(src) as f:
        for line in f:
            m = json.loads(line)
            stage = "flight " + m["flight"]
            if m.get("missing"):
                rows.append({"stage": stage, "metric": "metrics.json", "value": 0, "unit": "", "target": "written",
                             "pass": False})
                continue
            table = HOVER if m.get("mode") == "hover" else WALL
            for key, (target, ok) in table.items():
                v = m.get(key)
                value = float(v) if isinstance(v, (int, float)) else (float("nan") if v is None else float(bool(v)))
                rows.append({"stage": stage, "metric": key, "value": value, "unit": "",
                             "target": target, "pass": bool(ok(v))})
    with open(dst, "w") as f:
        json.dump(rows, f, indent=1)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
