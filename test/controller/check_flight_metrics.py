#!/usr/bin/python3
"""rostest: waits for a flight's metrics.json (written by metrics_node.py at the end of the
flight) and checks its figures against limits given as private params:
  ~metrics_file            path of metrics.json
  ~timeout                 wall seconds to wait for it
  ~max_<key>, ~min_<key>   limits on numeric keys (e.g. ~max_hover_rms_m: 0.05)
  ~max_abs_<key>           limit on the magnitude of a signed key (e.g. ~max_abs_yaw_error_deg_final)
  ~expect_<key>            exact value of a key (e.g. ~expect_collisions: 0)
A key named in a limit must be present and not null."""
import json
import os
import sys
import time
import unittest

import rospy
import rostest


class CheckFlightMetrics(unittest.TestCase):
    def test_metrics(self):
        path = rospy.get_param("~metrics_file")
        deadline = time.time() + float(rospy.get_param("~timeout", 300.0))
        while not os.path.exists(path) and time.time() < deadline and not rospy.is_shutdown():
            time.sleep(0.2)
        self.assertTrue(os.path.exists(path), "no %s within the timeout" % path)
        # metrics_node.py writes metrics.json by rename, so an existing file is complete.
        with open(path) as f:
            m = json.load(f)
        print("metrics: %s" % json.dumps(m, indent=1))
        checks = 0
        for name, limit in sorted(rospy.get_param("~").items()):
            prefix = next((p for p in ("max_abs_", "max_", "min_", "expect_") if name.startswith(p)), None)
            if prefix is None:
                continue
            key = name[len(prefix):]
            self.assertIn(key, m, "metrics.json has no key %s" % key)
            self.assertIsNotNone(m[key], "%s is null" % key)
            if prefix == "max_abs_":
                self.assertLessEqual(abs(m[key]), limit, "|%s| = %s > %s" % (key, abs(m[key]), limit))
            elif prefix == "max_":
                self.assertLessEqual(m[key], limit, "%s = %s > %s" % (key, m[key], limit))
            elif prefix == "min_":
                self.assertGreaterEqual(m[key], limit, "%s = %s < %s" % (key, m[key], limit))
            else:
                self.assertEqual(m[key], limit, "%s = %s != %s" % (key, m[key], limit))
            checks += 1
        self.assertGreater(checks, 0, "no limits given")


if __name__ == "__main__":
    rospy.init_node("check_flight_metrics")
    rostest.rosrun("uav_indoor_nav", "check_flight_metrics", CheckFlightMetrics, sys.argv)
