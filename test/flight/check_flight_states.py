#!/usr/bin/python3
"""rostest: waits for a flight's metrics.json and checks the flight manager's record of it:
  ~metrics_file, ~timeout          path, wall seconds to wait
  ~expect_failsafe                 substring of the first failsafe's reason after ~fault_at
                                   ("" = no failsafe at all may happen)
  ~expect_failsafe_state           the state it entered (hovering, landing, ...)
  ~fault_at, ~max_reaction_s       the failsafe comes within this of the fault
  ~expect_resume                   after it, the mission resumed ("mission resumed")
  ~max_excursion_m                 the first fault's horizontal excursion (metrics), if given
  ~max_touchdown_speed_mps         and always: landed, no collision, take-off figures present
  ~max_est_height_rmse_m           the flight's height estimate error, if given
  ~takeoff_after_s, ~max_takeoff_start_s   the take-off (taking_off) began within these, if given
Prints the reaction time and the excursion (metrics' fault_reactions)."""
import json
import os
import sys
import time
import unittest

import rospkg
import rospy
import rostest

sys.path.insert(0, os.path.join(rospkg.RosPack().get_path("uav_indoor_nav"), "scripts"))
import flight_checks  # noqa: E402  (scripts/flight_checks.py: the criteria, shared with make bench)


class CheckFlightStates(unittest.TestCase):
    def test_flight(self):
        path = rospy.get_param("~metrics_file")
        deadline = time.time() + float(rospy.get_param("~timeout", 300.0))
        while not os.path.exists(path) and time.time() < deadline and not rospy.is_shutdown():
            time.sleep(0.2)
        self.assertTrue(os.path.exists(path), "no %s within the timeout" % path)
        with open(path) as f:
            m = json.load(f)
        print("flight states: %s" % json.dumps(m.get("flight_states"), indent=1))
        print("failsafes: %s" % json.dumps(m.get("failsafes")))
        print("fault_reactions: %s" % json.dumps(m.get("fault_reactions")))
        for k in ("takeoff_time_s", "takeoff_overshoot_m", "touchdown_speed_mps", "landed", "collisions", "est_height_rmse_m"):
            print("%s: %s" % (k, m.get(k)))
        p = rospy.get_param("~")
        first = flight_checks.first_failsafe_after(m, float(p.get("fault_at", 0.0)))
        if first is not None:
            print("reaction_s: %.3f (%s -> %s)" % (first["time"] - float(p.get("fault_at", 0.0)), first["reason"], first["state"]))
        if m.get("fault_reactions"):
            print("excursion_m: %s" % m["fault_reactions"][0].get("excursion_m"))
        bad = flight_checks.failures(m, p)
        self.assertEqual(bad, [], "; ".join(bad))


if __name__ == "__main__":
    rospy.init_node("check_flight_states")
    rostest.rosrun("uav_indoor_nav", "check_flight_states", CheckFlightStates, sys.argv)
