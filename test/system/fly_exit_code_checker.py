#!/usr/bin/python3
"""`scripts/fly` gives roslaunch an exit code: a simulator that refuses a bad world makes it exit
1 with a line naming the failure; a launch whose required process finishes cleanly exits 0; a
process that roslaunch leaves running (in a session of its own, holding the output) is stopped.
Each case runs its own roslaunch with its own master on a free port (never this test's master)."""
import os
import re
import socket
import subprocess
import sys
import tempfile
import unittest

import rospkg
import rospy
import rostest

PKG = rospkg.RosPack().get_path("uav_indoor_nav")
FLY = os.path.join(PKG, "scripts", "fly")


# A required node that exits at once with the given code (this script, in --exit-with mode).
NODE = ('<launch><node pkg="uav_indoor_nav" type="fly_exit_code_checker.py" name="%s" '
        'args="--exit-with %d" required="true" output="screen"/></launch>\n')
# A required node that leaves a child in its own session (as roslaunch does with a process it
# starts after its shutdown) on the output pipe, prints the child's pid and exits 0.
LEAVER = ('<launch><node pkg="uav_indoor_nav" type="fly_exit_code_checker.py" name="leaver" '
          'args="--leave-child" required="true" output="screen"/></launch>\n')


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def running(pid):
    """True while pid is a live process (a zombie that waits for its reaper is not)."""
    try:
        with open("/proc/%d/stat" % pid) as f:
            return f.read().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def fly(*args, timeout=240):
    port = free_port()
    env = dict(os.environ, ROS_MASTER_URI="http://127.0.0.1:%d" % port)
    p = subprocess.run([FLY, "-p", str(port)] + list(args), env=env, stdout=subprocess.PIPE,
                       stderr=subprocess.STDOUT, timeout=timeout, universal_newlines=True)
    return p.returncode, p.stdout


class FlyExitCode(unittest.TestCase):
    def test_bad_world_exits_nonzero(self):
        with tempfile.TemporaryDirectory() as d:
            bad = os.path.join(d, "bad.yaml")
            with open(bad, "w") as f:
                f.write("image: nothing.pgm\nresolution: -1\norigin: [0, 0, 0]\n")
            rc, out = fly("uav_indoor_nav", "sim.launch", "world:=" + bad, "duration:=5",
                          "record:=false", "results_dir:=" + d)
        self.assertEqual(rc, 1, out[-3000:])
        self.assertIn(bad, out)  # the simulator's one line names the file
        self.assertIn("fly: the launch failed", out)

    def test_clean_required_exit_is_zero(self):
        with tempfile.TemporaryDirectory() as d:
            launch = os.path.join(d, "ok.launch")
            with open(launch, "w") as f:
                f.write(NODE % ("done", 0))
            rc, out = fly(launch, timeout=60)
        self.assertEqual(rc, 0, out[-3000:])

    def test_required_process_error_exits_nonzero(self):
        with tempfile.TemporaryDirectory() as d:
            launch = os.path.join(d, "fail.launch")
            with open(launch, "w") as f:
                f.write(NODE % ("fails", 3))
            rc, out = fly(launch, timeout=60)
        self.assertEqual(rc, 1, out[-3000:])

    def test_leftover_process_is_stopped(self):
        with tempfile.TemporaryDirectory() as d:
            launch = os.path.join(d, "leave.launch")
            with open(launch, "w") as f:
                f.write(LEAVER)
            rc, out = fly(launch, timeout=60)  # without the cleanup: a timeout (tee never ends)
        self.assertEqual(rc, 0, out[-3000:])
        self.assertIn("left 1 process(es) running", out)
        m = re.search(r"leaver child pid (\d+)", out)
        self.assertIsNotNone(m, out[-3000:])
        self.assertFalse(running(int(m.group(1))), "the leftover still runs")


if __name__ == "__main__":
    if "--leave-child" in sys.argv:
        child = subprocess.Popen(["sleep", "600"], start_new_session=True)
        print("leaver child pid %d" % child.pid, flush=True)
        sys.exit(0)
    if "--exit-with" in sys.argv:
        sys.exit(int(sys.argv[sys.argv.index("--exit-with") + 1]))
    rospy.init_node("fly_exit_code_checker")
    rostest.rosrun("uav_indoor_nav", "fly_exit_code", FlyExitCode, sys.argv)
