#!/usr/bin/python3
"""Identification end to end: fly mode:=identify (shortened sweep) with scripts/fly on its own
master, run identify on the bag, design_gains on the model; then the bad inputs, each with one
clear line and nothing written."""
import os
import random
import shutil
import socket
import subprocess
import tempfile
import unittest

import rosbag
import rospkg
import rostest
import yaml

PKG = rospkg.RosPack().get_path("uav_indoor_nav")
FLY = os.path.join(PKG, "scripts", "fly")


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def run(*cmd, timeout=120):
    p = subprocess.run(["rosrun", "uav_indoor_nav"] + list(cmd), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                       timeout=timeout, universal_newlines=True)
    return p.returncode, p.stdout, p.stderr


class IdentifyEndToEnd(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir = tempfile.mkdtemp(prefix="identify_e2e_")
        port = free_port()
        env = dict(os.environ, ROS_MASTER_URI="http://127.0.0.1:%d" % port)
        # 2 s settle + 20 s sweep + 6 s held out, from the air, the light vehicle, the real twin.
        p = subprocess.run([FLY, "-p", str(port), "uav_indoor_nav", "sim.launch", "mode:=identify", "start:=air",
                            "vehicle:=light", "duration:=31", "identify_sweep_s:=20", "identify_validation_s:=6",
                            "results_dir:=" + cls.dir], env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                           timeout=240, universal_newlines=True)
        cls.fly_rc, cls.fly_out = p.returncode, p.stdout
        cls.bag = os.path.join(cls.dir, "flight.bag")

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.dir, ignore_errors=True)

    def test_1_identify_and_design(self):
        self.assertEqual(self.fly_rc, 0, self.fly_out[-3000:])
        self.assertIn("identify: done", self.fly_out)
        out = os.path.join(self.dir, "id")
        rc, so, se = run("identify", "--bag", self.bag, "--out", out)
        self.assertEqual(rc, 0, so + se)
        for f in ("identified.yaml", "frf_lat_stick_angle.csv", "frf_lat_angle_velocity.csv",
                  "bode_lat_stick_angle.png", "bode_lat_angle_velocity.png"):
            self.assertTrue(os.path.isfile(os.path.join(out, f)), f + "\n" + so + se)
        with open(os.path.join(out, "identified.yaml")) as f:
            model = yaml.safe_load(f)
        with open(os.path.join(PKG, "config", "vehicles", "light.yaml")) as f:
            light = yaml.safe_load(f)
        # The shortened sweep on the real twin still gets H1's DC gain within 5 % (H2 from the
        # estimate's velocity is not that good under the twin's drafts: docs/identification.md).
        dc = model["h1_num"][0] / model["h1_den"][-1]
        dc_true = light["h1_num"][0] / light["h1_den"][-1]
        self.assertLess(abs(dc / dc_true - 1.0), 0.05, so)
        self.assertIn("held-out VAF", so)
        gains = os.path.join(self.dir, "gains.yaml")
        rc, so2, se2 = run("design_gains", "--model", os.path.join(out, "identified.yaml"), "--out", gains)
        self.assertEqual(rc, 0, so2 + se2)
        self.assertIn("phase margin", so2)
        with open(gains) as f:
            g = yaml.safe_load(f)
        for k in ("f1", "f2", "f3", "f4", "f5", "h1_den", "h2_pole_per_s"):
            self.assertIn(k, g)
        # Light: more tilt per stick than the paper's, so smaller horizontal gains than Table I.
        self.assertLess(abs(g["f2"]), 0.4614)
        # Margins that fail (a bandwidth too high for the model): one line, no file.
        bad = os.path.join(self.dir, "too_fast.yaml")
        rc, so3, se3 = run("design_gains", "--model", os.path.join(out, "identified.yaml"), "--out", bad,
                           "--bandwidth", "6", "--damping", "0.7")
        self.assertEqual(rc, 3, so3 + se3)
        self.assertEqual(len(se3.strip().splitlines()), 1, se3)  # one line
        self.assertIn("margins fail", se3)
        self.assertFalse(os.path.exists(bad))

    def copy_bag(self, path, keep=lambda topic, msg, t: True, change=None):
        with rosbag.Bag(self.bag) as src, rosbag.Bag(path, "w") as dst:
            for topic, msg, t in src.read_messages():
                if not keep(topic, msg, t):
                    continue
                if change:
                    change(topic, msg)
                dst.write(topic, msg, t)

    def expect_refused(self, bag, words):
        out = os.path.join(self.dir, "refused_" + os.path.basename(bag))
        rc, so, se = run("identify", "--bag", bag, "--out", out, "--no_plots")
        self.assertEqual(rc, 2, so + se)
        self.assertEqual(len(se.strip().splitlines()), 1, se)
        for w in words:
            self.assertIn(w, se)
        self.assertFalse(os.path.exists(out), "identify wrote %s on a refused input" % out)

    def test_2_bag_without_the_topics(self):
        self.assertTrue(os.path.isfile(self.bag), self.fly_out[-2000:])
        bag = os.path.join(self.dir, "no_topics.bag")
        self.copy_bag(bag, keep=lambda topic, m, t: topic == "/odom")
        self.expect_refused(bag, ["has no /control/input, /identify/excitation, /imu/data", "mode:=identify"])

    def test_3_sweep_too_short(self):
        self.assertTrue(os.path.isfile(self.bag), self.fly_out[-2000:])
        with rosbag.Bag(self.bag) as b:
            start = min(m.header.stamp.to_sec() for _, m, _ in b.read_messages(["/identify/excitation"])
                        if m.header.frame_id.endswith("/fit"))
        bag = os.path.join(self.dir, "short.bag")
        self.copy_bag(bag, keep=lambda topic, m, t: not hasattr(m, "header") or m.header.stamp.to_sec() < start + 6.0)
        self.expect_refused(bag, ["too short"])

    def test_4_sweep_without_coherence(self):
        self.assertTrue(os.path.isfile(self.bag), self.fly_out[-2000:])
        rng = random.Random(5)

        def scramble(topic, m):  # the stick the fit sees, replaced by noise the vehicle never got
            if topic == "/control/input":
                m.lat = rng.uniform(-0.08, 0.08)

        bag = os.path.join(self.dir, "incoherent.bag")
        self.copy_bag(bag, change=scramble)
        self.expect_refused(bag, ["too small for coherence"])

    def test_5_bad_gains_file_stops_the_controller(self):
        # controller_gains:= with a key missing: one FATAL line naming the file and the key.
        bad = os.path.join(self.dir, "bad_gains.yaml")
        with open(bad, "w") as f:
            f.write("f1: -0.3\nf2: -0.46\nf4: 0.07\nf5: -0.49\n")
        # The controller nodelet on its own, on this test's master: it refuses to load.
        p = subprocess.run(["rosrun", "nodelet", "nodelet", "standalone", "uav_indoor_nav/ControllerNodelet",
                            "__name:=bad_gains_controller", "_gains_file:=" + bad], stdout=subprocess.PIPE,
                           stderr=subprocess.STDOUT, timeout=60, universal_newlines=True)
        self.assertNotEqual(p.returncode, 0, p.stdout[-2000:])
        self.assertIn("controller gains %s: missing key f3" % bad, p.stdout)

if __name__ == "__main__":
    rostest.rosrun("uav_indoor_nav", "identify_e2e", IdentifyEndToEnd)
