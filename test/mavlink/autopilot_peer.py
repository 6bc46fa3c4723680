#!/usr/bin/env python3
"""A scripted autopilot (pymavlink, MAVLink 2 common dialect) on the other end of the bridge.

Runs under catkin_ws/venv's interpreter (launch-prefix in the .test), which sees pymavlink and,
through --system-site-packages, Debian's rospy.

  autopilot_peer.py udp <port>      over UDP on 127.0.0.1 to the bridge bound at <port>
  autopilot_peer.py serial <link>   over a pty pair whose slave is symlinked at <link>

The autopilot's clock is its boot time; it booted BOOT_AGO_S before the test. It streams a known
motion (attitude, IMU, pressure), answers TIMESYNC, and checks what the bridge makes of it.
"""
import math
import os
import socket
import sys
import threading
import time
import tty
import unittest

os.environ["MAVLINK20"] = "1"
from pymavlink.dialects.v20 import ardupilotmega, common  # noqa: E402

import rospy  # noqa: E402
import rostest  # noqa: E402
from diagnostic_msgs.msg import DiagnosticArray  # noqa: E402
from sensor_msgs.msg import FluidPressure, Imu  # noqa: E402
from std_msgs.msg import Bool, String  # noqa: E402
from uav_indoor_nav.msg import ControlInput  # noqa: E402

BOOT_AGO_S = 1234.5
IMU_PERIOD_MS = 10
HEARTBEAT_TIMEOUT_S = 2.5  # the .test's heartbeat_timeout_s: 2.5 periods of a 1 Hz heartbeat (at 1.0 s one late or
                           # corrupted heartbeat already counted as a lost link)


def motion(t):
    """Known motion at autopilot time t [s]: NED/FRD attitude, FRD rates and accel, pressure [Pa]."""
    roll = 0.1 * math.sin(t)
    pitch = 0.05 * math.cos(0.8 * t)
    yaw = math.pi / 2 + 0.2 * math.sin(0.7 * t)  # around +90 deg NED: facing east
    rates = (0.1 * math.cos(t), -0.04 * math.sin(0.8 * t), 0.14 * math.cos(0.7 * t))
    acc = (0.3 * math.sin(0.5 * t), -0.2 * math.cos(0.5 * t), -9.81 + 0.1 * math.sin(t))
    pressure = 101325.0 - 12.0 * math.sin(0.3 * t)
    return roll, pitch, yaw, rates, acc, pressure


def euler_to_quaternion(roll, pitch, yaw):
    """Z-Y-X Euler -> (w, x, y, z), as MAVLink's mavlink_euler_to_quaternion."""
    cr, sr = math.cos(roll / 2), math.sin(roll / 2)
    cp, sp = math.cos(pitch / 2), math.sin(pitch / 2)
    cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
    return (cr * cp * cy + sr * sp * sy, sr * cp * cy - cr * sp * sy,
            cr * sp * cy + sr * cp * sy, cr * cp * sy - sr * sp * cy)


def quaternion_to_euler(w, x, y, z):
    roll = math.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = math.asin(max(-1.0, min(1.0, 2 * (w * y - z * x))))
    yaw = math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    return roll, pitch, yaw


def wrap(a):
    return math.atan2(math.sin(a), math.cos(a))


class UdpLink:
    def __init__(self, port):
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1", 0))
        self.sock.settimeout(0.1)
        self.dest = ("127.0.0.1", port)

    def write(self, data):
        self.sock.sendto(data, self.dest)

    def read(self):
        try:
            return self.sock.recv(4096)
        except socket.timeout:
            return b""


class PtyLink:
    """A pty pair; the bridge opens the slave through a symlink that can vanish and return."""

    def __init__(self, link):
        self.link = link
        self.lock = threading.Lock()
        self.master = None
        self.appear()

    def appear(self):
        master, slave = os.openpty()
        tty.setraw(slave)  # no echo before the bridge sets it raw itself
        name = os.ttyname(slave)
        os.close(slave)
        if os.path.lexists(self.link):
            os.remove(self.link)
        os.symlink(name, self.link)
        with self.lock:
            self.master = master

    def disappear(self):
        with self.lock:
            os.close(self.master)
            self.master = None
        os.remove(self.link)

    def write(self, data):
        with self.lock:
            if self.master is None:
                return
            try:
                os.write(self.master, data)
            except OSError:
                pass  # nobody has the slave open yet

    def read(self):
        import select
        with self.lock:
            fd = self.master
        if fd is None:
            time.sleep(0.05)
            return b""
        try:
            r, _, _ = select.select([fd], [], [], 0.1)
            return os.read(fd, 4096) if r else b""
        except (OSError, ValueError):
            return b""


