#!/usr/bin/python3
"""Drives MirrorHeightNodelet (mirror_height.test) with synthetic scans and IMU samples."""
import math
import threading
import unittest

import rospy
import rostest
from rosgraph_msgs.msg import Log
from sensor_msgs.msg import Imu, LaserScan, Range

BEAMS, FIRST, N_MIRROR, MIRROR_D = 1081, 0, 12, 0.05
LASER = (0.05, 0.0, 0.1)  # the laser in base_link (the test's static TF)


def quat_rp(roll, pitch):
    """FLU in ENU, yaw 0: (x, y, z, w) of Rz(0) Ry(pitch) Rx(roll)."""
    cr, sr, cp, sp = math.cos(roll / 2), math.sin(roll / 2), math.cos(pitch / 2), math.sin(pitch / 2)
    return (sr * cp, cr * sp, -sr * sp, cr * cp)


def rot_rp(roll, pitch):
    cr, sr, cp, sp = math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch)
    return [[cp, sp * sr, sp * cr], [0.0, cr, -sr], [-sp, cp * sr, cp * cr]]


def mirror_range(height, roll, pitch, bearing):
    """The range of a straight-down mirror beam over a floor `height` below base_link."""
    R = rot_rp(roll, pitch)
    m = (LASER[0] + MIRROR_D * math.cos(bearing), LASER[1] + MIRROR_D * math.sin(bearing), LASER[2])
    z_m = sum(R[2][k] * m[k] for k in range(3)) + height  # mirror point above the floor
    down = -R[2][2]  # the laser's -z in the level frame, vertical part
    return MIRROR_D + z_m / -down


