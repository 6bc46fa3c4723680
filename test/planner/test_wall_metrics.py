#!/usr/bin/python3
"""The wall-following metrics of scripts/metrics_node.py on maps and paths with known answers.
Pure numpy/scipy (no topics); run by rostest (wall_metrics.test)."""
import math
import os
import sys
import tempfile
import unittest

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.realpath(__file__)), "..", "..", "scripts"))
import metrics_node as mn  # noqa: E402

RES = 0.05


def room(w=8.0, h=6.0, island=None):
    """A closed room [0, w] x [0, h] (0.1 m walls outside it), origin (-0.5, -0.5); optional
    square island (cx, cy, half)."""
    cols, rows = int(round((w + 1.0) / RES)), int(round((h + 1.0) / RES))
    occ = np.zeros((rows, cols), bool)
    free = np.ones((rows, cols), bool)
    x = -0.5 + (np.arange(cols) + 0.5) * RES
    y = -0.5 + (rows - 1 - np.arange(rows) + 0.5) * RES
    X, Y = np.meshgrid(x, y)
    inside = (X > 0) & (X < w) & (Y > 0) & (Y < h)
    wall = ~inside & (X > -0.1) & (X < w + 0.1) & (Y > -0.1) & (Y < h + 0.1)
    occ |= wall
    free &= inside
    if island is not None:
        cx, cy, half = island
        isl = (np.abs(X - cx) < half) & (np.abs(Y - cy) < half)
        occ |= isl
        free &= ~isl
    return occ, free, RES, (-0.5, -0.5)


def rows_from_path(xy, dt=0.02):
    """Truth rows (t, x, y, z, vx, vy, vz, vbx, vby) along a path sampled every dt."""
    v = np.gradient(xy, dt, axis=0)
    n = xy.shape[0]
    return np.column_stack([np.arange(n) * dt, xy, np.full(n, 1.5), v, np.zeros(n), np.zeros((n, 2))])


def line(p0, p1, speed=0.5, dt=0.02):
    n = max(2, int(np.hypot(*(np.subtract(p1, p0))) / (speed * dt)))
    return np.linspace(p0, p1, n)