class Autopilot:
    def __init__(self, link):
        self.link = link
        self.mav = common.MAVLink(None, srcSystem=1, srcComponent=1)
        self.mav.robust_parsing = True
        self.boot_wall = time.time() - BOOT_AGO_S
        self.heartbeat = True
        self.stream = True
        self.lock = threading.Lock()
        self.sent = {}  # time_boot_ms -> motion
        self.manual = []  # (receive wall time, x, y, z, r)
        self.bridge_heartbeats = []  # (wall time, type, autopilot, sysid, compid)
        self.timesync_answers = 0
        self.intervals = {}  # message id -> interval [us] asked by the bridge
        self.last_heartbeat_wall = None
        self.stop = False
        self.threads = [threading.Thread(target=self.rx_loop, daemon=True),
                        threading.Thread(target=self.tx_loop, daemon=True)]
        for t in self.threads:
            t.start()

    def boot_ns(self):
        return int((time.time() - self.boot_wall) * 1e9)

    def send(self, msg):
        self.link.write(msg.pack(self.mav))

    def rx_loop(self):
        while not self.stop:
            data = self.link.read()
            if not data:
                continue
            now = time.time()
            for m in self.mav.parse_buffer(data) or []:
                t = m.get_type()
                if t == "TIMESYNC" and m.tc1 == 0:
                    # Answer at once: the bridge's clock estimate is only as good as this.
                    self.send(self.mav.timesync_encode(self.boot_ns(), m.ts1))
                    with self.lock:
                        self.timesync_answers += 1
                elif t == "MANUAL_CONTROL":
                    with self.lock:
                        self.manual.append((now, m.x, m.y, m.z, m.r, m.target))
                elif t == "COMMAND_LONG" and m.command == common.MAV_CMD_SET_MESSAGE_INTERVAL:
                    with self.lock:
                        self.intervals[int(m.param1)] = m.param2
                elif t == "HEARTBEAT":
                    with self.lock:
                        self.bridge_heartbeats.append((now, m.type, m.autopilot, m.get_srcSystem(),
                                                       m.get_srcComponent()))

    def tx_loop(self):
        next_ms = int((time.time() - self.boot_wall) * 1000) // IMU_PERIOD_MS * IMU_PERIOD_MS + IMU_PERIOD_MS
        last_hb = -1e9
        while not self.stop:
            wait = self.boot_wall + next_ms / 1000.0 - time.time()
            if wait > 0:
                time.sleep(wait)
            t_ms = next_ms
            next_ms += IMU_PERIOD_MS
            if time.time() - self.boot_wall - t_ms / 1000.0 > 0.05:  # fell behind (loaded machine): skip ahead
                next_ms = int((time.time() - self.boot_wall) * 1000) // IMU_PERIOD_MS * IMU_PERIOD_MS + IMU_PERIOD_MS
            if self.heartbeat and t_ms - last_hb >= 1000:
                last_hb = t_ms
                # PX4 quadrotor, armed, custom mode POSCTL.
                self.send(self.mav.heartbeat_encode(common.MAV_TYPE_QUADROTOR, common.MAV_AUTOPILOT_PX4,
                                                    common.MAV_MODE_FLAG_SAFETY_ARMED | common.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED,
                                                    3 << 16, common.MAV_STATE_ACTIVE))
                self.last_heartbeat_wall = time.time()
                self.send(self.mav.system_time_encode(int(time.time() * 1e6), t_ms))
            if not self.stream:
                continue
            roll, pitch, yaw, rates, acc, pressure = motion(t_ms / 1000.0)
            q = euler_to_quaternion(roll, pitch, yaw)
            with self.lock:
                self.sent[t_ms] = (roll, pitch, yaw, rates, acc, pressure)
            self.send(self.mav.attitude_quaternion_encode(t_ms, q[0], q[1], q[2], q[3], *rates))
            self.send(self.mav.highres_imu_encode(t_ms * 1000, acc[0], acc[1], acc[2], rates[0], rates[1], rates[2],
                                                  0, 0, 0, pressure / 100.0, 0, 0, 20.0, 0x1FFF))
            if t_ms % 20 == 0:
                self.send(self.mav.scaled_pressure_encode(t_ms, pressure / 100.0, 0.0, 2000))


