#!/usr/bin/python3
"""One side's view for the namespace test (test/network/netns_test.py), written as JSON to a
file every 0.5 s wall (atomically), read by the test in the root namespace.
  network_monitor.py onboard <out.json>: control/input (seq, stamp, wall arrival), the
    zero-copy report (who reads the camera), /rosout warnings and errors, and the flight
    itself: ground_truth/odom and odom positions by stamp (to compare flights).
  network_monitor.py offboard <out.json>: every offboard topic (seq, stamp, bytes, wall
    arrival) and TF map -> base_link looked up every 0.1 s wall.
Wall time throughout (time.time()): sim time stands still for a side that loses /clock."""
import json
import os
import struct
import sys
import threading
import time

import rospy
from rosgraph_msgs.msg import Log
from std_msgs.msg import String

# Offboard topics with a std_msgs/Header first (seq, stamp read from the raw bytes).
OFFBOARD_HEADER_TOPICS = ["/odom", "/scan", "/offboard/camera/image", "/flight/state"]
# Offboard topics without a header: arrivals and bytes only. /tf and /tf_static are typed
# (rospy shares one subscription per topic with the TF listener, which needs TFMessage).
# (/diagnostics has a header, but several publishers share it: its seq says nothing.)
OFFBOARD_PLAIN_TOPICS = ["/planner/markers", "/map", "/diagnostics", "/flight/marker"]
TF_TOPICS = ["/tf", "/tf_static"]


class Monitor:
    def __init__(self, side, out):
        self.side, self.out = side, out
        self.lock = threading.Lock()
        self.data = {"side": side, "topics": {}, "tf": [], "zero_copy": None, "rosout": [], "poses": {}, "written": 0.0}
        self.subs = []

    def note(self, topic, seq, stamp, size):
        with self.lock:
            self.data["topics"].setdefault(topic, []).append([time.time(), seq, stamp, size])

    def raw_cb(self, topic, header):
        def cb(msg):
            b = msg._buff
            if header and len(b) >= 12:
                seq, secs, nsecs = struct.unpack("<III", b[:12])
                self.note(topic, seq, secs + 1e-9 * nsecs, len(b))
            else:
                self.note(topic, -1, -1.0, len(b))
        return cb

    def start(self):
        if self.side == "onboard":
            from uav_indoor_nav.msg import ControlInput
            self.subs.append(rospy.Subscriber(
                "/control/input", ControlInput,
                lambda m: self.note("/control/input", m.header.seq, m.header.stamp.to_sec(), 0),
                queue_size=100000, tcp_nodelay=True))
            self.subs.append(rospy.Subscriber("/zero_copy/report", String, self.zero_copy_cb, queue_size=10))
            self.subs.append(rospy.Subscriber("/rosout_agg", Log, self.rosout_cb, queue_size=1000))
            from nav_msgs.msg import Odometry
            for t in ("/ground_truth/odom", "/odom"):
                self.subs.append(rospy.Subscriber(t, Odometry, self.pose_cb(t), queue_size=100000, tcp_nodelay=True))
        else:
            for t in OFFBOARD_HEADER_TOPICS + OFFBOARD_PLAIN_TOPICS:
                self.subs.append(rospy.Subscriber(t, rospy.AnyMsg, self.raw_cb(t, t in OFFBOARD_HEADER_TOPICS),
                                                  queue_size=1000, buff_size=1 << 24, tcp_nodelay=True))
            from io import BytesIO
            from tf2_msgs.msg import TFMessage

            def tf_cb(topic):
                def cb(m):
                    b = BytesIO()
                    m.serialize(b)
                    self.note(topic, -1, -1.0, b.tell())
                return cb
            for t in TF_TOPICS:
                self.subs.append(rospy.Subscriber(t, TFMessage, tf_cb(t), queue_size=1000, tcp_nodelay=True))
            threading.Thread(target=self.tf_loop, daemon=True).start()

    def pose_cb(self, topic):
        def cb(m):
            p = m.pose.pose.position
            with self.lock:
                self.data["poses"].setdefault(topic, []).append([m.header.stamp.to_sec(), p.x, p.y, p.z])
        return cb

    def zero_copy_cb(self, msg):
        with self.lock:
            self.data["zero_copy"] = [time.time(), json.loads(msg.data)]

    def rosout_cb(self, m):
        if m.level >= Log.WARN:
            with self.lock:
                self.data["rosout"].append([time.time(), m.level, m.name, m.msg])

    def tf_loop(self):
        import tf2_ros
        buf = tf2_ros.Buffer(cache_time=rospy.Duration(30.0))
        tf2_ros.TransformListener(buf)
        while not rospy.is_shutdown():
            try:
                t = buf.lookup_transform("map", "base_link", rospy.Time(0))
                with self.lock:
                    self.data["tf"].append([time.time(), t.header.stamp.to_sec()])
            except Exception:  # not (yet) resolvable: nothing noted
                pass
            time.sleep(0.1)

    def write(self):
        with self.lock:
            self.data["written"] = time.time()
            text = json.dumps(self.data)
        tmp = self.out + ".tmp"
        with open(tmp, "w") as f:
            f.write(text)
        os.replace(tmp, self.out)


def main():
    side, out = rospy.myargv(sys.argv)[1:3]
    rospy.init_node(side + "_monitor", anonymous=True, disable_signals=False)
    m = Monitor(side, out)
    m.start()
    while not rospy.is_shutdown():
        m.write()
        time.sleep(0.5)


if __name__ == "__main__":
    main()
