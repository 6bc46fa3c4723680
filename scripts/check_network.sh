#!/usr/bin/env bash
# Checks the ROS 1 network set-up of this machine against the other one (docs/network.md).
# Run it on both sides, the vehicle (ROS master) and the laptop (rviz):
#   vehicle: export ROS_MASTER_URI=http://<vehicle>:11311 ROS_IP=<vehicle>
#   laptop:  export ROS_MASTER_URI=http://<vehicle>:11311 ROS_IP=<laptop>
#   bash scripts/check_network.sh [--peer <other machine's address>] [--hold <s>]
# Checks, one line each (ok / FAIL with what to do):
#   - ROS_MASTER_URI is set, well formed, and not localhost when a peer is given;
#   - ROS_IP or ROS_HOSTNAME is set, and is an address of this machine (what the other side
#     will be told to connect to);
#   - the peer's address resolves here and is routed;
#   - the master resolves, accepts a TCP connection and answers;
#   - every node registered with the master (the other machine's included) advertises an
#     address that resolves here and a port that accepts a connection;
#   - clocks: the offset to each other machine's Python node (the master; this script's own
#     probe node on the other side, see --hold) from its HTTP Date header's second edge.
# --hold S keeps a probe node registered for S seconds after the checks, so that the run on the
# other machine reaches this one's advertised address and compares clocks with it.
# Exit 0 when every check passed, 1 otherwise.
set -uo pipefail
PEER="" HOLD=0
while [ $# -gt 0 ]; do
  case "$1" in
    --peer) PEER="${2:-}"; shift 2 ;;
    --hold) HOLD="${2:-0}"; shift 2 ;;
    -h|--help) sed -n '2,21p' "$0"; exit 0 ;;
    *) echo "check_network: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
exec /usr/bin/python3 - "$PEER" "$HOLD" <<'PYEOF'
import email.utils
import ipaddress
import os
import socket
import subprocess
import sys
import time
import urllib.parse
import xmlrpc.client

peer, hold = sys.argv[1], float(sys.argv[2] or 0)
failures = []
MAX_CLOCK_OFFSET_S = 0.05  # TF between the machines needs better than this


def ok(msg):
    print("ok:   " + msg)


def fail(msg):
    failures.append(msg)
    print("FAIL: " + msg)


def resolve(host):
    try:
        return sorted({ai[4][0] for ai in socket.getaddrinfo(host, None, socket.AF_INET)})
    except socket.gaierror as e:
        return "does not resolve (%s)" % e.strerror


def local_addresses():
    out = subprocess.run(["ip", "-o", "-4", "addr", "show"], capture_output=True, text=True).stdout
    return {line.split()[3].split("/")[0] for line in out.splitlines() if len(line.split()) > 3}


def reach(host, port, timeout=2.0):
    try:
        with socket.create_connection((host, port), timeout=timeout):
            return None
    except OSError as e:
        return e.strerror or str(e)


def clock_offset(uri):
    """Remote minus local clock [s], as an interval (low, high), from the HTTP Date header's
    second edge: the remote second ticked between the request before (sent at t0 of that one)
    and this answer (received at t1), whatever the server's load. None: no Date header
    (roscpp nodes) or no answer."""
    u = urllib.parse.urlparse(uri)
    last, last_t0, t_end = None, None, time.time() + 3.0
    best = None
    while time.time() < t_end:
        try:
            t0 = time.time()
            s = socket.create_connection((u.hostname, u.port), timeout=1.0)
            body = xmlrpc.client.dumps(("/check_network",), "getPid")
            s.sendall(("POST /RPC2 HTTP/1.0\r\nContent-Type: text/xml\r\nContent-Length: %d\r\n\r\n%s"
                       % (len(body), body)).encode())
            head = s.recv(4096).decode("latin-1")
            t1 = time.time()
            s.close()
        except OSError:
            return best
        date = [l.split(":", 1)[1].strip() for l in head.split("\r\n") if l.lower().startswith("date:")]
        if not date:
            return None
        sec = email.utils.parsedate_to_datetime(date[0]).timestamp()
        if last is not None and sec > last:  # the remote second ticked in [last_t0, t1]
            iv = (sec - t1, sec - last_t0)
            if best is None or iv[1] - iv[0] < best[1] - best[0]:
                best = iv
            if best[1] - best[0] < 0.03:
                return best
        last, last_t0 = sec, t0
        time.sleep(0.005)
    return best


master = os.environ.get("ROS_MASTER_URI", "")
ros_ip, ros_hostname = os.environ.get("ROS_IP", ""), os.environ.get("ROS_HOSTNAME", "")
here = local_addresses()

# 1. The environment of this machine.
u = urllib.parse.urlparse(master)
if not master or u.scheme != "http" or not u.hostname or not u.port:
    fail("ROS_MASTER_URI is %r: set it to http://<vehicle address>:11311 on both machines" % master)
    master_host = None
else:
    master_host = u.hostname
    if peer and (master_host == "localhost" or master_host.startswith("127.")):
        fail("ROS_MASTER_URI=%s names this machine's loopback: the other machine is told nothing it can use; "
             "use the vehicle's network address" % master)
    else:
        ok("ROS_MASTER_URI=%s" % master)