class MirrorHeightNodelet(unittest.TestCase):
    def setUp(self):
        self.ranges, self.planar, self.log = [], [], []
        self.lock = threading.Lock()
        self.stamp = rospy.Time(1000.0)
        rospy.Subscriber("/rosout", Log, lambda m: self._add(self.log, m.msg))  # from every node directly
        rospy.Subscriber("range/down", Range, lambda m: self._add(self.ranges, m))
        rospy.Subscriber("scan_planar", LaserScan, lambda m: self._add(self.planar, m))
        self.scan_pub = rospy.Publisher("scan", LaserScan, queue_size=10)
        self.imu_pub = rospy.Publisher("imu/data", Imu, queue_size=10)
        deadline = rospy.Time.now() + rospy.Duration(20)
        while (self.scan_pub.get_num_connections() == 0 or self.imu_pub.get_num_connections() == 0) and \
                rospy.Time.now() < deadline:
            rospy.sleep(0.05)

    def _add(self, where, m):
        with self.lock:
            where.append(m)

    def send_imu(self, roll, pitch):
        self.stamp += rospy.Duration(1.0)  # 1 s apart: a scan never matches the previous sample
        imu = Imu()
        imu.header.stamp = self.stamp
        imu.header.frame_id = "base_link"
        imu.orientation.x, imu.orientation.y, imu.orientation.z, imu.orientation.w = quat_rp(roll, pitch)
        self.imu_pub.publish(imu)

    def send_scan(self, height, roll, pitch, n_beams=BEAMS, edit=None):
        s = LaserScan()
        s.header.stamp = self.stamp
        s.header.frame_id = "laser"
        s.angle_min, s.angle_increment = -0.75 * math.pi, 1.5 * math.pi / (BEAMS - 1)
        s.angle_max = s.angle_min + (n_beams - 1) * s.angle_increment
        s.range_min, s.range_max = 0.1, 30.0
        r = [5.0] * n_beams
        for i in range(FIRST, min(FIRST + N_MIRROR, n_beams)):
            r[i] = mirror_range(height, roll, pitch, s.angle_min + i * s.angle_increment)
        if edit:
            edit(r)
        s.ranges = r
        self.scan_pub.publish(s)

    def good(self, height, roll, pitch):
        """A new attitude, then its scan until its range/down comes (the scan may overtake the
        IMU sample on the other connection: then the nodelet finds no sample for it)."""
        self.send_imu(roll, pitch)
        deadline = rospy.Time.now() + rospy.Duration(10)
        while rospy.Time.now() < deadline:
            self.send_scan(height, roll, pitch)
            if self.wait_for(self.ranges, 1, timeout=0.5, stamp=self.stamp):
                return self.latest(self.stamp)
        self.fail("no range/down for a good scan at height %.2f" % height)

    def latest(self, stamp):
        with self.lock:
            return [m for m in self.ranges if m.header.stamp == stamp][-1]

    def wait_for(self, where, n, timeout=5.0, stamp=None):
        deadline = rospy.Time.now() + rospy.Duration(timeout)
        while rospy.Time.now() < deadline:
            with self.lock:
                if len([m for m in where if stamp is None or m.header.stamp == stamp]) >= n:
                    return True
            rospy.sleep(0.02)
        return False

    def test_height_planar_scan_and_refusals(self):
        # Level, then rolled 8 deg and pitched -5 deg: range/down * cos(tilt) is the height.
        for h, roll, pitch in [(1.2, 0.0, 0.0), (0.9, math.radians(8), math.radians(-5))]:
            m = self.good(h, roll, pitch)
            self.assertEqual(m.header.frame_id, "base_link")
            self.assertAlmostEqual(m.range * rot_rp(roll, pitch)[2][2], h, delta=1e-4)
        self.assertTrue(self.wait_for(self.planar, 2))
        p = self.planar[-1].ranges
        self.assertTrue(all(math.isnan(x) for x in p[FIRST:FIRST + N_MIRROR]), "mirror beams left in scan_planar")
        self.assertTrue(all(x == 5.0 for x in p[FIRST + N_MIRROR:]), "scan_planar changed beams it must not")

        # With a level sample in place: a 0.1 m sill under 4 beams, lost mirror beams, a scan with
        # too few beams give no range/down, each with its reason; scan_planar comes for each.
        self.good(1.2, 0.0, 0.0)

        def sill(r):
            for i in range(4):
                r[FIRST + i] -= 0.1

        def lost(r):
            for i in range(N_MIRROR - 2):
                r[FIRST + i] = float("nan") if i % 2 else float("inf")
        n_planar = len(self.planar)
        stamp = self.stamp
        # Each bad scan until its warning shows on /rosout (the nodelet warns for every one
        # here, warn_period_s 0; the first may go before this node's subscription connects).
        for reason, kw in (("mirror beams disagree", dict(edit=sill)),
                           ("too few mirror beams returned (2 of 12", dict(edit=lost)),
                           ("scan of 8 beams: mirror beams 0..11 outside the scan", dict(n_beams=8))):
            deadline = rospy.Time.now() + rospy.Duration(20)
            seen = False
            while not seen and rospy.Time.now() < deadline:
                self.send_scan(1.2, 0.0, 0.0, **kw)
                t_end = rospy.Time.now() + rospy.Duration(0.5)
                while not seen and rospy.Time.now() < t_end:
                    rospy.sleep(0.02)
                    with self.lock:
                        seen = any(reason in x for x in self.log)
            self.assertTrue(seen, "no warning '%s'" % reason)
        self.assertTrue(self.wait_for(self.planar, n_planar + 3))
        # A good scan after them: its range/down comes on the same connection after any the
        # three might have given.
        self.assertAlmostEqual(self.good(1.3, 0.0, 0.0).range, 1.3, delta=1e-4)
        with self.lock:
            self.assertEqual(len([m for m in self.ranges if m.header.stamp == stamp]), 1,
                             "a refused scan gave a range/down")


if __name__ == "__main__":
    rospy.init_node("mirror_height_check")
    rostest.rosrun("uav_indoor_nav", "mirror_height_nodelet", MirrorHeightNodelet)