def wait_for(cond, timeout, what):
    end = time.time() + timeout
    while time.time() < end and not rospy.is_shutdown():
        if cond():
            return True
        time.sleep(0.01)
    raise AssertionError("timed out after %.1f s waiting for %s" % (timeout, what))


class Bridge:
    """What the bridge publishes, recorded."""

    def __init__(self):
        self.lock = threading.Lock()
        self.imu, self.baro, self.failsafe, self.link_ok, self.armed, self.diag = [], [], [], [], [], []
        rospy.Subscriber("imu/data", Imu, self.rec(self.imu), queue_size=1000)
        rospy.Subscriber("baro/pressure", FluidPressure, self.rec(self.baro), queue_size=1000)
        rospy.Subscriber("failsafe/request", String, self.rec(self.failsafe), queue_size=10)
        rospy.Subscriber("mavlink/link_ok", Bool, self.rec(self.link_ok), queue_size=10)
        rospy.Subscriber("mavlink/armed", Bool, self.rec(self.armed), queue_size=10)
        rospy.Subscriber("/diagnostics", DiagnosticArray, self.rec(self.diag), queue_size=100)
        self.control_pub = rospy.Publisher("control/input", ControlInput, queue_size=100)

    def rec(self, store):
        def cb(msg):
            with self.lock:
                store.append((time.time(), msg))
        return cb

    def counter(self, key):
        """Latest value of a key in the bridge's diagnostics (None if not yet published)."""
        with self.lock:
            for _, arr in reversed(self.diag):
                for st in arr.status:
                    if "MAVLink link" in st.name:
                        for kv in st.values:
                            if kv.key == key:
                                return kv.value
        return None


def check_stream(test, ap, bridge, since_wall):
    """imu/data and baro/pressure against the known motion, stamps against the autopilot's times."""
    with bridge.lock:
        imu = [m for w, m in bridge.imu if w > since_wall]
        baro = [m for w, m in bridge.baro if w > since_wall]
    with ap.lock:
        sent = dict(ap.sent)
    test.assertGreater(len(imu), 50)
    test.assertGreater(len(baro), 25)
    worst_dt, worst_att, worst_vec = 0.0, 0.0, 0.0
    for m in imu:
        t_boot = m.header.stamp.to_sec() - ap.boot_wall
        t_ms = int(round(t_boot * 1000.0 / IMU_PERIOD_MS)) * IMU_PERIOD_MS
        test.assertIn(t_ms, sent, "imu/data stamp %.4f matches no sample sent" % t_boot)
        roll, pitch, yaw, rates, acc, _ = sent[t_ms]
        worst_dt = max(worst_dt, abs(t_boot - t_ms / 1000.0))
        # REP-103: roll kept, pitch negated, yaw = 90 deg - NED yaw; +90 deg NED (east) is yaw 0.
        r, p, y = quaternion_to_euler(m.orientation.w, m.orientation.x, m.orientation.y, m.orientation.z)
        worst_att = max(worst_att, abs(wrap(r - roll)), abs(wrap(p + pitch)), abs(wrap(y - (math.pi / 2 - yaw))))
        worst_vec = max(worst_vec, abs(m.angular_velocity.x - rates[0]), abs(m.angular_velocity.y + rates[1]),
                        abs(m.angular_velocity.z + rates[2]), abs(m.linear_acceleration.x - acc[0]),
                        abs(m.linear_acceleration.y + acc[1]), abs(m.linear_acceleration.z + acc[2]))
        test.assertLess(abs(y), 0.25)  # facing east: REP-103 yaw near 0
    worst_p = 0.0
    for m in baro:
        t_boot = m.header.stamp.to_sec() - ap.boot_wall
        t_ms = int(round(t_boot * 1000.0 / IMU_PERIOD_MS)) * IMU_PERIOD_MS
        test.assertIn(t_ms, sent)
        worst_dt = max(worst_dt, abs(t_boot - t_ms / 1000.0))
        worst_p = max(worst_p, abs(m.fluid_pressure - sent[t_ms][5]))
    rospy.loginfo("mavlink peer: %d imu, %d baro; worst stamp error %.3f ms, attitude %.2e rad, "
                  "rates/accel %.2e, pressure %.4f Pa", len(imu), len(baro), worst_dt * 1e3, worst_att, worst_vec, worst_p)
    test.assertLess(worst_dt, 1e-3)
    test.assertLess(worst_att, 1e-6)  # float32 quaternions
    test.assertLess(worst_vec, 1e-5)  # float32 fields
    test.assertLess(worst_p, 0.01)    # float32 hPa at 1013: ulp 6e-5 hPa


