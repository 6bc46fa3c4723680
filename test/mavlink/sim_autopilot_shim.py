#!/usr/bin/env python3
"""The simulator as a MAVLink autopilot (pymavlink), for flying the stack through the bridge.

sim.launch mavlink_loop:=true remaps the simulator's imu/data, baro/pressure and control/input
to sim/...; this shim turns the simulator's IMU and barometer into what a PX4 would send
(ATTITUDE_QUATERNION, HIGHRES_IMU, SCALED_PRESSURE in NED/FRD, its own boot clock) over UDP to
the bridge, answers TIMESYNC, and turns the bridge's MANUAL_CONTROL back into sim/control/input.
Runs under catkin_ws/venv's python (launch-prefix).
"""
import os
import socket
import threading

import numpy as np

os.environ["MAVLINK20"] = "1"
from pymavlink.dialects.v20 import common  # noqa: E402

import rospy  # noqa: E402
from sensor_msgs.msg import FluidPressure, Imu  # noqa: E402
from uav_indoor_nav.msg import ControlInput  # noqa: E402

BOOT_OFFSET_S = 5.0  # the autopilot's boot clock runs 5 s ahead of sim time
ENU_TO_NED = np.array([[0, 1, 0], [1, 0, 0], [0, 0, -1]], dtype=float)
FLU_TO_FRD = np.diag([1.0, -1.0, -1.0])


def quat_to_matrix(w, x, y, z):
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def matrix_to_quat(r):
    w = np.sqrt(max(0.0, 1 + r[0, 0] + r[1, 1] + r[2, 2])) / 2
    x = np.copysign(np.sqrt(max(0.0, 1 + r[0, 0] - r[1, 1] - r[2, 2])) / 2, r[2, 1] - r[1, 2])
    y = np.copysign(np.sqrt(max(0.0, 1 - r[0, 0] + r[1, 1] - r[2, 2])) / 2, r[0, 2] - r[2, 0])
    z = np.copysign(np.sqrt(max(0.0, 1 - r[0, 0] - r[1, 1] + r[2, 2])) / 2, r[1, 0] - r[0, 1])
    return w, x, y, z


class Shim:
    def __init__(self):
        port = rospy.get_param("~bridge_port")
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1", 0))
        self.sock.settimeout(0.2)
        self.dest = ("127.0.0.1", port)
        self.mav = common.MAVLink(None, srcSystem=1, srcComponent=1)
        self.mav.robust_parsing = True
        self.lock = threading.Lock()
        self.last_imu_stamp = rospy.Time(0)
        self.control_pub = rospy.Publisher("sim/control/input", ControlInput, queue_size=10, tcp_nodelay=True)
        rospy.Subscriber("sim/imu/data", Imu, self.on_imu, queue_size=100, tcp_nodelay=True)
        rospy.Subscriber("sim/baro/pressure", FluidPressure, self.on_baro, queue_size=100, tcp_nodelay=True)
        rospy.Timer(rospy.Duration(1.0), self.on_heartbeat)
        threading.Thread(target=self.rx_loop, daemon=True).start()

    def send(self, msg):
        with self.lock:
            data = msg.pack(self.mav)
        self.sock.sendto(data, self.dest)

    @staticmethod
    def boot_us(stamp):
        return int(round((stamp.to_sec() + BOOT_OFFSET_S) * 1e6))

    def on_heartbeat(self, _):
        self.send(self.mav.heartbeat_encode(common.MAV_TYPE_QUADROTOR, common.MAV_AUTOPILOT_PX4,
                                            common.MAV_MODE_FLAG_SAFETY_ARMED | common.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED,
                                            7 << 16, common.MAV_STATE_ACTIVE))  # STABILIZED

    def on_imu(self, m):
        q = m.orientation
        r_ned_frd = ENU_TO_NED @ quat_to_matrix(q.w, q.x, q.y, q.z) @ FLU_TO_FRD.T
        w, x, y, z = matrix_to_quat(r_ned_frd)
        g = FLU_TO_FRD @ np.array([m.angular_velocity.x, m.angular_velocity.y, m.angular_velocity.z])
        a = FLU_TO_FRD @ np.array([m.linear_acceleration.x, m.linear_acceleration.y, m.linear_acceleration.z])
        t_us = self.boot_us(m.header.stamp)
        self.last_imu_stamp = m.header.stamp
        self.send(self.mav.attitude_quaternion_encode(t_us // 1000, w, x, y, z, g[0], g[1], g[2]))
        self.send(self.mav.highres_imu_encode(t_us, a[0], a[1], a[2], g[0], g[1], g[2], 0, 0, 0, 0, 0, 0, 20.0, 0x3F))

    def on_baro(self, m):
        self.send(self.mav.scaled_pressure_encode(self.boot_us(m.header.stamp) // 1000, m.fluid_pressure / 100.0, 0.0, 2000))

    def rx_loop(self):
        while not rospy.is_shutdown():
            try:
                data = self.sock.recv(4096)
            except socket.timeout:
                continue
            with self.lock:
                msgs = self.mav.parse_buffer(data) or []
            for m in msgs:
                t = m.get_type()
                if t == "TIMESYNC" and m.tc1 == 0:
                    self.send(self.mav.timesync_encode(int((rospy.Time.now().to_sec() + BOOT_OFFSET_S) * 1e9), m.ts1))
                elif t == "MANUAL_CONTROL":
                    # PX4's reading: x pitch, y roll, z throttle 0..1000, r yaw (+ clockwise).
                    c = ControlInput(lat=m.y / 1000.0, lon=m.x / 1000.0, col=m.z / 500.0 - 1.0, ped=m.r / 1000.0)
                    # The simulator's lock-step waits for an answer to the tick it published last.
                    c.header.stamp = self.last_imu_stamp
                    self.control_pub.publish(c)


if __name__ == "__main__":
    rospy.init_node("sim_autopilot_shim")
    Shim()
    rospy.spin()
