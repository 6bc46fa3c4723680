#!/usr/bin/env python3
"""Checks that replay bags are written in time order: each chunk starts where the one before it
ends. A bag whose topics were written one after another (a tool copying some topics and then
appending others) holds overlapping chunks; rosbag play then decompresses a chunk per message,
takes a full core and falls behind even at 1x, and the estimator receives its topics late or
not at all. Writes a JUnit file for catkin's run_tests.
  check_bag_order.py --xml out.xml BAG [BAG ...]"""
import argparse
import sys
import xml.etree.ElementTree as ET

import rosbag

TOLERANCE_S = 0.05  # receipt-time jitter of rosbag record between topics


def overlaps(path):
    """(number of chunks, the chunks that start before the previous one ended)."""
    with rosbag.Bag(path) as bag:
        chunks = sorted(bag._chunks, key=lambda c: c.pos)  # file order
        bad = []
        for prev, cur in zip(chunks, chunks[1:]):
            if cur.start_time.to_sec() < prev.end_time.to_sec() - TOLERANCE_S:
                bad.append((prev.end_time.to_sec(), cur.start_time.to_sec()))
        return len(chunks), bad


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--xml", required=True)
    ap.add_argument("bags", nargs="+")
    args = ap.parse_args()
    suite = ET.Element("testsuite", name="bag_order", tests=str(len(args.bags)))
    failures = 0
    for path in args.bags:
        case = ET.SubElement(suite, "testcase", classname="bag_order", name=path.rsplit("/", 1)[-1])
        try:
            n, bad = overlaps(path)
        except Exception as e:  # unreadable bag: a failure that names it
            n, bad = 0, None
            msg = "cannot read %s: %s" % (path, e)
        if bad is None or bad:
            failures += 1
            if bad:
                msg = ("%s: %d of %d chunks start before the previous one ends (first: chunk ends at "
                       "%.3f s, next starts at %.3f s): rewrite it in time order" % (path, len(bad), n, *bad[0]))
            ET.SubElement(case, "failure", message=msg)
            print("FAIL " + msg)
        else:
            print("ok   %s: %d chunks in time order" % (path, n))
    suite.set("failures", str(failures))
    suite.set("errors", "0")
    suite.set("skipped", "0")
    ET.ElementTree(suite).write(args.xml)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