class WallMetrics(unittest.TestCase):
    def test_wall_hold_on_the_followed_side_only(self):
        occ, free, res, origin = room()
        xy = line((2.5, 1.2), (5.5, 1.2))  # heading +x, the y = 0 wall 1.2 m on the right (end walls far)
        tr = rows_from_path(xy)
        hold, rms = mn.wall_hold(tr, occ, res, origin, "right", 1.2)
        self.assertGreater(hold, 0.95)
        self.assertLess(rms, 0.06)
        hold_l, rms_l = mn.wall_hold(tr, occ, res, origin, "left", 1.2)
        self.assertEqual(hold_l, 0.0)   # the y = 6 wall is 4.8 m away on the left
        self.assertIsNone(rms_l)
        xy2 = line((2.5, 2.0), (5.5, 2.0))  # 2.0 m from the wall: outside 1.2 +- 0.3
        hold2, rms2 = mn.wall_hold(rows_from_path(xy2), occ, res, origin, "right", 1.2)
        self.assertEqual(hold2, 0.0)
        self.assertAlmostEqual(rms2, 0.8, delta=0.06)

    def test_stuck_events_count_entries(self):
        still = np.tile([[3.0, 3.0]], (int(40 / 0.02), 1))
        moving = line((3.0, 3.0), (3.0 + 0.5 * 60, 3.0))
        tr = rows_from_path(np.vstack([still, moving]))
        self.assertEqual(mn.stuck_events(tr), 1)
        self.assertEqual(mn.stuck_events(rows_from_path(moving)), 0)
        # back and forth along 1.5 m for 60 s: stuck (net displacement), though it flies
        t = np.arange(0.0, 60.0, 0.02)
        shuttle = np.column_stack([3.0 + 0.75 * np.sin(0.5 * t), np.full(t.size, 3.0)])
        self.assertEqual(mn.stuck_events(rows_from_path(shuttle)), 1)

    def test_island_orbits_need_more_than_two_laps_round_an_obstacle(self):
        occ, free, res, origin = room(island=(4.0, 3.0, 0.4))
        def circle(cx, cy, r, laps):
            a = np.linspace(0.0, 2 * math.pi * laps, int(400 * laps))
            return np.column_stack([cx + r * np.cos(a), cy + r * np.sin(a)])
        three = mn.path_loops(circle(4.0, 3.0, 1.2, 3.2), occ, res, origin)
        self.assertEqual(mn.island_orbits(three), 1)
        two = mn.path_loops(circle(4.0, 3.0, 1.2, 2.2), occ, res, origin)
        self.assertEqual(mn.island_orbits(two), 0)
        # three laps round empty floor (no obstacle inside the loop): not an island orbit
        empty, _, _, _ = room()
        self.assertEqual(mn.island_orbits(mn.path_loops(circle(4.0, 3.0, 1.2, 3.2), empty, res, origin)), 0)

    def test_perimeter_coverage(self):
        occ, free, res, origin = room()
        around = np.vstack([line((1.0, 1.0), (7.0, 1.0)), line((7.0, 1.0), (7.0, 5.0)),
                            line((7.0, 5.0), (1.0, 5.0)), line((1.0, 5.0), (1.0, 1.0))])
        full = mn.perimeter_coverage(around, (1.0, 1.0), occ, free, res, origin)
        self.assertGreater(full, 0.97)
        part = mn.perimeter_coverage(line((1.0, 1.0), (7.0, 1.0)), (1.0, 1.0), occ, free, res, origin)
        # the 8 m wall plus 2 x 1.1 m of each end wall within 1.5 m of the path: 12.2 m of 28 m
        self.assertGreater(part, 0.38)
        self.assertLess(part, 0.5)

    def test_load_occupancy_reads_map_server_files(self):
        d = tempfile.mkdtemp()
        img = np.full((20, 30), 254, np.uint8)
        img[:, :2] = 0
        img[5:8, 10:12] = 205
        with open(os.path.join(d, "m.pgm"), "wb") as f:
            f.write(b"P5\n30 20\n255\n" + img.tobytes())
        with open(os.path.join(d, "m.yaml"), "w") as f:
            f.write("image: m.pgm\nresolution: 0.1\norigin: [1.0, 2.0, 0.0]\nnegate: 0\n"
                    "occupied_thresh: 0.65\nfree_thresh: 0.196\n")
        occ, free, res, origin = mn.load_occupancy(os.path.join(d, "m.yaml"))
        self.assertEqual(occ.sum(), 40)
        self.assertEqual((~occ & ~free).sum(), 6)  # unknown
        self.assertEqual((res, origin), (0.1, (1.0, 2.0)))

    def test_all_keys_from_a_flight(self):
        d = tempfile.mkdtemp()
        occ, free, res, origin = room()
        img = np.where(occ, 0, np.where(free, 254, 205)).astype(np.uint8)
        with open(os.path.join(d, "r.pgm"), "wb") as f:
            f.write(b"P5\n%d %d\n255\n" % (img.shape[1], img.shape[0]) + img.tobytes())
        with open(os.path.join(d, "r.yaml"), "w") as f:
            f.write("image: r.pgm\nresolution: 0.05\norigin: [-0.5, -0.5, 0.0]\nnegate: 0\n"
                    "occupied_thresh: 0.65\nfree_thresh: 0.196\n")
        xy = np.vstack([line((1.2, 1.2), (6.8, 1.2)), line((6.8, 1.2), (6.8, 4.8))])
        m = mn.wall_following_metrics(rows_from_path(xy), os.path.join(d, "r.yaml"), "right", 1.2, (1.2, 1.2))
        self.assertEqual(sorted(m), ["island_orbits", "perimeter_coverage", "standoff_rms_m", "stuck_events",
                                     "wall_hold_fraction"])
        self.assertGreater(m["wall_hold_fraction"], 0.8)
        self.assertEqual(m["stuck_events"], 0)
        self.assertEqual(m["island_orbits"], 0)
        self.assertIsNone(mn.wall_following_metrics(rows_from_path(xy), "", "right", 1.2, None)["wall_hold_fraction"])


if __name__ == "__main__":
    import rostest
    rostest.rosrun("uav_indoor_nav", "wall_metrics", WallMetrics)
