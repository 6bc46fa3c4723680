#!/usr/bin/python3
"""Records a simulated flight whose camera and laser are mounted off the defaults
(test/system/sim_mounted.launch), replays it through flow and estimator (replay.launch), and
checks that the replay used the bag's own mountings: the bag's /tf_static holds them, the
replayed flow says it took the camera mounting from TF (the recorded one, not the default),
and the replayed estimate matches the live one within ~tolerance_m at every common stamp.
Replayed with metrics:=false, as a real vehicle's bag (no ground truth) is.
(With the default mounting, the replayed flow would turn the velocity by 90 degrees.)
Each flight runs on its own ROS master (roslaunch -p); the rostest master only hosts this test."""
import math
import os
import random
import re
import shutil
import subprocess
import sys
import tempfile
import unittest

import rosbag
import rospy
import rostest

CAMERA_T = (0.05, 0.0, 0.0)  # sim_mounted.launch's camera_mount translation [m]


def launch(args, port, log_path, timeout_s):
    env = dict(os.environ, ROS_MASTER_URI="http://localhost:%d" % port)
    with open(log_path, "w") as log:
        return subprocess.run(["roslaunch", "-p", str(port)] + args, env=env, stdout=log,
                              stderr=subprocess.STDOUT, timeout=timeout_s).returncode


def odom_by_stamp(bag_path, topic):
    with rosbag.Bag(bag_path) as bag:
        return {m.header.stamp.to_nsec(): (m.pose.pose.position.x, m.pose.pose.position.y)
                for _, m, _ in bag.read_messages(topics=[topic])}


def static_tf(bag_path):
    with rosbag.Bag(bag_path) as bag:
        return {(t.header.frame_id, t.child_frame_id): t.transform for _, m, _ in bag.read_messages(topics=["/tf_static"])
                for t in m.transforms}


def mounting_lines(log_path):
    with open(log_path) as f:
        return re.findall(r"flow: camera mounting base_link -> camera_optical from TF, t = \(([-0-9.]+), ([-0-9.]+), "
                          r"([-0-9.]+)\)", f.read())


class ReplayUsesBagMounts(unittest.TestCase):
    def test_replay_with_recorded_mounts(self):
        duration = float(rospy.get_param("~duration", 10.0))
        tolerance = float(rospy.get_param("~tolerance_m", 0.05))
        work = tempfile.mkdtemp(prefix="uav_replay_mounts_")
        live_dir, replay_dir = os.path.join(work, "live"), os.path.join(work, "replay")
        os.makedirs(live_dir)
        os.makedirs(replay_dir)
        port = 15000 + random.Random(os.getpid()).randrange(2000)
        here = os.path.dirname(os.path.abspath(__file__))
        live_log, replay_log = os.path.join(live_dir, "launch.log"), os.path.join(replay_dir, "launch.log")
        rc = launch([os.path.join(here, "sim_mounted.launch"), "duration:=%g" % duration, "results_dir:=" + live_dir],
                    port, live_log, 600)
        bag = os.path.join(live_dir, "flight.bag")
        self.assertTrue(os.path.exists(bag), "no flight.bag recorded (exit %d); see %s" % (rc, live_log))
        tfs = static_tf(bag)
        cam = tfs.get(("base_link", "camera_optical"))
        self.assertIsNotNone(cam, "the bag has no static TF base_link -> camera_optical: %s" % list(tfs))
        self.assertAlmostEqual(cam.translation.x, CAMERA_T[0], places=6,
                               msg="the bag's camera mounting is not sim_mounted.launch's (x = %.3f)" % cam.translation.x)
        live_mount = mounting_lines(live_log)
        self.assertTrue(live_mount and abs(float(live_mount[0][0]) - CAMERA_T[0]) < 1e-3,
                        "the live flow did not take the recorded camera mounting from TF: %s" % live_mount)

        # metrics:=false, as for a real vehicle's bag (no ground truth): the mountings must still
        # come from the bag.
        rc = launch(["uav_indoor_nav", "replay.launch", "bag:=" + bag, "duration:=%g" % (duration - 1.0),
                     "metrics:=false", "laser_odom:=false", "results_dir:=" + replay_dir], port + 1, replay_log, 600)
        replay_bag = os.path.join(replay_dir, "replay.bag")
        self.assertTrue(os.path.exists(replay_bag), "no replay.bag (exit %d); see %s" % (rc, replay_log))
        mount = mounting_lines(replay_log)
        print("camera mounting from TF: live %s, replay %s" % (live_mount, mount))
        self.assertTrue(mount, "the replayed flow never took the camera mounting from TF (bag's /tf_static not "
                               "played?); see %s" % replay_log)
        self.assertLess(max(abs(float(v) - c) for v, c in zip(mount[0], CAMERA_T)), 1e-3,
                        "the replay used camera mounting t = %s, the bag's is %s" % (mount[0], CAMERA_T))

        live, replayed = odom_by_stamp(bag, "/odom"), odom_by_stamp(replay_bag, "/odom")
        common = sorted(set(live) & set(replayed))
        self.assertGreater(len(common), 0.8 * 50 * (duration - 2.0),
                           "only %d replayed estimates share a stamp with the %d live ones" % (len(common), len(live)))
        errs = [math.hypot(live[s][0] - replayed[s][0], live[s][1] - replayed[s][1]) for s in common]
        moved = math.hypot(live[common[-1]][0] - live[common[0]][0], live[common[-1]][1] - live[common[0]][1])
        print("replay vs live with the bag's mountings: %d common stamps, horizontal difference max %.4f m, "
              "rms %.4f m, over %.2f m flown (results in %s)"
              % (len(common), max(errs), math.sqrt(sum(e * e for e in errs) / len(errs)), moved, work))
        self.assertGreater(moved, 1.0, "the live flight hardly moved (%.2f m): no test of the mounting" % moved)
        self.assertLessEqual(max(errs), tolerance)
        shutil.rmtree(work, ignore_errors=True)  # ~100 MB of images; kept when a check fails


if __name__ == "__main__":
    rospy.init_node("replay_mounts_checker")
    rostest.rosrun("uav_indoor_nav", "replay_uses_bag_mounts", ReplayUsesBagMounts, sys.argv)
