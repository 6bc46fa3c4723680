#!/usr/bin/python3
"""Checks a topic's publishing rate from its messages' header stamps (sim time) and the
publisher's sequence numbers, not from arrival times: with a simulator stepping faster than real
time, arrival times measure the machine's load (hztest failed in CI on a correct 50 Hz stream).
roscpp writes each publication's own counter into header.seq, so a message the subscriber never
got still counts: rate = (seq_last - seq_first) / (stamp_last - stamp_first).

Parameters (hztest's names): ~topic, ~hz, ~hzerror [Hz], ~test_duration [stamp s],
~wait_time [wall s, for the topic to appear and the span to fill]."""
import sys
import time
import unittest

import rospy
import rostest
import rostopic


class StampRate(unittest.TestCase):
    def test_rate(self):
        topic = rospy.get_param("~topic")
        hz = float(rospy.get_param("~hz"))
        hzerror = float(rospy.get_param("~hzerror"))
        span_needed = float(rospy.get_param("~test_duration"))
        wait = float(rospy.get_param("~wait_time", 60.0))
        end = time.time() + wait
        cls = None
        while cls is None and time.time() < end and not rospy.is_shutdown():
            cls, _, _ = rostopic.get_topic_class(rospy.resolve_name(topic), blocking=False)
            if cls is None:
                time.sleep(0.1)
        self.assertIsNotNone(cls, "%s was not advertised within %.0f s" % (topic, wait))
        self.assertTrue(cls._has_header, "%s (%s) has no header to take stamps from" % (topic, cls._type))
        got = []
        sub = rospy.Subscriber(topic, cls, lambda m: got.append((m.header.seq, m.header.stamp.to_sec())),
                               queue_size=100000, buff_size=1 << 26, tcp_nodelay=True)
        while time.time() < end and not rospy.is_shutdown():
            if len(got) > 1 and got[-1][1] - got[0][1] >= span_needed:
                break
            time.sleep(0.05)
        sub.unregister()
        msgs = list(got)
        self.assertGreater(len(msgs), 1, "fewer than 2 messages on %s within %.0f s (wall)" % (topic, wait))
        (s0, t0), (s1, t1) = msgs[0], msgs[-1]
        self.assertGreaterEqual(t1 - t0, span_needed,
                                "%s: only %.2f s of stamps within %.0f s (wall)" % (topic, t1 - t0, wait))
        rate = (s1 - s0) / (t1 - t0)
        # Each step between two received messages: stamps advance, one period per sequence number.
        periods = []
        for (sa, ta), (sb, tb) in zip(msgs, msgs[1:]):
            self.assertGreater(sb, sa, "%s: sequence numbers not increasing (%d then %d)" % (topic, sa, sb))
            self.assertGreater(tb, ta, "%s: stamp %.4f not after %.4f" % (topic, tb, ta))
            periods.append((tb - ta) / (sb - sa))
        lost = (s1 - s0 + 1) - len(msgs)
        print("%s: %d messages over %.2f s of stamps: %.3f Hz (expected %.1f +- %.1f); period %.4f..%.4f s; "
              "%d not received by this subscriber" % (topic, len(msgs), t1 - t0, rate, hz, hzerror, min(periods),
                                                      max(periods), lost))
        self.assertLessEqual(abs(rate - hz), hzerror, "%s: %.3f Hz, expected %.1f +- %.1f" % (topic, rate, hz, hzerror))
        # Regular: no period off by more than half of the nominal one (a stall or a burst).
        self.assertLessEqual(max(abs(p * hz - 1.0) for p in periods), 0.5,
                             "%s: irregular periods %.4f..%.4f s for %.1f Hz" % (topic, min(periods), max(periods), hz))


if __name__ == "__main__":
    rospy.init_node("stamp_rate_checker", anonymous=True)
    rostest.rosrun("uav_indoor_nav", "stamp_rate", StampRate, sys.argv)
