#!/usr/bin/env python3
"""Counts test cases in catkin's JUnit results (catkin_test_results counts nested suites twice).
Prints failing cases and the closing line 'tests: N passed, N failed, N skipped'.
Exit 1 if anything failed or no test case ran."""
import glob
import os
import sys
import xml.etree.ElementTree as ET


def main(results_dir):
    passed = failed = skipped = 0
    files = sorted(glob.glob(os.path.join(results_dir, "**", "*.xml"), recursive=True))
    for path in files:
        try:
            root = ET.parse(path).getroot()
        except ET.ParseError as e:
            print("unreadable result file %s: %s" % (path, e))
            failed += 1
            continue
        cases = list(root.iter("testcase"))
        if not cases and root.get("errors", "0") != "0":
            print("FAILED (no test cases, errors): %s" % os.path.basename(path))
            failed += 1
        for c in cases:
            name = "%s.%s" % (c.get("classname", ""), c.get("name", ""))
            if c.find("failure") is not None or c.find("error") is not None:
                failed += 1
                print("FAILED: %s  (%s)" % (name, os.path.basename(path)))
            elif c.find("skipped") is not None or c.get("status") == "notrun":
                skipped += 1
            else:
                passed += 1
    print("tests: %d passed, %d failed, %d skipped" % (passed, failed, skipped))
    return 1 if failed or passed == 0 else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