class UdpTest(unittest.TestCase):
    def test_bridge(self):
        port = int(rospy.myargv()[2])
        bridge = Bridge()
        ap = Autopilot(UdpLink(port))
        wait_for(lambda: any(m.data for _, m in list(bridge.link_ok)), 20.0, "mavlink/link_ok true")
        wait_for(lambda: any(m.data for _, m in list(bridge.armed)), 5.0, "mavlink/armed true")
        # At link-up the bridge asks for its streams (defaults: attitude + IMU 100 Hz, pressure 50 Hz).
        wait_for(lambda: len(ap.intervals) >= 4, 5.0, "SET_MESSAGE_INTERVAL requests")
        self.assertEqual(ap.intervals, {31: 10000.0, 105: 10000.0, 29: 20000.0, 2: 1000000.0})
        # Clock: wait for TIMESYNC round trips (the bridge asks every 0.1 s), then check 1.5 s of stream.
        wait_for(lambda: ap.timesync_answers >= 16, 10.0, "16 TIMESYNC round trips")
        wait_for(lambda: bridge.counter("clock source") == "TIMESYNC", 5.0, "clock source TIMESYNC in diagnostics")
        since = time.time()
        time.sleep(1.5)
        check_stream(self, ap, bridge, since)

        # Sticks: 2 s of control/input at 50 Hz; the autopilot must see each as MANUAL_CONTROL.
        with ap.lock:
            ap.manual.clear()
        sent = []
        rate = rospy.Rate(50)
        for i in range(100):
            s = 0.01 * i
            c = ControlInput(lat=0.5 * math.sin(s * 6), lon=-0.8 + 0.016 * i, col=0.3 * math.cos(s * 4), ped=-0.25)
            c.header.stamp = rospy.Time.now()
            sent.append(c)
            bridge.control_pub.publish(c)
            rate.sleep()
        wait_for(lambda: len(ap.manual) >= len(sent), 3.0, "all MANUAL_CONTROL messages")
        with ap.lock:
            got = list(ap.manual)
        self.assertEqual(len(got), len(sent))
        for c, (_, x, y, z, r, target) in zip(sent, got):
            self.assertEqual((x, y, z, r), (round(1000 * c.lon), round(1000 * c.lat), round(500 * (c.col + 1)),
                                            round(1000 * c.ped)))
            self.assertEqual(target, 1)
        self.assertEqual(got[0][1], -800)  # pitch back is negative x
        self.assertEqual(got[0][4], -250)  # yaw left (counter-clockwise) is negative r
        # The rate is the one this test publishes at (rospy.Rate on the wall clock), shown for
        # information only: asserting it made the test fail on a loaded machine (42.9 Hz with two
        # flights beside it) though every stick arrived, in order and exact, as checked above.
        hz = (len(got) - 1) / (got[-1][0] - got[0][0])
        rospy.loginfo("mavlink peer: MANUAL_CONTROL at %.1f Hz (published at 50 Hz)", hz)
        # Bad sticks are not sent.
        bridge.control_pub.publish(ControlInput(lat=float("nan")))
        bridge.control_pub.publish(ControlInput(col=1.5))
        wait_for(lambda: bridge.counter("stick commands rejected") == "2", 3.0, "2 rejected stick commands")
        self.assertEqual(len(ap.manual), len(sent))

        # The bridge's own heartbeat: onboard controller, ~1 Hz.
        with ap.lock:
            hbs = list(ap.bridge_heartbeats)
        self.assertGreaterEqual(len(hbs), 3)
        self.assertEqual(hbs[-1][1:], (common.MAV_TYPE_ONBOARD_CONTROLLER, common.MAV_AUTOPILOT_INVALID, 1, 191))
        period = (hbs[-1][0] - hbs[0][0]) / (len(hbs) - 1)
        self.assertGreater(period, 0.9)
        self.assertLess(period, 1.1)

        # Bad input: a corrupt frame, a wrong CRC, another dialect's message, garbage. Counted, no crash.
        mav = ap.mav
        hb = bytearray(mav.heartbeat_encode(2, 12, 129, 3 << 16, 4).pack(mav))
        hb[12] ^= 0x10
        ap.link.write(bytes(hb))
        sp = bytearray(mav.scaled_pressure_encode(5, 900.0, 0.0, 0).pack(mav))
        sp[-1] ^= 0xFF
        ap.link.write(bytes(sp))
        apm = ardupilotmega.MAVLink(None, srcSystem=1, srcComponent=1)
        ap.link.write(apm.ahrs2_encode(0, 0, 0, 0, 0, 0).pack(apm))
        ap.link.write(bytes(range(256)))
        wait_for(lambda: int(bridge.counter("bad CRC") or 0) >= 2, 5.0, "2 bad CRCs in diagnostics")
        wait_for(lambda: int(bridge.counter("unknown ids") or 0) >= 1, 5.0, "an unknown id in diagnostics")
        since = time.time()
        time.sleep(1.0)
        check_stream(self, ap, bridge, since)  # still converting, still in sync

        # Heartbeat stops: link lost and a failsafe request within the limit.
        ap.heartbeat = False
        last = ap.last_heartbeat_wall
        wait_for(lambda: any(w > last for w, _ in list(bridge.failsafe)), HEARTBEAT_TIMEOUT_S + 2.0,
                 "failsafe/request")
        with bridge.lock:
            t_fs, req = next((w, m) for w, m in bridge.failsafe if w > last)
            lost = [w for w, m in bridge.link_ok if not m.data]
        delay = t_fs - last
        rospy.loginfo("mavlink peer: heartbeat lost reported %.3f s after the last one (limit %.1f s): %s",
                      delay, HEARTBEAT_TIMEOUT_S, req.data)
        self.assertGreater(delay, HEARTBEAT_TIMEOUT_S)
        self.assertLess(delay, HEARTBEAT_TIMEOUT_S + 0.3)
        self.assertIn("heartbeat lost", req.data)
        self.assertTrue(lost and lost[-1] > last)
        ap.stop = True


