#!/usr/bin/python3
"""The flight-metric definitions of scripts/metrics_node.py on records with known answers.
Pure numpy (no topics); run by rostest (metrics_definitions.test)."""
import os
import subprocess
import sys
import unittest

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.realpath(__file__)), "..", "..", "scripts"))
import metrics_node as mn  # noqa: E402


def truth_rows(t, xy, z=1.5, v_body=(0.0, 0.0), v_world=None):
    """Rows (t, x, y, z, vx, vy, vz world, vbx, vby body)."""
    n = len(t)
    vw = np.zeros((n, 3)) if v_world is None else np.asarray(v_world, dtype=float)
    return np.column_stack([t, xy[:, 0], xy[:, 1], np.full(n, z), vw, np.tile(v_body, (n, 1))])


class Definitions(unittest.TestCase):
    def test_contacts_count_entries_not_samples(self):
        c = np.array([1.0, 0.4, 0.3, 0.5, 0.42, 0.42, 1.0, 0.43])
        self.assertEqual(mn.contact_events(c, 0.43), 2)  # 0.43 itself is not a contact
        self.assertEqual(mn.contact_events(np.array([0.2, 0.2, 1.0]), 0.43), 1)
        self.assertEqual(mn.contact_events(np.array([]), 0.43), 0)

    def test_loop_needs_leaving_then_returning(self):
        self.assertFalse(mn.loop_closed(np.array([0.0, 1.0, 0.5, 0.1]), 5.0, 1.5))   # never left
        self.assertFalse(mn.loop_closed(np.array([0.0, 6.0, 4.0, 2.0]), 5.0, 1.5))   # not back
        self.assertTrue(mn.loop_closed(np.array([0.0, 3.0, 5.1, 3.0, 1.4]), 5.0, 1.5))

    def test_cpp_rules_agree(self):
        # The planner's loop harness scores contacts and loop closure with common/flight_events.h;
        # on random walks past obstacles both forms give the same answers (a rule changed in one
        # and not the other fails here).
        defs = os.path.join(os.path.dirname(os.path.realpath(__file__)), "..", "..", "config", "metrics.yaml")
        exe = subprocess.check_output(["catkin_find", "--first-only", "--libexec", "uav_indoor_nav",
                                       "flight_events_score"], universal_newlines=True).strip()
        self.assertTrue(os.access(exe, os.X_OK), "flight_events_score not built: %r" % exe)
        rng = np.random.default_rng(5)
        seen = set()
        for k in range(40):
            n = int(rng.integers(50, 400))
            start = rng.uniform(-3.0, 3.0, 2)
            xy = start + np.cumsum(rng.normal(0.0, 0.25, (n, 2)), axis=0)
            if k % 4 == 0:
                xy[-5:] = start + rng.normal(0.0, 0.3, (5, 2))  # some come back
            clr = np.abs(rng.normal(0.6, 0.25, n))
            r = np.hypot(xy[:, 0] - start[0], xy[:, 1] - start[1])
            want = (mn.contact_events(clr, mn.DEFS["body_radius"]),
                    mn.loop_closed(r, mn.DEFS["loop_leave_m"], mn.DEFS["loop_return_m"]))
            lines = "".join("%.17g %.17g %.17g\n" % (a, b, c) for (a, b), c in zip(xy, clr))
            p = subprocess.run([exe, "--defs", defs, "--start",
                                repr(start[0]), repr(start[1])], input=lines, stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, universal_newlines=True, timeout=60)
            self.assertEqual(p.returncode, 0, p.stderr)
            f = p.stdout.split()
            self.assertEqual(int(f[1]), n)
            self.assertEqual((int(f[3]), bool(int(f[5]))), want, "series %d" % k)
            seen.add(want[1])
        self.assertEqual(seen, {True, False})  # both outcomes exercised

    def test_drift_is_the_worst_ratio_after_10m(self):
        err = np.array([0.5, 0.5, 0.3, 0.6])
        dist = np.array([2.0, 10.0, 15.0, 30.0])
        self.assertAlmostEqual(mn.drift_percent(err, dist, 10.0), 5.0)  # 0.5 at 10 m, not 0.5 at 2 m
        self.assertIsNone(mn.drift_percent(err[:1], dist[:1], 10.0))

    def test_hover_rms_skips_start_and_push_window_and_recovery_time(self):
        t = np.arange(0.0, 20.0 + 1e-9, 0.02)
        r = np.full(t.size, 0.01)
        r[t < 2.0] = 5.0                      # take-off transient: left out
        r[(t >= 6.0) & (t < 9.0)] = 0.5        # push at 6 s, back within 0.2 m at 9 s
        r[(t >= 9.0) & (t <= 14.0)] = 0.1     # inside 0.2 m but in the 8 s window: left out
        d = mn.Definitions(mode="hover", push_at=6.0)
        rms, rec, ok = mn.hover_figures(t, r, d)
        self.assertAlmostEqual(rms, 0.01)
        self.assertAlmostEqual(rec, 3.0, places=6)
        self.assertTrue(ok)
        # A step at 16 s (r measured from the stepped hold point) ends the push's window.
        r_step = r.copy()
        r_step[(t >= 16.0) & (t < 18.0)] = 0.8
        self.assertAlmostEqual(mn.hover_figures(t, r_step, mn.Definitions(mode="hover", push_at=6.0, step_at=16.0))[1],
                               3.0, places=6)
        self.assertAlmostEqual(mn.hover_figures(t, r_step, d)[1], 12.0, places=6)  # without the step: the last exit
        r[-1] = 0.3                          # out again at the end: never recovered "to stay"
        self.assertEqual(mn.hover_figures(t, r, d)[1:], (None, False))
        self.assertEqual(mn.hover_figures(t, r, mn.Definitions(mode="hover"))[1:], (None, None))

    def test_step_overshoot_and_settling_along_the_step(self):
        # A 1 m step at 5 s along the frame's x axis, which points along map +y: the truth goes
        # to 1.2 m (0.2 m overshoot), comes back within 0.05 m of the new hold at 9 s and stays.
        t = np.arange(0.0, 20.0 + 1e-9, 0.02)
        start = np.array([2.0, 3.0])
        along = np.zeros(t.size)
        along[(t >= 5.0) & (t < 7.0)] = 1.2
        along[(t >= 7.0) & (t < 9.0)] = 0.9
        along[t >= 9.0] = 1.01
        xy = start + np.column_stack([np.full(t.size, 0.003), along])
        d = mn.Definitions(mode="hover", step_at=5.0, step_m=1.0, step_dir=np.array([0.0, 1.0]))
        ov, ts = mn.step_figures(t, xy, start, d)
        self.assertAlmostEqual(ov, 0.2, places=9)
        self.assertAlmostEqual(ts, 4.0, places=6)
        m, _ = mn.flight_metrics(truth_rows(t, xy), None, np.zeros((0, 2)), np.zeros((0, 3)), 0, 0, start, d)
        self.assertAlmostEqual(m["step_overshoot_m"], 0.2, places=4)
        self.assertAlmostEqual(m["step_settling_s"], 4.0, places=3)
        # From the new hold point, outside [5, 13] s: before the step 0.003 m, after it 0.01 m.
        keep = (t >= 2.0) & ~((t >= 5.0) & (t <= 13.0))
        expect = np.sqrt(np.mean(np.where(t[keep] < 5.0, 0.003, np.hypot(0.003, 0.01)) ** 2))
        self.assertAlmostEqual(m["hover_rms_m"], expect, places=6)
        xy[-1, 1] = start[1] + 0.9           # out of the 5 % band at the end: never settled
        self.assertIsNone(mn.step_figures(t, xy, start, d)[1])
        self.assertEqual(mn.step_figures(t, xy, start, mn.Definitions(mode="hover")), (None, None))

    def test_flight_figures_on_a_known_flight(self):
        # 40 s along +x at 0.5 m/s from the start (2, 3); the estimate is 2 % of the distance off
        # in y, 0.1 m high, its velocity 0.1 m/s fast; flow 0.05 m/s off; one contact.
        t = np.arange(0.0, 40.0 + 1e-9, 0.02)
        start = np.array([2.0, 3.0])
        xy = start + np.column_stack([0.5 * t, np.zeros_like(t)])
        truth = truth_rows(t, xy, v_body=(0.5, 0.0), v_world=np.tile([0.5, 0.0, 0.0], (t.size, 1)))
        d_flown = 0.5 * t
        est = np.column_stack([t, xy[:, 0], xy[:, 1] + 0.02 * d_flown, np.full(t.size, 1.6),
                               np.full(t.size, 0.6), np.zeros(t.size), np.zeros(t.size)])
        tf = t[::3][:-1] + 0.01
        flow = np.column_stack([tf, np.full(tf.size, 0.55), np.zeros(tf.size)])
        clr = np.column_stack([t, np.where((t > 10) & (t < 11), 0.3, 1.0)])
        m, pushed = mn.flight_metrics(truth, est, clr, flow, 10, 8, start, mn.Definitions())
        self.assertAlmostEqual(m["distance_flown_m"], 20.0, places=6)
        self.assertEqual(m["collisions"], 1)
        self.assertAlmostEqual(m["min_clearance_m"], 0.3)
        self.assertFalse(m["loop_closed"])
        self.assertAlmostEqual(m["flow_velocity_rmse_mps"], 0.05, places=9)
        self.assertAlmostEqual(m["flow_valid_fraction"], 0.8)
        self.assertAlmostEqual(m["est_velocity_rmse_mps"], 0.1, places=9)
        self.assertAlmostEqual(m["est_height_rmse_m"], 0.1, places=9)
        self.assertAlmostEqual(m["position_drift_m"], 0.4, places=6)
        self.assertAlmostEqual(m["drift_percent"], 2.0, places=3)
        # RMS of a linear ramp 0..0.4 sampled uniformly: 0.4 / sqrt(3).
        self.assertAlmostEqual(m["ate_rmse_m"], 0.4 / np.sqrt(3.0), places=3)
        self.assertNotIn("hover_rms_m", m)
        self.assertIsNone(pushed)

    def test_missing_inputs_give_no_figures(self):
        t = np.arange(0.0, 1.0, 0.02)
        truth = truth_rows(t, np.zeros((t.size, 2)))
        m, _ = mn.flight_metrics(truth, None, np.zeros((0, 2)), np.zeros((0, 3)), 0, 0, np.zeros(2),
                                 mn.Definitions(mode="hover"))
        for k in ("collisions", "flow_velocity_rmse_mps", "flow_valid_fraction", "ate_rmse_m",
                  "drift_percent", "est_height_rmse_m"):
            self.assertNotIn(k, m)
        self.assertEqual(m["distance_flown_m"], 0.0)


if __name__ == "__main__":
    import rosunit
    rosunit.unitrun("uav_indoor_nav", "metrics_definitions", Definitions)
