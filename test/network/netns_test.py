#!/usr/bin/python3
"""The two-machine set-up, for real, on one host: two Linux network namespaces joined by a veth
pair. The ROS master and the onboard stack (the simulator as the vehicle, sim.launch) run in
one (10.200.1.1), an offboard subscriber set (and rviz under Xvfb, when available) in the
other (10.200.1.2); traffic stays inside the two namespaces. Checks, in the order they happen:
  - the offboard image stream reads the camera only while somebody watches (zero-copy report);
  - every offboard topic arrives at its rate (header stamps and seq), TF resolves
    map -> base_link offboard, the image stream stays within its bandwidth budget;
  - the offboard end of the veth goes down for 10 s mid-flight: onboard, control/input stays at
    50 Hz with no stamp gap over 40 ms, no lock-step wait times out (a nodelet that blocked
    would hold the lock-stepped simulator), the manager lives;
  - the link comes back and the offboard side receives every topic again, nothing restarted;
  - the flight is the one it would have been without the cut: a second flight, same seed, no
    offboard side, flies the same truth and estimate over the cut's sim time (the simulator is
    lock-stepped and seeded: two flights without a cut are bit-identical, measured).
Skipped (reported as skipped, not passed) where namespaces cannot be made (not root, no `ip`).
The namespaces (and with them the veth) are deleted on every exit path, stale ones of dead
runs first. Writes a JUnit file (--xml) for catkin's run_tests; prints the figures.
  netns_test.py [--xml out.xml] [--rviz auto|on|off] [--artifacts dir]"""
import argparse
import atexit
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import unittest
import xml.etree.ElementTree as ET

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
ON_IP, OFF_IP, PORT = "10.200.1.1", "10.200.1.2", 11311
RATES = {"/odom": (50.0, 1.0), "/scan": (40.0, 1.0), "/offboard/camera/image": (5.0, 0.5),
         "/flight/state": (1.0, 0.2)}  # Hz, +- Hz (stamps)
IMAGE_BUDGET_BPS = 125000.0  # bytes per second of stamps (1 Mbit/s): 160x120 mono8 at 5 Hz is ~96.6 kB/s
CUT_S = 10.0                 # the link is down this long (wall)
CONNECTED_S = 8.0            # wall seconds of every offboard topic before the cut
CONTROL_HZ, MAX_CONTROL_GAP_S = 50.0, 0.040
LOCKSTEP_TIMEOUT_S = 2.0     # simulator.launch default: a blocked nodelet shows as a wall gap this long
SAME_FLIGHT_M = 1e-3         # cut vs uncut flight, truth and estimate positions (measured: 0.0 between two uncut flights)
PREFIX = "uavnet"
ARGS = None
R = {}  # results of the run, shared by the test methods


def ip(*args, check=True):
    p = subprocess.run(["ip"] + list(args), capture_output=True, text=True)
    if check and p.returncode != 0:
        raise RuntimeError("ip %s: %s" % (" ".join(args), p.stderr.strip()))
    return p


class Namespaces:
    def __init__(self):
        tag = str(os.getpid())
        self.on, self.off = "%s_on_%s" % (PREFIX, tag), "%s_off_%s" % (PREFIX, tag)
        self.veth_on, self.veth_off = ("uvn%sa" % tag)[-15:], ("uvn%sb" % tag)[-15:]
        self.made = []

    @staticmethod
    def remove_stale():
        """Namespaces of earlier runs whose process is gone (a run killed with SIGKILL)."""
        for line in ip("netns", "list", check=False).stdout.splitlines():
            m = re.match(r"(%s_(?:on|off)_(\d+))\b" % PREFIX, line)
            if m and not os.path.exists("/proc/%s" % m.group(2)):
                ip("netns", "del", m.group(1), check=False)

    def create(self):
        for ns in (self.on, self.off):
            ip("netns", "add", ns)
            self.made.append(ns)
        ip("link", "add", self.veth_on, "type", "veth", "peer", "name", self.veth_off)
        ip("link", "set", self.veth_on, "netns", self.on)
        ip("link", "set", self.veth_off, "netns", self.off)
        for ns, dev, addr in ((self.on, self.veth_on, ON_IP), (self.off, self.veth_off, OFF_IP)):
            ip("-n", ns, "addr", "add", addr + "/24", "dev", dev)
            ip("-n", ns, "link", "set", "lo", "up")
            ip("-n", ns, "link", "set", dev, "up")

    def set_link(self, up):
        """The offboard end, as a laptop leaving the Wi-Fi: the onboard end loses its carrier."""
        ip("-n", self.off, "link", "set", self.veth_off, "up" if up else "down")

    def delete(self):
        for ns in self.made:  # the veth goes with its namespace
            ip("netns", "del", ns, check=False)
        self.made = []

    def left_over(self):
        names = [l.split()[0] for l in ip("netns", "list", check=False).stdout.splitlines() if l.strip()]
        return [n for n in names if n in (self.on, self.off)]


