#!/usr/bin/python3
"""BagRecorderNodelet in a real manager: a burst of messages published as fast as the socket
takes them is recorded whole (rosbag record's 100-message queues drop such a burst), latched
topics stay latched in the bag, the bag appears under its name only once closed, and bad
parameters are refused with an error that names them (and no bag)."""
import os
import signal
import subprocess
import sys
import tempfile
import time
import unittest

import rosbag
import rospy
import rostest
from diagnostic_msgs.msg import DiagnosticArray
from rosgraph_msgs.msg import Log
from sensor_msgs.msg import Imu
from std_msgs.msg import String
from tf2_msgs.msg import TFMessage
from geometry_msgs.msg import TransformStamped

MANAGER = "uav_manager"


def load_recorder(name, params):
    args = ["rosrun", "nodelet", "nodelet", "load", "uav_indoor_nav/BagRecorderNodelet", MANAGER, "__name:=" + name]
    args += ["_%s:=%s" % kv for kv in params.items()]
    return subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def unload(proc):
    # What roslaunch does at shutdown: SIGINT makes `nodelet load` unload the nodelet.
    proc.send_signal(signal.SIGINT)
    proc.wait(timeout=60)


def wait_for(cond, timeout, what):
    end = time.time() + timeout
    while time.time() < end:
        if cond():
            return
        time.sleep(0.05)
    raise AssertionError("timed out after %.0f s waiting for %s" % (timeout, what))


class BagRecorder(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.logs = []
        rospy.Subscriber("/rosout", Log, lambda m: cls.logs.append(m.msg), queue_size=1000)
        cls.work = tempfile.mkdtemp(prefix="uav_bag_recorder_")
        cls.diag = {}

        def on_diag(msg):
            for st in msg.status:
                if st.hardware_id == "bag_recorder":
                    cls.diag.update({kv.key: kv.value for kv in st.values})
        rospy.Subscriber("/diagnostics", DiagnosticArray, on_diag, queue_size=100)

    def error_logged(self, text):
        return any(text in m for m in self.logs)

    def test_burst_recorded_whole_and_latched_kept(self):
        n = int(rospy.get_param("~burst", 5000))
        path = os.path.join(self.work, "sub", "burst.bag")
        static = rospy.Publisher("/tf_static", TFMessage, queue_size=1, latch=True)
        t = TransformStamped()
        t.header.frame_id, t.child_frame_id = "base_link", "laser"
        t.transform.rotation.w = 1.0
        static.publish(TFMessage(transforms=[t]))
        # queue_size=None: publish() blocks until the socket takes the message, so nothing is
        # dropped on this side; whatever is missing was dropped by the recorder.
        pub = rospy.Publisher("/burst", Imu, queue_size=None)
        proc = load_recorder("record", {"path": path, "topics": "/burst /tf_static", "compression": "lz4"})
        # The recorder announces its bag (latched) once it has subscribed to every topic.
        self.assertEqual(rospy.wait_for_message("/record/bag", String, timeout=60).data, path)
        wait_for(lambda: pub.get_num_connections() > 0 and static.get_num_connections() > 0, 60,
                 "the recorder to subscribe to /burst and /tf_static")
        for i in range(n):
            m = Imu()
            m.header.seq = i
            m.header.stamp = rospy.Time(1, i)
            m.linear_acceleration.z = float(i)
            pub.publish(m)
        self.assertTrue(os.path.exists(path + ".active"), "no %s.active while recording" % path)
        self.assertFalse(os.path.exists(path), "%s exists before the recorder closed it" % path)
        # Unloading drops what is still queued: wait until the recorder's diagnostics count all.
        wait_for(lambda: self.diag.get("/burst") == str(n), 120, "the recorder's diagnostics to count %d on /burst" % n)
        unload(proc)
        wait_for(lambda: os.path.exists(path), 60, path)
        with rosbag.Bag(path) as bag:
            got = [int(m.linear_acceleration.z) for _, m, _ in bag.read_messages(topics=["/burst"])]
            conns = {c.topic: c for c in bag._connections.values()}
        print("bag_recorder: %d of %d burst messages recorded" % (len(got), n))
        self.assertEqual(sorted(got), list(range(n)), "the recorder lost or duplicated messages of the burst")
        self.assertEqual(conns["/tf_static"].header.get("latching"), b"1", "/tf_static not recorded as latched")
        self.assertNotEqual(conns["/burst"].header.get("latching"), b"1", "/burst recorded as latched")

    def assert_refused(self, name, params, error):
        """The recorder loaded with params logs `error` and writes no bag."""
        path = os.path.join(self.work, name + ".bag")
        proc = load_recorder(name, dict(params, path=path))
        wait_for(lambda: self.error_logged(error), 60, "the error '%s'" % error)
        unload(proc)
        self.assertFalse(os.path.exists(path) or os.path.exists(path + ".active"), "a bag was written anyway")

    def test_bad_compression_is_refused(self):
        self.assert_refused("record_zip", {"topics": "/burst", "compression": "zip"},
                            "~compression must be none, lz4 or bz2, not 'zip'")

    def test_no_topics_is_refused(self):
        self.assert_refused("record_none", {}, "~path (the bag file) and ~topics (a list of names) are required")

    def test_bad_topic_name_is_refused(self):
        self.assert_refused("record_bad_name", {"topics": "/imu/data bad!name"},
                            "~topics: 'bad!name' is not a valid topic name")


if __name__ == "__main__":
    rospy.init_node("bag_recorder_checker")
    rostest.rosrun("uav_indoor_nav", "bag_recorder", BagRecorder, sys.argv)
