#!/usr/bin/python3
"""An identification flight (sim.launch mode:=identify) on its own ROS master, run to its end
(the session finishes, metrics_node lands, the launch exits and the bag is closed); then checks
the recorded bag and metrics.json:
  ~args             sim.launch args (space separated), besides mode, results_dir, record
  ~expect_sequence  status lines that must appear in this order on /ident/status (others may
                    come between them), comma separated
  ~expect_final     prefix of the last status line ("done", "aborted: box")
  ~bag_topics       topics the bag must hold, each with at least one message
  ~return_radius_m  if > 0: after the last status, ground truth must come back within this
                    horizontal distance of where it was when the first "settle" began
                    (the box centre) before the landing starts
  ~timeout          wall seconds for the flight
  ~identify_args    if set: the offline `identify` command is run on the bag with these args
                    (the end-to-end chain) and must exit 0 and write model.yaml; then
  ~h1_wn_true, ~h1_max_error  H1's fitted natural frequency (fit_report.yaml, each channel
                    flown) must be within h1_max_error (relative) of h1_wn_true [rad/s]
Each flight runs on a free port (roslaunch -p); the rostest master only hosts this test."""
import json
import math
import os
import socket
import subprocess
import sys
import tempfile
import unittest

import rosbag
import yaml
import rospy
import rostest


def free_port():
    with socket.socket() as s:
        s.bind(("localhost", 0))
        return s.getsockname()[1]


class IdentifyFlight(unittest.TestCase):
    def test_flight(self):
        args = rospy.get_param("~args", "").split()
        sequence = [s.strip() for s in rospy.get_param("~expect_sequence", "").split(",") if s.strip()]
        final = rospy.get_param("~expect_final", "done")
        topics = rospy.get_param("~bag_topics", "").split()
        radius = float(rospy.get_param("~return_radius_m", 0.0))
        timeout = float(rospy.get_param("~timeout", 300.0))
        work = tempfile.mkdtemp(prefix="uav_identify_")
        port = free_port()
        env = dict(os.environ, ROS_MASTER_URI="http://localhost:%d" % port)
        log_path = os.path.join(work, "launch.log")
        with open(log_path, "w") as log:
            rc = subprocess.run(["roslaunch", "-p", str(port), "uav_indoor_nav", "sim.launch", "mode:=identify",
                                 "results_dir:=" + work, "record:=true"] + args,
                                env=env, stdout=log, stderr=subprocess.STDOUT, timeout=timeout).returncode
        self.assertEqual(rc, 0, "sim.launch exited with %d (log %s)" % (rc, log_path))
        bag_path = os.path.join(work, "flight.bag")
        self.assertTrue(os.path.exists(bag_path), "no %s (log %s)" % (bag_path, log_path))
        with open(os.path.join(work, "metrics.json")) as f:
            m = json.load(f)

        status, truth, counts, land_t = [], [], {}, None
        with rosbag.Bag(bag_path) as bag:
            info = bag.get_type_and_topic_info().topics
            for t in topics:
                counts[t] = info[t].message_count if t in info else 0
            for topic, msg, t in bag.read_messages(topics=["/ident/status", "/ground_truth/odom", "/flight/state"]):
                if topic == "/ident/status":
                    status.append((t.to_sec(), msg.data))
                elif topic == "/ground_truth/odom":
                    p = msg.pose.pose.position
                    truth.append((msg.header.stamp.to_sec(), p.x, p.y))
                elif msg.state_name == "landing" and land_t is None:
                    land_t = msg.header.stamp.to_sec()
        print("status: %s" % status)
        print("bag counts: %s" % counts)
        for t in topics:
            self.assertGreater(counts[t], 0, "the bag has no %s" % t)
        lines = [s for _, s in status]
        i = 0
        for line in lines:
            if i < len(sequence) and line == sequence[i]:
                i += 1
        self.assertEqual(i, len(sequence), "status %s does not contain %s in order" % (lines, sequence))
        self.assertTrue(lines and lines[-1].startswith(final), "last status %s, expected %s..." % (lines[-1:], final))
        self.assertEqual(m.get("ident_status"), lines[-1])
        self.assertEqual(m.get("collisions"), 0)
        self.assertTrue(m.get("landed"), "not landed: %s" % m.get("flight_states"))
        identify_args = rospy.get_param("~identify_args", "").split()
        if identify_args:
            out = os.path.join(work, "ident")
            res = subprocess.run(["rosrun", "uav_indoor_nav", "identify", bag_path, "--out", out] + identify_args,
                                 stdout=subprocess.PIPE, stderr=subprocess.STDOUT, universal_newlines=True, timeout=300)
            print(res.stdout)
            self.assertEqual(res.returncode, 0, "identify exited with %d: %s" % (res.returncode, res.stdout[-400:]))
            self.assertTrue(os.path.exists(os.path.join(out, "model.yaml")), "identify wrote no model.yaml")
            wn_true = float(rospy.get_param("~h1_wn_true", 0.0))
            if wn_true > 0.0:
                with open(os.path.join(out, "fit_report.yaml")) as f:
                    report = yaml.safe_load(f)
                wns = [c["H1"]["natural_frequency_rad_s"]["value"] for c in report["channels"].values() if "H1" in c]
                self.assertTrue(wns, "no H1 fit in %s" % report)
                for wn in wns:
                    print("H1 natural frequency %.3f rad/s (vehicle file %.3f)" % (wn, wn_true))
                    self.assertLess(abs(wn / wn_true - 1.0), float(rospy.get_param("~h1_max_error", 0.05)))
        if radius > 0.0:
            t_settle = next(t for t, s in status if s.startswith("settle"))
            t_end = status[-1][0]
            start = min(truth, key=lambda r: abs(r[0] - t_settle))
            after = [r for r in truth if r[0] >= t_end and (land_t is None or r[0] <= land_t)]
            self.assertTrue(after, "no ground truth between the end of the session and the landing")
            dist = [math.hypot(r[1] - start[1], r[2] - start[2]) for r in after]
            print("distance from the start after the session: max %.3f m, at the landing %.3f m" % (max(dist), dist[-1]))
            self.assertLess(dist[-1], radius, "%.3f m from the start when the landing began" % dist[-1])


if __name__ == "__main__":
    rospy.init_node("identify_flight_checker")
    rostest.rosrun("uav_indoor_nav", "identify_flight_checker", IdentifyFlight, sys.argv)
