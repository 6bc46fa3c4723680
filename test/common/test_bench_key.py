#!/usr/bin/python3
"""The bench's code key (scripts/bench_key.sh) on a small git repository. Pure Python and git (no
topics); run by rostest (flight_rows.test)."""
import os
import subprocess
import tempfile
import unittest

SCRIPTS = os.path.join(os.path.dirname(os.path.realpath(__file__)), "..", "..", "scripts")


class BenchKey(unittest.TestCase):
    """scripts/bench_key.sh on a small git repository: what the flights run changes the key, the
    identification and (without mavlink in BENCH_ARGS) the MAVLink code do not."""

    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.repo = self.tmp.name
        for path in ("src/planner/a.cpp", "src/ident/b.cpp", "src/mavlink/c.cpp", "launch/identify.launch",
                     "launch/sim.launch", "docs/d.md"):
            self.write(path, "1\n")
        self.git("init", "-q")
        self.git("add", "-A")
        self.commit()

    def tearDown(self):
        self.tmp.cleanup()

    def write(self, path, text):
        full = os.path.join(self.repo, path)
        os.makedirs(os.path.dirname(full), exist_ok=True)
        with open(full, "w") as f:
            f.write(text)

    def git(self, *args):
        subprocess.run(["git", "-C", self.repo, "-c", "user.name=t", "-c", "user.email=t@t", *args],
                       check=True, capture_output=True)

    def commit(self):
        self.git("commit", "-q", "-a", "-m", "x")

    def key(self, bench_args=""):
        env = dict(os.environ, BENCH_ARGS=bench_args)
        p = subprocess.run([os.path.join(SCRIPTS, "bench_key.sh"), self.repo], capture_output=True, text=True,
                           env=env, check=True)
        return p.stdout.strip()

    def test_key_follows_the_flown_code_only(self):
        k0 = self.key()
        self.assertRegex(k0, r"^[0-9a-f]{10}$")
        for path in ("src/ident/b.cpp", "launch/identify.launch", "src/mavlink/c.cpp", "docs/d.md"):
            self.write(path, "2\n")
            self.assertEqual(self.key(), k0, path + " (uncommitted)")
            self.commit()
            self.assertEqual(self.key(), k0, path)
        self.write("src/planner/a.cpp", "2\n")
        self.assertEqual(self.key(), k0 + "+uncommitted")
        self.commit()
        self.assertNotEqual(self.key(), k0)

    def test_mavlink_flights_hash_the_bridge(self):
        k0 = self.key("mavlink_loop:=true")
        self.write("src/mavlink/c.cpp", "2\n")
        self.commit()
        self.assertNotEqual(self.key("mavlink_loop:=true"), k0)


if __name__ == "__main__":
    import rosunit
    rosunit.unitrun("uav_indoor_nav", "bench_key", BenchKey)