if ros_hostname:
    if ros_ip:
        print("note: ROS_HOSTNAME=%s wins over ROS_IP=%s; unset one" % (ros_hostname, ros_ip))
    addrs = resolve(ros_hostname)
    if isinstance(addrs, str):
        fail("ROS_HOSTNAME=%s %s on this machine (add it to /etc/hosts on both machines, or use ROS_IP)"
             % (ros_hostname, addrs))
    elif not (set(addrs) & here):
        fail("ROS_HOSTNAME=%s resolves to %s, none an address of this machine (%s)"
             % (ros_hostname, ", ".join(addrs), ", ".join(sorted(here))))
    else:
        ok("ROS_HOSTNAME=%s (%s) is this machine; the other machine must resolve it too" % (ros_hostname, ", ".join(addrs)))
elif ros_ip:
    try:
        ipaddress.ip_address(ros_ip)
        if ros_ip not in here:
            fail("ROS_IP=%s is not an address of this machine (it has %s)" % (ros_ip, ", ".join(sorted(here))))
        elif ros_ip.startswith("127.") and peer:
            fail("ROS_IP=%s is loopback: the other machine cannot connect to it; use this machine's network address"
                 % ros_ip)
        else:
            ok("ROS_IP=%s is an address of this machine" % ros_ip)
    except ValueError:
        fail("ROS_IP=%r is not an IP address (a name goes in ROS_HOSTNAME)" % ros_ip)
else:
    fail("neither ROS_IP nor ROS_HOSTNAME is set: nodes advertise the hostname '%s', which the other machine "
         "probably cannot resolve; export ROS_IP=<this machine's address>" % socket.gethostname())

# 2. The peer.
if peer:
    addrs = resolve(peer)
    if isinstance(addrs, str):
        fail("peer %s %s here" % (peer, addrs))
    else:
        route = subprocess.run(["ip", "route", "get", addrs[0]], capture_output=True, text=True)
        if route.returncode != 0:
            fail("peer %s (%s): no route (%s)" % (peer, addrs[0], route.stderr.strip()))
        else:
            ok("peer %s is %s, routed via %s" % (peer, addrs[0], route.stdout.split("\n")[0].strip()))

# 3. The master.
nodes = {}
if master_host:
    addrs = resolve(master_host)
    why = addrs if isinstance(addrs, str) else reach(master_host, u.port)
    if why:
        fail("master %s:%d: %s (is roscore / the vehicle's launch running? a firewall?)" % (master_host, u.port, why))
    else:
        try:
            m = xmlrpc.client.ServerProxy(master)
            code, msg, state = m.getSystemState("/check_network")
            names = sorted({n for kind in state for _, ns in kind for n in ns})
            for n in names:
                c, _, uri = m.lookupNode("/check_network", n)
                if c == 1:
                    nodes[n] = uri
            ok("master %s:%d answers (%d nodes registered)" % (master_host, u.port, len(nodes)))
        except (OSError, xmlrpc.client.Error) as e:
            fail("master %s:%d accepts connections but does not answer XML-RPC: %s" % (master_host, u.port, e))

# 4. Every node's advertised address and port, from here.
for n, uri in sorted(nodes.items()):
    nu = urllib.parse.urlparse(uri)
    addrs = resolve(nu.hostname)
    if isinstance(addrs, str):
        fail("node %s advertises %s: host '%s' %s here (set ROS_IP on the machine running it)"
             % (n, uri, nu.hostname, addrs))
        continue
    why = reach(nu.hostname, nu.port)
    if why:
        fail("node %s advertises %s: %s (a firewall, or the wrong ROS_IP there)" % (n, uri, why))
    else:
        ok("node %s at %s reachable" % (n, uri))

# 5. Clocks, against every other machine with a Python XML-RPC server (Date header).
checked = set()
for n, uri in sorted(nodes.items()) + ([("master", master)] if master_host else []):
    host = urllib.parse.urlparse(uri).hostname
    addrs = resolve(host)
    if isinstance(addrs, str) or set(addrs) & here or host in checked:
        continue
    iv = clock_offset(uri)
    if iv is None:
        continue
    checked.add(host)
    off, err = (iv[0] + iv[1]) / 2.0, (iv[1] - iv[0]) / 2.0
    if min(abs(iv[0]), abs(iv[1])) > MAX_CLOCK_OFFSET_S and iv[0] * iv[1] > 0:
        fail("clock of %s (%s) is %+.3f +- %.3f s from this one: TF across machines breaks; run chrony/NTP on both"
             % (host, n, off, err))
    elif err > MAX_CLOCK_OFFSET_S:
        print("note: clock of %s (%s) %+.3f +- %.3f s from this one: too loaded to tell better" % (host, n, off, err))
    else:
        ok("clock of %s (%s) within %+.3f +- %.3f s of this one" % (host, n, off, err))
if not checked:
    print("note: no other machine's clock compared (run `check_network.sh --hold 60` on the other machine first, "
          "then this again)")

print("check_network: %d check(s) failed" % len(failures) if failures else "check_network: all checks passed")
if hold > 0 and master_host and not failures:
    # A probe node, so the other machine's run reaches this one's advertised address.
    import rospy
    rospy.init_node("check_network_probe", anonymous=True, disable_signals=True)
    print("check_network: probe node %s registered for %.0f s: run check_network.sh on the other machine now"
          % (rospy.get_name(), hold))
    sys.stdout.flush()
    time.sleep(hold)
sys.exit(1 if failures else 0)
PYEOF