class SerialTest(unittest.TestCase):
    def test_reconnect(self):
        link_path = rospy.myargv()[2]
        bridge = Bridge()
        pty = PtyLink(link_path)
        ap = Autopilot(pty)
        wait_for(lambda: any(m.data for _, m in list(bridge.link_ok)), 20.0, "mavlink/link_ok true over the pty")
        wait_for(lambda: len(bridge.imu) > 20, 5.0, "imu/data over the pty")
        # Garbage on the wire: counted, not fatal.
        pty.write(bytes(range(256)) * 2)
        # The device disappears (USB unplugged): the bridge's read fails, link lost after the limit.
        pty.disappear()
        wait_for(lambda: int(bridge.counter("link failures") or 0) >= 1, 5.0, "a link failure in diagnostics")
        wait_for(lambda: bridge.failsafe, HEARTBEAT_TIMEOUT_S + 2.0, "failsafe/request after the unplug")
        # It returns (another pty behind the same path): reopened, heard again, streaming again.
        n_imu = len(bridge.imu)
        pty.appear()
        wait_for(lambda: int(bridge.counter("reconnects") or 0) >= 1, 10.0, "a reconnect in diagnostics")
        wait_for(lambda: list(bridge.link_ok)[-1][1].data, 5.0, "mavlink/link_ok true again")
        wait_for(lambda: len(bridge.imu) > n_imu + 20, 5.0, "imu/data again after the reconnect")
        ap.stop = True


if __name__ == "__main__":
    rospy.init_node("autopilot_peer")
    mode = rospy.myargv()[1]
    if mode == "udp":
        rostest.rosrun("uav_indoor_nav", "mavlink_udp", UdpTest, sys.argv)
    else:
        rostest.rosrun("uav_indoor_nav", "mavlink_serial", SerialTest, sys.argv)