class Procs:
    def __init__(self):
        self.procs = []

    def start(self, ns, env, cmd, log):
        p = subprocess.Popen(["ip", "netns", "exec", ns, "env", "-u", "ROS_HOSTNAME"] + ["%s=%s" % kv for kv in env.items()] + cmd,
                             stdout=open(log, "w"), stderr=subprocess.STDOUT, start_new_session=True)
        self.procs.append(p)
        return p

    def stop(self):
        for sig, wait in ((signal.SIGINT, 15.0), (signal.SIGTERM, 5.0), (signal.SIGKILL, 5.0)):
            alive = [p for p in self.procs if p.poll() is None]
            for p in alive:
                try:
                    os.killpg(p.pid, sig)
                except ProcessLookupError:
                    pass
            end = time.time() + wait
            while time.time() < end and any(p.poll() is None for p in alive):
                time.sleep(0.1)
        self.procs = []


def read(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def wait_for(what, timeout, pred, procs=()):
    end = time.time() + timeout
    while time.time() < end:
        v = pred()
        if v:
            return v
        for p, name in procs:
            if p.poll() is not None:
                raise RuntimeError("%s exited (%d) while waiting for %s" % (name, p.returncode, what))
        time.sleep(0.2)
    raise RuntimeError("timed out after %.0f s waiting for %s" % (timeout, what))


def throttle_row(onboard):
    if not onboard or not onboard.get("zero_copy"):
        return None
    for row in onboard["zero_copy"][1]["received"]:
        if row["receiver"] == "image_throttle":
            return row
    return {"received": 0, "identical": 0}


def ros_env(own_ip):
    return {"ROS_MASTER_URI": "http://%s:%d" % (ON_IP, PORT), "ROS_IP": own_ip,
            "PATH": "/usr/bin:" + os.environ.get("PATH", "")}


def run_flight():
    if os.geteuid() != 0:
        raise unittest.SkipTest("network namespaces need root (ip netns add); not run as uid %d" % os.geteuid())
    if shutil.which("ip") is None:
        raise unittest.SkipTest("no `ip` (iproute2; scripts/install_deps.sh installs it)")
    Namespaces.remove_stale()
    ns = Namespaces()
    procs = Procs()

    def cleanup():
        procs.stop()
        ns.delete()
    atexit.register(cleanup)
    for s in (signal.SIGTERM, signal.SIGHUP):
        signal.signal(s, lambda *_: sys.exit(1))  # runs the finally below and atexit
    try:
        try:
            ns.create()
        except RuntimeError as e:
            raise unittest.SkipTest("cannot create network namespaces here: %s" % e)
        work = tempfile.mkdtemp(prefix="uav_netns_")
        R["work"] = work
        on_json, off_json = os.path.join(work, "onboard.json"), os.path.join(work, "offboard.json")
        onboard = procs.start(ns.on, ros_env(ON_IP),
                              ["roslaunch", "-p", str(PORT), os.path.join(HERE, "onboard.launch"), "results_dir:=" + work],
                              os.path.join(work, "onboard.log"))
        up = [(onboard, "the onboard launch")]
        # The flight is running: control/input flows onboard, and the zero-copy report has come.
        wait_for("control/input onboard", 180, lambda: (lambda d: d and len(d["topics"].get("/control/input", [])) > 100
                                                         and d.get("zero_copy"))(read(on_json)), up)
        R["lazy_before"] = throttle_row(wait_for("a zero-copy report", 10, lambda: (
            lambda d: d if d and d.get("zero_copy") and d["zero_copy"][0] > time.time() - 0.8 else None)(
                read(on_json)), up))
        offboard = procs.start(ns.off, ros_env(OFF_IP),
                               ["/usr/bin/python3", os.path.join(HERE, "network_monitor.py"), "offboard", off_json],
                               os.path.join(work, "offboard.log"))
        up.append((offboard, "the offboard monitor"))
        rviz = start_rviz(ns, procs, work)

        def all_arrived():
            d = read(off_json)
            return d if d and all(d["topics"].get(t) for t in RATES) and d["tf"] else None
        first = all_arrived_at = None
        d = wait_for("every offboard topic and TF map -> base_link", 90, all_arrived, up)
        all_arrived_at = time.time()
        checks = start_checks(ns, work)
        wait_for("%.0f s of offboard data" % CONNECTED_S, CONNECTED_S + 30,
                 lambda: time.time() - all_arrived_at >= CONNECTED_S, up)
        R["lazy_during"] = throttle_row(read(on_json))
        R["checks"] = finish_checks(checks)
        if rviz:
            R["screenshot_connected"] = screenshot(ns, rviz, work, "rviz_connected.png")
        R["t_connected"] = all_arrived_at
        R["t_cut"] = time.time()
        ns.set_link(False)
        time.sleep(CUT_S)  # the cut's length is the test's input, not a guess at timing
        R["t_up"] = time.time()
        ns.set_link(True)

        def recovered():
            d = read(off_json)
            if not d:
                return None
            after = [t for t in RATES if any(a[0] > R["t_up"] for a in d["topics"].get(t, []))]
            tf_after = any(a[0] > R["t_up"] for a in d["tf"])
            return d if len(after) == len(RATES) and tf_after else None
        try:
            wait_for("the offboard side to receive again", 60, recovered, up)
        except RuntimeError as e:
            R["recover_error"] = str(e)
        # Two more seconds of both sides, then the last snapshots.
        t_end = time.time() + 2.0
        wait_for("the last snapshots", 30, lambda: (lambda a, b: a and b and a["written"] > t_end and
                                                    b["written"] > t_end)(read(on_json), read(off_json)), up)
        if rviz:
            R["screenshot_recovered"] = screenshot(ns, rviz, work, "rviz_recovered.png")
        R["onboard_alive"] = onboard.poll() is None
        R["onboard"], R["offboard"] = read(on_json), read(off_json)
        procs.stop()
        run_reference(ns, procs, work)
    finally:
        cleanup()
        R["left_over"] = ns.left_over()


def cut_window(onboard):
    """Sim-time window of the comparison: a second before the cut to 3 s after (or the last pose)."""
    ctl = onboard["topics"]["/control/input"]
    cut = [e[2] for e in ctl if R["t_cut"] <= e[0] <= R["t_up"]]
    last = min(p[-1][0] for p in onboard["poses"].values())
    return min(cut) - 1.0, min(max(cut) + 3.0, last)


def run_reference(ns, procs, work):
    """The same flight (seed, launch) without anybody offboard and without a cut, as far as the
    cut flight's comparison window reaches."""
    ref = os.path.join(work, "reference")
    os.makedirs(ref, exist_ok=True)
    ref_json = os.path.join(ref, "onboard.json")
    s0, s1 = cut_window(R["onboard"])
    R["window"] = (s0, s1)
    p = procs.start(ns.on, ros_env(ON_IP),
                    ["roslaunch", "-p", str(PORT), os.path.join(HERE, "onboard.launch"), "results_dir:=" + ref],
                    os.path.join(ref, "onboard.log"))
    try:
        R["reference"] = wait_for("the reference flight to reach sim time %.1f s" % s1, 300, lambda: (
            lambda d: d if d and d["poses"] and all(v and v[-1][0] >= s1 for v in d["poses"].values())
            and len(d["poses"]) == 2 else None)(read(ref_json)), [(p, "the reference flight")])
    except RuntimeError as e:
        R["reference_error"] = str(e)
    procs.stop()


def compare_flights(a, b, s0, s1):
    """Per topic: (common stamps in [s0, s1], largest position difference [m])."""
    out = {}
    for t in ("/ground_truth/odom", "/odom"):
        pa = {round(e[0], 4): e[1:] for e in a["poses"].get(t, []) if s0 <= e[0] <= s1}
        pb = {round(e[0], 4): e[1:] for e in b["poses"].get(t, []) if s0 <= e[0] <= s1}
        common = sorted(set(pa) & set(pb))
        d = max((max(abs(x - y) for x, y in zip(pa[k], pb[k])) for k in common), default=float("inf"))
        out[t] = (len(common), d)
    return out


def window_figures(d, s0, s1):
    """The flight over the window: truth path length [m], RMS of estimate - truth height [m]."""
    tr = [e for e in d["poses"].get("/ground_truth/odom", []) if s0 <= e[0] <= s1]
    es = {round(e[0], 4): e[3] for e in d["poses"].get("/odom", []) if s0 <= e[0] <= s1}
    path = sum(((b[1] - a[1]) ** 2 + (b[2] - a[2]) ** 2) ** 0.5 for a, b in zip(tr, tr[1:]))
    dz = [es[round(e[0], 4)] - e[3] for e in tr if round(e[0], 4) in es]
    rms = (sum(x * x for x in dz) / len(dz)) ** 0.5 if dz else float("nan")
    return path, rms


# scripts/check_network.sh on both sides, as set up (must pass) and set up wrong (must fail, naming it).
CHECKS = {
    "onboard": ("on", {}, ["--peer", OFF_IP], 0, "all checks passed"),
    "offboard": ("off", {}, ["--peer", ON_IP], 0, "all checks passed"),
    "offboard_no_ros_ip": ("off", {"ROS_IP": None}, ["--peer", ON_IP], 1, "neither ROS_IP nor ROS_HOSTNAME is set"),
    "offboard_wrong_ros_ip": ("off", {"ROS_IP": "10.200.1.9"}, ["--peer", ON_IP], 1,
                              "ROS_IP=10.200.1.9 is not an address of this machine"),
    "offboard_localhost_master": ("off", {"ROS_MASTER_URI": "http://localhost:%d" % PORT}, ["--peer", ON_IP], 1,
                                  "names this machine's loopback"),
    "offboard_unresolvable_hostname": ("off", {"ROS_IP": None, "ROS_HOSTNAME": "uav-laptop.invalid"},
                                       ["--peer", ON_IP], 1, "ROS_HOSTNAME=uav-laptop.invalid does not resolve"),
}


def start_checks(ns, work):
    out = {}
    for name, (side, change, args, _, _) in CHECKS.items():
        env = dict(ros_env(OFF_IP if side == "off" else ON_IP))
        unset = [k for k, v in change.items() if v is None]
        env.update({k: v for k, v in change.items() if v is not None})
        for k in unset:
            env.pop(k, None)
        log = os.path.join(ARGS.artifacts or work, "check_network_%s.txt" % name)
        os.makedirs(os.path.dirname(log), exist_ok=True)
        cmd = ["ip", "netns", "exec", ns.on if side == "on" else ns.off, "env", "-u", "ROS_HOSTNAME", "-u", "ROS_IP"]
        cmd += ["%s=%s" % kv for kv in env.items()] + ["bash", os.path.join(ROOT, "scripts", "check_network.sh")] + args
        out[name] = (subprocess.Popen(cmd, stdout=open(log, "w"), stderr=subprocess.STDOUT), log)
    return out


def finish_checks(checks):
    res = {}
    for name, (p, log) in checks.items():
        try:
            rc = p.wait(timeout=60)
        except subprocess.TimeoutExpired:
            p.kill()
            rc = "timeout"
        with open(log) as f:
            res[name] = (rc, f.read(), log)
    return res


def start_rviz(ns, procs, work):
    want = ARGS.rviz
    have = shutil.which("Xvfb") and shutil.which("rviz") and shutil.which("import")
    if want == "off" or (want == "auto" and not have):
        R["rviz"] = "not run (%s)" % ("--rviz off" if want == "off" else "Xvfb, rviz or import missing")
        return None
    disp = ":%d" % (40 + os.getpid() % 50)
    env = dict(ros_env(OFF_IP), DISPLAY=disp, HOME=os.environ.get("HOME", "/root"))
    procs.start(ns.off, env, ["Xvfb", disp, "-screen", "0", "1280x960x24", "-nolisten", "tcp"],
                os.path.join(work, "xvfb.log"))
    time.sleep(1.0)  # Xvfb makes its socket at once; rviz retries nothing, so give it that second
    procs.start(ns.off, env, ["roslaunch", os.path.join(ROOT, "launch", "offboard.launch")],
                os.path.join(work, "rviz.log"))
    R["rviz"] = "run on %s" % disp
    return env


def screenshot(ns, env, work, name):
    out = os.path.join(ARGS.artifacts or work, name)
    os.makedirs(os.path.dirname(out), exist_ok=True)
    p = subprocess.run(["ip", "netns", "exec", ns.off, "env", "DISPLAY=" + env["DISPLAY"], "import", "-window", "root",
                        out], capture_output=True, text=True, timeout=60)
    return out if p.returncode == 0 else "failed: " + p.stderr.strip()


def window(entries, t0, t1):
    return [e for e in entries if t0 <= e[0] < t1]


def stamp_rate(entries):
    """(rate from seq and stamps, largest stamp gap between received messages, count)."""
    if len(entries) < 2:
        return float("nan"), float("nan"), len(entries)
    gaps = [b[2] - a[2] for a, b in zip(entries, entries[1:])]
    return (entries[-1][1] - entries[0][1]) / (entries[-1][2] - entries[0][2]), max(gaps), len(entries)


class OffboardOverVeth(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        run_flight()
        on, off = R["onboard"], R["offboard"]
        t_conn, t_cut, t_up = R["t_connected"], R["t_cut"], R["t_up"]
        lines = ["namespace test (results in %s); rviz: %s" % (R["work"], R.get("rviz"))]
        # Connected phase.
        total_bytes, span_sim = 0, None
        R["rates"] = {}
        for t in RATES:
            w = window(off["topics"][t], t_conn, t_cut)
            rate, gap, n = stamp_rate(w)
            nbytes = sum(e[3] for e in w)
            sim = w[-1][2] - w[0][2] if len(w) > 1 else float("nan")
            wall = w[-1][0] - w[0][0] if len(w) > 1 else float("nan")
            R["rates"][t] = (rate, n, nbytes / sim, nbytes / wall)
            span_sim = sim if t == "/odom" else span_sim
            lines.append("  %-24s %5d msgs, %.2f Hz (stamps), %8.0f B/s of stamps, %8.0f B/s wall"
                         % (t, n, rate, nbytes / sim, nbytes / wall))
        wall_span = t_cut - t_conn
        for t, entries in sorted(off["topics"].items()):
            w = window(entries, t_conn, t_cut)
            total_bytes += sum(e[3] for e in w)
            if t not in RATES:
                lines.append("  %-24s %5d msgs, %8.0f B/s wall (%d in all, latched ones before this window)"
                             % (t, len(w), sum(e[3] for e in w) / wall_span, len(entries)))
        R["total_bps_sim"], R["total_bps_wall"] = total_bytes / span_sim, total_bytes / wall_span
        R["rtf_connected"] = span_sim / wall_span
        lines.append("  all offboard topics: %.0f B/s of stamps (= on a vehicle), %.0f B/s wall at real-time factor %.2f"
                     % (R["total_bps_sim"], R["total_bps_wall"], R["rtf_connected"]))
        R["tf_connected"] = window(off["tf"], t_conn, t_cut)
        # The cut, as the offboard side saw it (a second for what was in flight).
        R["during_cut"] = {t: len(window(e, t_cut + 1.0, t_up)) for t, e in off["topics"].items()}
        R["recover_s"] = {}
        for t in list(RATES) + ["tf"]:
            entries = off["tf"] if t == "tf" else off["topics"].get(t, [])
            after = [e[0] for e in entries if e[0] > t_up]
            R["recover_s"][t] = (min(after) - t_up) if after else float("inf")
        lines.append("  link down %.1f s; offboard messages during the cut: %s; back after (s): %s"
                     % (t_up - t_cut, R["during_cut"], {k: round(v, 2) for k, v in R["recover_s"].items()}))
        # Onboard control/input around and during the cut.
        ctl = on["topics"]["/control/input"]
        R["ctl_all"] = stamp_rate(window(ctl, t_conn, time.time() + 1e9))
        cut = window(ctl, t_cut, t_up)
        R["ctl_cut"] = stamp_rate(cut)
        R["ctl_cut_wall_gap"], R["ctl_cut_wall_gap_at"] = max(((b[0] - a[0], a[0] - t_cut) for a, b in zip(cut, cut[1:])),
                                                              default=(float("inf"), 0.0))
        conn = window(ctl, t_conn, t_cut)
        R["ctl_conn_wall_gap"] = max((b[0] - a[0] for a, b in zip(conn, conn[1:])), default=float("inf"))
        R["rtf_cut"] = (cut[-1][2] - cut[0][2]) / (cut[-1][0] - cut[0][0]) if len(cut) > 1 else float("nan")
        after = [e for e in ctl if e[0] > t_up + 0.5]
        R["ctl_after"] = len(after)
        R["rtf_after"] = (after[-1][2] - after[0][2]) / (after[-1][0] - after[0][0]) if len(after) > 1 else float("nan")
        R["warnings"] = [w for w in on["rosout"] if w[0] >= t_conn - 5.0]
        R["lockstep_warnings"] = [w for w in R["warnings"] if "lockstep" in w[3]]
        lines.append("  control/input during the cut: %d msgs, %.3f Hz (stamps), largest stamp gap %.1f ms, "
                     "largest wall gap %.0f ms (%.1f s into the cut; connected: %.0f ms), real-time factor %.2f (connected %.2f, after %.2f); whole run %.3f Hz, "
                     "largest stamp gap %.1f ms; lock-step timeouts %d; %d messages after the link came back"
                     % (R["ctl_cut"][2], R["ctl_cut"][0], 1e3 * R["ctl_cut"][1], 1e3 * R["ctl_cut_wall_gap"],
                        R["ctl_cut_wall_gap_at"], 1e3 * R["ctl_conn_wall_gap"],
                        R["rtf_cut"], R["rtf_connected"], R["rtf_after"], R["ctl_all"][0], 1e3 * R["ctl_all"][1],
                        len(R["lockstep_warnings"]), R["ctl_after"]))
        lines.append("  image stream reads the camera: before anyone watched %s; while watched %s"
                     % (R["lazy_before"], R["lazy_during"]))
        for name, (rc, text, log) in R["checks"].items():
            lines.append("  check_network.sh %s: exit %s, %s (%s)" % (name, rc, text.strip().splitlines()[-1], log))
        for k in ("screenshot_connected", "screenshot_recovered"):
            if k in R:
                lines.append("  %s: %s" % (k, R[k]))
        if "reference" in R:
            s0, s1 = R["window"]
            R["same_flight"] = compare_flights(on, R["reference"], s0, s1)
            fc, fr = window_figures(on, s0, s1), window_figures(R["reference"], s0, s1)
            lines.append("  flight with the cut vs without, sim %.2f-%.2f s: %s; truth path %.3f vs %.3f m, "
                         "estimate height RMS error %.4f vs %.4f m"
                         % (s0, s1, {t: "%d stamps, largest difference %.6f m" % v for t, v in R["same_flight"].items()},
                            fc[0], fr[0], fc[1], fr[1]))
        else:
            lines.append("  reference flight: %s" % R.get("reference_error"))
        R["summary"] = "\n".join(lines)
        print(R["summary"])
        sys.stdout.flush()

    def test_0_namespaces_removed(self):
        self.assertEqual(R["left_over"], [], "network namespaces left over: %s" % R["left_over"])

    def test_1_image_stream_is_lazy(self):
        self.assertEqual(R["lazy_before"]["received"], 0,
                         "offboard image stream read %d camera frames while nobody watched" % R["lazy_before"]["received"])
        self.assertGreater(R["lazy_during"]["received"], 0, "offboard image stream read no camera frame while watched")
        self.assertEqual(R["lazy_during"]["identical"], R["lazy_during"]["received"],
                         "the image stream got copies of the camera frames: %s" % R["lazy_during"])

    def test_2_offboard_rates(self):
        for t, (hz, tol) in RATES.items():
            rate, n, _, _ = R["rates"][t]
            self.assertGreater(n, 1, "%s: no messages offboard" % t)
            self.assertLessEqual(abs(rate - hz), tol, "%s offboard: %.2f Hz, expected %.1f +- %.1f" % (t, rate, hz, tol))
        d = R["offboard"]["topics"]
        for t in ("/planner/markers", "/tf", "/tf_static", "/map", "/diagnostics", "/flight/marker"):
            self.assertTrue(window(d.get(t, []), 0, R["t_cut"]), "%s never arrived offboard" % t)

    def test_3_tf_resolves_offboard(self):
        tf = R["tf_connected"]
        self.assertGreater(len(tf), 10, "TF map -> base_link resolved only %d times offboard" % len(tf))
        self.assertGreater(tf[-1][1], tf[0][1], "TF map -> base_link offboard does not advance")

    def test_4_image_within_budget(self):
        bps = R["rates"]["/offboard/camera/image"][2]
        self.assertLessEqual(bps, IMAGE_BUDGET_BPS, "image stream %.0f B/s > budget %.0f" % (bps, IMAGE_BUDGET_BPS))

    def test_5_cut_really_cut(self):
        for t in RATES:
            self.assertEqual(R["during_cut"].get(t, 0), 0, "%s arrived offboard while the link was down" % t)

    def test_6_control_rate_through_the_cut(self):
        rate, gap, n = R["ctl_cut"]
        self.assertGreater(n, 50, "only %d control/input messages onboard during the cut" % n)
        self.assertLessEqual(abs(rate - CONTROL_HZ), 0.5, "control/input %.3f Hz during the cut" % rate)
        self.assertLessEqual(gap, MAX_CONTROL_GAP_S, "control/input stamp gap %.1f ms during the cut" % (1e3 * gap))
        self.assertLessEqual(R["ctl_all"][1], MAX_CONTROL_GAP_S,
                             "control/input stamp gap %.1f ms over the run" % (1e3 * R["ctl_all"][1]))

    def test_7_nothing_blocked_or_died(self):
        self.assertTrue(R["onboard_alive"], "the onboard launch ended (a required node died)")
        self.assertEqual(R["lockstep_warnings"], [], "lock-step waits timed out (a nodelet blocked): %s"
                         % R["lockstep_warnings"][:3])
        self.assertLess(R["ctl_cut_wall_gap"], LOCKSTEP_TIMEOUT_S,
                        "control/input stopped for %.2f s (wall) during the cut" % R["ctl_cut_wall_gap"])
        self.assertGreater(R["ctl_after"], 50, "control/input stopped after the link came back")

    def test_9_check_network_script(self):
        for name, (_, _, _, want_rc, want_text) in CHECKS.items():
            rc, text, log = R["checks"][name]
            self.assertEqual(rc, want_rc, "check_network.sh (%s) exit %s, expected %d:\n%s" % (name, rc, want_rc, text))
            self.assertIn(want_text, text, "check_network.sh (%s) did not say '%s':\n%s" % (name, want_text, text))

    def test_8_offboard_receives_again(self):
        self.assertNotIn("recover_error", R, R.get("recover_error"))
        for t, s in R["recover_s"].items():
            self.assertLess(s, float("inf"), "%s never arrived offboard after the link came back" % t)


    def test_10_flight_unchanged_by_the_cut(self):
        self.assertNotIn("reference_error", R, R.get("reference_error"))
        for t, (n, d) in R["same_flight"].items():
            self.assertGreater(n, 100, "%s: only %d common stamps with the reference flight" % (t, n))
            self.assertLessEqual(d, SAME_FLIGHT_M, "%s differs from the flight without the cut by %.6f m" % (t, d))


class JUnit(unittest.TextTestResult):
    def __init__(self, *a, **k):
        super().__init__(*a, **k)
        self.cases = []
        self._t0 = {}

    def startTest(self, test):
        self._t0[test.id()] = time.time()
        super().startTest(test)

    def _case(self, test, kind=None, text=""):
        if not hasattr(test, "_testMethodName"):
            return  # setUpClass's outcome: given to every case in main()
        self.cases.append((test.id().split(".")[-1], time.time() - self._t0.get(test.id(), time.time()), kind, text))

    def addSuccess(self, test):
        super().addSuccess(test)
        self._case(test)

    def addFailure(self, test, err):
        super().addFailure(test, err)
        self._case(test, "failure", self._exc_info_to_string(err, test))

    def addError(self, test, err):
        super().addError(test, err)
        self._case(test, "error", self._exc_info_to_string(err, test))

    def addSkip(self, test, reason):
        super().addSkip(test, reason)
        self._case(test, "skipped", reason)


def main():
    global ARGS
    p = argparse.ArgumentParser()
    p.add_argument("--xml")
    p.add_argument("--rviz", default="auto", choices=["auto", "on", "off"])
    p.add_argument("--artifacts", default=os.environ.get("UAV_NETNS_ARTIFACTS", ""))
    ARGS = p.parse_args()
    suite = unittest.defaultTestLoader.loadTestsFromTestCase(OffboardOverVeth)
    names = [t.id().split(".")[-1] for t in suite]  # the runner empties the suite
    res = unittest.TextTestRunner(resultclass=JUnit, verbosity=2, stream=sys.stdout).run(suite)
    done = {c[0] for c in res.cases}
    for n in names:  # setUpClass skipped or failed: every case gets that outcome
        if n not in done:
            skip = [r for _, r in res.skipped]
            errs = [e for _, e in res.errors]
            res.cases.append((n, 0.0, "skipped" if skip else "error", (skip or errs or ["not run"])[0]))
    if ARGS.xml:
        suite_el = ET.Element("testsuite", name="network_netns", tests=str(len(res.cases)),
                              failures=str(sum(c[2] == "failure" for c in res.cases)),
                              errors=str(sum(c[2] == "error" for c in res.cases)),
                              skipped=str(sum(c[2] == "skipped" for c in res.cases)))
        for name, t, kind, text in res.cases:
            c = ET.SubElement(suite_el, "testcase", classname="network_netns.OffboardOverVeth", name=name,
                              time="%.3f" % t)
            if kind:
                e = ET.SubElement(c, kind, message=text.splitlines()[0] if text else kind)
                e.text = text
        ET.SubElement(suite_el, "system-out").text = R.get("summary", "")
        os.makedirs(os.path.dirname(os.path.abspath(ARGS.xml)), exist_ok=True)
        ET.ElementTree(suite_el).write(ARGS.xml, encoding="utf-8", xml_declaration=True)
    if res.skipped and all(c[2] == "skipped" for c in res.cases):
        print("netns_test: SKIPPED, not passed (%d cases): %s" % (len(res.cases), res.skipped[0][1]))
    return 0 if res.wasSuccessful() else 1


if __name__ == "__main__":
    sys.exit(main())
