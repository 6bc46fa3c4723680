#!/usr/bin/python3
"""The bench's flight summary (scripts/flight_rows.py) on rows with known answers: median and
worst, a missing flight, a target on the median, the real floors' clearance, bad lines.
Pure Python (no topics); run by rostest (flight_rows.test)."""
import json
import os
import subprocess
import sys
import tempfile
import unittest

SCRIPTS = os.path.join(os.path.dirname(os.path.realpath(__file__)), "..", "..", "scripts")
sys.path.insert(0, SCRIPTS)
import flight_rows as fr  # noqa: E402


def wall(flight, seed, **kw):
    m = {"flight": flight, "seed": seed, "realism": "real", "mode": "wall_follow",
         "flow_velocity_rmse_mps": 0.02, "est_velocity_rmse_mps": 0.02, "est_height_rmse_m": 0.02,
         "drift_percent": 0.3, "ate_rmse_m": 0.1, "collisions": 0, "min_clearance_m": 0.9,
         "loop_closed": True, "flow_valid_fraction": 1.0, "real_time_factor": 2.5, "lockstep_timeouts": 0,
         "wall_hold_fraction": 0.9, "standoff_rms_m": 0.1, "stuck_events": 0, "island_orbits": 0,
         "perimeter_coverage": 0.5}
    m.update(kw)
    return m


def by_metric(rows, stage):
    return {r["metric"]: r for r in rows if r["stage"] == stage}


class FlightRows(unittest.TestCase):
    def test_median_worst_and_the_worst_seed(self):
        flights = {("real", "hall_left"): [wall("hall_left", s, drift_percent=d)
                                           for s, d in ((1, 0.2), (2, 1.4), (3, 0.5))]}
        d = by_metric(fr.summarise(flights), "flight hall_left [real]")
        self.assertAlmostEqual(d["drift_percent median"]["value"], 0.5)
        self.assertAlmostEqual(d["drift_percent worst"]["value"], 1.4)
        self.assertEqual(d["drift_percent worst"]["worst_seed"], 2)
        self.assertFalse(d["drift_percent worst"]["pass"])
        self.assertEqual(d["drift_percent worst"]["seeds_over_1_percent"], [2])
        self.assertTrue(d["seeds_flown"]["pass"])

    def test_a_missing_flight_is_counted_not_dropped(self):
        flights = {("real", "hall_left"): [wall("hall_left", 1),
                                           {"flight": "hall_left", "seed": 2, "realism": "real", "missing": True}]}
        d = by_metric(fr.summarise(flights), "flight hall_left [real]")
        self.assertEqual(d["seeds_flown"]["value"], 1.0)
        self.assertFalse(d["seeds_flown"]["pass"])
        self.assertEqual(d["seeds_flown"]["seeds"], [1, 2])

    def test_an_unmeasured_metric_fails_its_target(self):
        flights = {("real", "hall_left"): [wall("hall_left", 1), wall("hall_left", 2, est_height_rmse_m=None)]}
        d = by_metric(fr.summarise(flights), "flight hall_left [real]")
        self.assertFalse(d["est_height_rmse_m worst"]["pass"])

    def test_wall_hold_is_checked_on_the_median(self):
        holds = (0.5, 0.85, 0.9)  # worst 0.5, median 0.85 >= 0.8: passes
        flights = {("real", "office_left"): [wall("office_left", s, wall_hold_fraction=h) for s, h in enumerate(holds)]}
        d = by_metric(fr.summarise(flights), "flight office_left [real]")
        self.assertTrue(d["wall_hold_fraction median"]["pass"])
        self.assertEqual(d["wall_hold_fraction median"]["target"], "median >= 0.8")
        self.assertTrue(d["wall_hold_fraction worst"]["pass"])
        holds = (0.5, 0.7, 0.9)
        flights = {("real", "office_left"): [wall("office_left", s, wall_hold_fraction=h) for s, h in enumerate(holds)]}
        d = by_metric(fr.summarise(flights), "flight office_left [real]")
        self.assertFalse(d["wall_hold_fraction median"]["pass"])

    def test_real_floors_have_the_passage_clearance_target(self):
        rows = fr.summarise({("real", "office_left"): [wall("office_left", 1, min_clearance_m=0.57)],
                             ("real", "hall_left"): [wall("hall_left", 1, min_clearance_m=0.57)]})
        self.assertTrue(by_metric(rows, "flight office_left [real]")["min_clearance_m worst"]["pass"])
        self.assertFalse(by_metric(rows, "flight hall_left [real]")["min_clearance_m worst"]["pass"])

    def test_markdown_marks_a_missed_target(self):
        rows = fr.summarise({("real", "hall_left"): [wall("hall_left", 1, collisions=2)]})
        md = fr.markdown(rows)
        self.assertIn("| planner | seeds | collisions |", md)
        self.assertIn("**2 / 2**", md)

    def test_bad_lines_are_named(self):
        with tempfile.TemporaryDirectory() as d:
            src = os.path.join(d, "rows.jsonl")
            for text, expect in (('{"flight": "a", "seed": 1}\nnot json\n', "line 2 is not JSON"),
                                 ('{"seed": 1}\n', "line 1 has no 'flight' key")):
                with open(src, "w") as f:
                    f.write(text)
                p = subprocess.run([sys.executable, os.path.join(SCRIPTS, "flight_rows.py"), src,
                                    os.path.join(d, "out.json")], capture_output=True, text=True)
                self.assertNotEqual(p.returncode, 0)
                self.assertIn(expect, p.stderr)

    def test_the_tables_are_written_beside_the_json(self):
        with tempfile.TemporaryDirectory() as d:
            src = os.path.join(d, "rows.jsonl")
            with open(src, "w") as f:
                f.write(json.dumps(wall("hall_left", 1)) + "\n")
            subprocess.run([sys.executable, os.path.join(SCRIPTS, "flight_rows.py"), src,
                            os.path.join(d, "bench_flights.json")], check=True, capture_output=True)
            with open(os.path.join(d, "bench_flights.md")) as f:
                self.assertIn("| hall_left [real] | 1 |", f.read())


if __name__ == "__main__":
    import rosunit
    rosunit.unitrun("uav_indoor_nav", "flight_rows", FlightRows)
