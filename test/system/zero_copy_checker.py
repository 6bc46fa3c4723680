#!/usr/bin/python3
"""Asserts from the ZeroCopyCheckNodelet's report (zero_copy/report, JSON) that the flow and
planner nodelets received the camera images and laser scans as the very buffers the simulator
published (pointer identity inside the manager), not copies."""
import json
import sys
import time
import unittest

import rospy
import rostest
from std_msgs.msg import String

# (topic, receiver): the deliveries that must be zero-copy.
REQUIRED = [("/camera/image_raw", "flow"), ("/scan", "planner")]


class ZeroCopy(unittest.TestCase):
    def test_images_and_scans_are_not_copied(self):
        need = int(rospy.get_param("~min_messages", 60))
        timeout = float(rospy.get_param("~timeout", 300.0))  # wall seconds
        report = {}

        def enough(r):
            rows = {(x["topic"], x["receiver"]): x for x in r.get("received", [])}
            return all(k in rows and rows[k]["received"] >= need for k in REQUIRED)

        end = time.time() + timeout
        while time.time() < end and not rospy.is_shutdown():
            try:
                msg = rospy.wait_for_message("zero_copy/report", String, timeout=max(1.0, end - time.time()))
            except rospy.ROSException:
                break
            report = json.loads(msg.data)
            if enough(report):
                break
        rows = {(x["topic"], x["receiver"]): x for x in report.get("received", [])}
        print("zero-copy report: %s" % json.dumps(report))
        for key in REQUIRED:
            self.assertIn(key, rows, "no %s messages noted by %s" % key)
            r = rows[key]
            self.assertGreaterEqual(r["received"], need, "%s: only %d messages received" % (key, r["received"]))
            self.assertEqual(r["identical"], r["received"],
                             "%s: %d of %d received messages were copies" % (key, r["received"] - r["identical"],
                                                                            r["received"]))


if __name__ == "__main__":
    rospy.init_node("zero_copy_checker")
    rostest.rosrun("uav_indoor_nav", "zero_copy", ZeroCopy, sys.argv)
