#!/usr/bin/python3
"""rostest: the FlightManagerNodelet's services, latched state and stick gating in a real
nodelet manager (wall clock, no simulator). This node feeds it a healthy vehicle (odom, IMU,
baro at 50 Hz) and checks every refused request changes nothing, arming gates the sticks, and
manual/input wins while armed."""
import math
import sys
import threading
import time
import unittest

from std_msgs.msg import String
import rospy
import rostest
from nav_msgs.msg import Odometry
from sensor_msgs.msg import FluidPressure, Imu
from std_srvs.srv import Trigger
from uav_indoor_nav.msg import ControlInput, FlightState
from uav_indoor_nav.srv import FlightCommand


class FlightManagerServices(unittest.TestCase):
    def setUp(self):
        self.states = []
        self.sticks = []
        rospy.Subscriber("flight/state", FlightState, lambda m: self.states.append(m))
        rospy.Subscriber("control/input", ControlInput, lambda m: self.sticks.append(m))
        self.pub_odom = rospy.Publisher("odom", Odometry, queue_size=10)
        self.pub_imu = rospy.Publisher("imu/data", Imu, queue_size=10)
        self.pub_baro = rospy.Publisher("baro/pressure", FluidPressure, queue_size=10)
        self.pub_ctrl = rospy.Publisher("controller/input", ControlInput, queue_size=10)
        self.pub_manual = rospy.Publisher("manual/input", ControlInput, queue_size=10)
        self.pub_failsafe = rospy.Publisher("failsafe/request", String, queue_size=10)
        self.stop = False
        self.feeder = threading.Thread(target=self.feed)
        self.feeder.start()
        for name in ("flight/command", "flight/arm", "flight/takeoff", "flight/mission_start", "flight/disarm"):
            rospy.wait_for_service(name, timeout=30.0)
        self.command = rospy.ServiceProxy("flight/command", FlightCommand)
        self.trigger = {n: rospy.ServiceProxy("flight/" + n, Trigger)
                        for n in ("arm", "takeoff", "mission_start", "mission_stop", "land", "disarm")}

    def tearDown(self):
        self.stop = True
        self.feeder.join()

    def feed(self):
        while not self.stop and not rospy.is_shutdown():
            now = rospy.Time.now()
            o = Odometry()
            o.header.stamp, o.header.frame_id, o.child_frame_id = now, "odom", "base_link"
            o.pose.pose.orientation.w = 1.0
            o.pose.covariance[0] = o.pose.covariance[7] = 0.01
            o.twist.covariance[0] = o.twist.covariance[7] = 0.0004
            self.pub_odom.publish(o)
            i = Imu()
            i.header.stamp = now
            self.pub_imu.publish(i)
            b = FluidPressure()
            b.header.stamp, b.fluid_pressure = now, 101325.0
            self.pub_baro.publish(b)
            time.sleep(0.02)

    def state(self):
        deadline = time.time() + 5.0
        while not self.states and time.time() < deadline:
            time.sleep(0.02)
        return self.states[-1]

    def sticks_for(self, lat, col, manual=None):
        """Publishes a controller output (and a manual input) and returns what the vehicle got."""
        if manual is not None:
            m = ControlInput()
            m.header.stamp = rospy.Time.now()
            m.lat, m.col = manual
            self.pub_manual.publish(m)
            time.sleep(0.1)
        n = len(self.sticks)
        c = ControlInput()
        c.header.stamp = rospy.Time.now()
        c.lat, c.col = lat, col
        self.pub_ctrl.publish(c)
        deadline = time.time() + 5.0
        while time.time() < deadline:
            got = [s for s in self.sticks[n:] if s.header.stamp == c.header.stamp]
            if got:
                return got[0]
            time.sleep(0.01)
        self.fail("no control/input for the controller output")

    def refused(self, reply, why):
        ok = reply.accepted if hasattr(reply, "accepted") else reply.success
        text = reply.reason if hasattr(reply, "reason") else reply.message
        self.assertFalse(ok, text)
        self.assertIn(why, text)

    def test_requests_and_gating(self):
        time.sleep(1.0)  # a second of healthy inputs
        s = self.state()
        self.assertEqual(s.state_name, "disarmed")
        self.assertFalse(s.armed)
        while not self.pub_ctrl.get_num_connections() or not self.pub_manual.get_num_connections():
            time.sleep(0.05)
        # Disarmed: idle sticks whatever the controller or a pilot says.
        self.assertEqual(self.sticks_for(0.4, 0.6).col, -1.0)
        self.assertEqual(self.sticks_for(0.4, 0.6, manual=(0.3, 0.2)).col, -1.0)
        self.refused(self.trigger["takeoff"](), "disarmed (arm first)")
        self.refused(self.trigger["mission_start"](), "take off first")
        self.refused(self.trigger["land"](), "not flying")
        self.refused(self.command(command="arm", stamp=rospy.Time.now() - rospy.Duration(5.0)), "stale request")
        self.refused(self.command(command="fly", stamp=rospy.Time.now()), "unknown command 'fly'")
        self.assertEqual(self.state().state_name, "disarmed")  # nothing changed
        r = self.trigger["arm"]()
        self.assertTrue(r.success, r.message)
        time.sleep(0.3)
        self.assertEqual(self.state().state_name, "armed")
        self.assertTrue(self.state().armed)
        self.refused(self.trigger["arm"](), "already armed")
        self.refused(self.command(command="takeoff", stamp=rospy.Time.now(), height=50.0), "is not in")
        self.refused(self.command(command="takeoff", stamp=rospy.Time.now(), height=float("inf")), "is not in")
        # Armed on the ground: still idle once the earlier manual input is older than its
        # timeout (manual_timeout_s, 0.5 s); a fresh manual input wins.
        time.sleep(0.7)
        self.assertEqual(self.sticks_for(0.4, 0.6).col, -1.0)
        got = self.sticks_for(0.4, 0.6, manual=(0.3, 0.2))
        self.assertAlmostEqual(got.lat, 0.3)
        self.assertAlmostEqual(got.col, 0.2)
        # A NaN manual input is refused (no override from it).
        time.sleep(0.7)  # the last manual input times out
        self.assertEqual(self.sticks_for(0.4, 0.6, manual=(math.nan, 0.2)).col, -1.0)
        r = self.trigger["disarm"]()
        self.assertTrue(r.success, r.message)
        time.sleep(0.3)
        s = self.state()
        self.assertEqual(s.state_name, "disarmed")
        self.assertEqual(s.reason, "disarmed on request")
        self.refused(self.trigger["disarm"](), "already disarmed")
        # A failsafe request (the MAVLink bridge's lost autopilot link) while armed on the
        # ground disarms with its reason; one without a reason changes nothing.
        r = self.trigger["arm"]()
        self.assertTrue(r.success, r.message)
        time.sleep(0.3)
        while not self.pub_failsafe.get_num_connections():
            time.sleep(0.05)
        self.pub_failsafe.publish(String(data=""))
        time.sleep(0.3)
        self.assertEqual(self.state().state_name, "armed")
        self.pub_failsafe.publish(String(data="mavlink: autopilot heartbeat lost (1.05 s, limit 1.00 s)"))
        time.sleep(0.3)
        s = self.state()
        self.assertEqual(s.state_name, "disarmed")
        self.assertIn("failsafe: mavlink: autopilot heartbeat lost", s.reason)


if __name__ == "__main__":
    rospy.init_node("flight_manager_services")
    rostest.rosrun("uav_indoor_nav", "flight_manager_services", FlightManagerServices, sys.argv)
