#!/usr/bin/python3
"""Drives LaserOdomNodelet (laser_odom_floor.test): pitched corridor scans with floor returns,
with and without the estimate's height on odom, and the body's pose reported, not the laser's."""
import math
import threading
import unittest

import rospy
import rostest
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Log
from sensor_msgs.msg import Imu, LaserScan
from uav_indoor_nav.msg import LaserOdomStatus

PITCH = math.radians(8.0)  # nose down
BASE_HEIGHT = 1.5          # base_link above the floor; the laser is 0.1 m above it (the test's TF
HALF_WIDTH = 1.2           # corridor walls y = +-1.2 m, endless along x


def corridor_ranges(laser_height):
    """Exact ranges of a scanner pitched PITCH (about its y axis) in the corridor."""
    out = []
    for i in range(1081):
        a = -0.75 * math.pi + i * math.radians(0.25)
        dx, dy, dz = math.cos(PITCH) * math.cos(a), math.sin(a), -math.sin(PITCH) * math.cos(a)
        r = float("inf")
        if abs(dy) > 1e-9:
            r = HALF_WIDTH / abs(dy)
        if dz < -1e-9:
            r = min(r, laser_height / -dz)
        out.append(r if r <= 30.0 else float("inf"))
    return out


class LaserOdomFloor(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.lock = threading.Lock()
        cls.status, cls.log, cls.odom = [], [], []
        rospy.Subscriber("/rosout", Log, lambda m: cls._add(cls.log, m.msg))
        rospy.Subscriber("laser_odom/status", LaserOdomStatus, lambda m: cls._add(cls.status, m))
        rospy.Subscriber("laser_odom/odom", Odometry, lambda m: cls._add(cls.odom, m))
        cls.scan_pub = rospy.Publisher("scan", LaserScan, queue_size=10)
        cls.imu_pub = rospy.Publisher("imu/data", Imu, queue_size=10)
        cls.odom_pub = rospy.Publisher("odom", Odometry, queue_size=10)
        deadline = rospy.Time.now() + rospy.Duration(20)
        while min(p.get_num_connections() for p in (cls.scan_pub, cls.imu_pub, cls.odom_pub)) == 0 and \
                rospy.Time.now() < deadline:
            rospy.sleep(0.05)
        rospy.sleep(1.0)  # the nodelet's TF listener receives the latched /tf_static mount
        cls.stamp = rospy.Time.now()

    @classmethod
    def _add(cls, where, m):
        with cls.lock:
            where.append(m)

    def wait_for(self, pred, what, timeout=10.0):
        deadline = rospy.Time.now() + rospy.Duration(timeout)
        while not rospy.is_shutdown() and rospy.Time.now() < deadline:
            with self.lock:
                if pred():
                    return
            rospy.sleep(0.02)
        self.fail("timed out waiting for " + what)

    def scan(self, odom_z=None):
        """IMU (pitched), optionally odom with height odom_z, then the scan, all at one stamp;
        returns the status that answers the scan."""
        cls = type(self)
        cls.stamp += rospy.Duration(0.025)
        imu = Imu()
        imu.header.stamp, imu.header.frame_id = cls.stamp, "base_link"
        imu.orientation.y, imu.orientation.w = math.sin(PITCH / 2), math.cos(PITCH / 2)  # FLU in ENU
        self.imu_pub.publish(imu)
        if odom_z is not None:
            o = Odometry()
            o.header.stamp, o.header.frame_id, o.child_frame_id = cls.stamp, "odom", "base_link"
            o.pose.pose.position.z = odom_z
            o.pose.pose.orientation.w = 1.0
            self.odom_pub.publish(o)
        s = LaserScan()
        s.header.stamp, s.header.frame_id = cls.stamp, "laser"
        s.angle_min, s.angle_increment = -0.75 * math.pi, math.radians(0.25)
        s.angle_max = s.angle_min + 1080 * s.angle_increment
        s.range_min, s.range_max = 0.1, 30.0
        s.ranges = corridor_ranges(BASE_HEIGHT + 0.1)
        self.scan_pub.publish(s)
        stamp = cls.stamp
        self.wait_for(lambda: any(m.header.stamp == stamp for m in self.status), "laser_odom/status")
        with self.lock:
            return [m for m in self.status if m.header.stamp == stamp][0]

    def test_1_without_a_height_nothing_is_dropped(self):
        st = self.scan()
        self.assertEqual(st.floor_points, 0)
        # Within height_startup_grace_s (2 s) of the first scan no height is the estimator
        # starting; 2.5 s later (scan stamps) it is warned about.
        type(self).stamp += rospy.Duration(2.5)
        st = self.scan()
        self.assertEqual(st.floor_points, 0)
        self.wait_for(lambda: any("no odom height" in m for m in self.log), "the no-height warning")

    def test_2_a_non_finite_height_is_ignored(self):
        self.scan(odom_z=float("nan"))
        self.wait_for(lambda: any("non-finite height ignored" in m for m in self.log), "the non-finite warning")
        st = self.scan()  # after the NaN was seen: still no height
        self.assertEqual(st.floor_points, 0)

    def test_3_with_the_height_the_floor_is_dropped(self):
        # The topics reach the nodelet over separate connections: the first scan may come before
        # its odom or IMU sample; the next ones have them.
        for _ in range(20):
            st = self.scan(odom_z=BASE_HEIGHT)
            if st.floor_points > 0:
                break
        # Dropped: every return less than floor_margin_m (0.25 m) above the floor, the floor hits
        # (8 deg down at 1.6 m: the beams within about 6 deg of the nose) and the walls' foot.
        low = 0
        for i, r in enumerate(corridor_ranges(BASE_HEIGHT + 0.1)):
            a = -0.75 * math.pi + i * math.radians(0.25)
            if math.isfinite(r) and -r * math.sin(PITCH) * math.cos(a) < 0.25 - (BASE_HEIGHT + 0.1):
                low += 1
        self.assertGreater(low, 30)
        self.assertLess(abs(st.floor_points - low), 3)  # float32 ranges at the threshold

    def test_4_the_body_is_reported_not_the_laser_on_its_mount(self):
        # Pitched 8 deg nose down, the laser 0.1 m above base_link (TF) sits 0.1 sin 8 deg = 14 mm
        # ahead of the body: the odometry's pose is the body's, that far behind the laser's.
        for _ in range(3):
            self.scan(odom_z=BASE_HEIGHT)
        stamp = type(self).stamp
        self.wait_for(lambda: any(m.header.stamp == stamp for m in self.odom), "laser_odom/odom")
        with self.lock:
            o = [m for m in self.odom if m.header.stamp == stamp][0]
        self.assertAlmostEqual(o.pose.pose.position.x, -0.1 * math.sin(PITCH), delta=0.002)
        self.assertAlmostEqual(o.pose.pose.position.y, 0.0, delta=0.002)


if __name__ == "__main__":
    rospy.init_node("laser_odom_floor_check")
    rostest.rosrun("uav_indoor_nav", "laser_odom_floor", LaserOdomFloor)
