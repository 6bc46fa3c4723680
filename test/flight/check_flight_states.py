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
  ~takeoff_after_s, ~max_takeoff_start_s   the take-off (taking_off) began within these, if given
Prints the reaction time and the excursion (metrics' fault_reactions)."""
import json
import os
import sys
import time
import unittest

import rospy
import rostest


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
        for k in ("takeoff_time_s", "takeoff_overshoot_m", "touchdown_speed_mps", "landed", "collisions"):
            print("%s: %s" % (k, m.get(k)))
        self.assertEqual(m["collisions"], 0, "collided")
        self.assertTrue(m["landed"], "did not end landed and disarmed: %s" % m.get("flight_states"))
        self.assertEqual(m["flight_states"][-1]["state"], "disarmed")
        self.assertIsNotNone(m["takeoff_time_s"], "no take-off")
        self.assertIsNotNone(m["touchdown_speed_mps"], "no touchdown")
        self.assertLessEqual(m["touchdown_speed_mps"], float(rospy.get_param("~max_touchdown_speed_mps", 0.3)))
        if rospy.has_param("~takeoff_after_s"):
            starts = [x["time"] for x in m["flight_states"] if x["state"] == "taking_off"]
            self.assertTrue(starts, "never took off: %s" % m["flight_states"])
            print("take-off started at %.2f s" % starts[0])
            self.assertGreaterEqual(starts[0], float(rospy.get_param("~takeoff_after_s")) - 1e-6)
            self.assertLessEqual(starts[0], float(rospy.get_param("~max_takeoff_start_s")))
        want = rospy.get_param("~expect_failsafe", "")
        at = float(rospy.get_param("~fault_at", 0.0))
        fs = [x for x in m["failsafes"] if x["time"] >= at - 1e-6]
        if not want:
            self.assertEqual(m["failsafes"], [], "unexpected failsafes")
            return
        self.assertTrue(fs, "no failsafe after the fault at %.2f s" % at)
        first = fs[0]
        self.assertIn(want, first["reason"])
        self.assertEqual(first["state"], rospy.get_param("~expect_failsafe_state"))
        reaction = first["time"] - at
        print("reaction_s: %.3f (%s -> %s)" % (reaction, first["reason"], first["state"]))
        self.assertLessEqual(reaction, float(rospy.get_param("~max_reaction_s")))
        if rospy.has_param("~max_excursion_m"):
            exc = m["fault_reactions"][0]["excursion_m"]
            print("excursion_m: %.3f" % exc)
            self.assertLessEqual(exc, float(rospy.get_param("~max_excursion_m")))
        if rospy.get_param("~expect_resume", False):
            later = [s for s in m["flight_states"] if s["time"] >= first["time"]]
            self.assertTrue(any(s["state"] == "mission" and "resumed" in s["reason"] for s in later),
                            "the mission did not resume: %s" % later)


if __name__ == "__main__":
    rospy.init_node("check_flight_states")
    rostest.rosrun("uav_indoor_nav", "check_flight_states", CheckFlightStates, sys.argv)
