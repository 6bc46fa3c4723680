"""Scores the fault flights of scripts/bench_faults.sh: python3 fault_table.py OUT FAULT... reads
OUT/<fault>/s<seed>/metrics.json and the rostest test/flight/fault_<fault>.test (or <fault>.test)
for its criteria, prints one markdown row per fault (median / worst over the seeds) and the seeds
that fail the rostest's criteria with the reason, and writes OUT/faults.json."""
import glob
import json
import os
import statistics
import sys
import xml.etree.ElementTree as ET

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import flight_checks  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def test_params(fault):
    for name in ("fault_%s.test" % fault, "%s.test" % fault):
        path = os.path.join(ROOT, "test", "flight", name)
        if os.path.exists(path):
            test = ET.parse(path).getroot().find("test")
            return {e.get("name"): e.get("value") for e in test.findall("param")}
    raise SystemExit("fault_table: no test/flight/fault_%s.test or %s.test" % (fault, fault))


def mw(values, worst=max):
    return "%.2f / %.2f" % (statistics.median(values), worst(values)) if values else "-"


def main():
    if len(sys.argv) < 3:
        raise SystemExit("usage: fault_table.py OUT FAULT...")
    out, faults = sys.argv[1], sys.argv[2:]
    rows, report = [], {}
    for fault in faults:
        p = test_params(fault)
        at = float(p.get("fault_at", 0.0))
        flights = []
        for d in sorted(glob.glob(os.path.join(out, fault, "s*")), key=lambda x: int(x.rsplit("s", 1)[1])):
            path = os.path.join(d, "metrics.json")
            seed = int(d.rsplit("s", 1)[1])
            if not os.path.exists(path):
                flights.append((seed, None, ["no metrics.json (see %s/log.txt)" % d]))
                continue
            with open(path) as f:
                m = json.load(f)
            flights.append((seed, m, flight_checks.failures(m, p)))
        ms = [(s, m) for s, m, _ in flights if m is not None]
        firsts, react = {}, []
        for s, m in ms:
            first = flight_checks.first_failsafe_after(m, at)
            key = "%s -> %s" % (first["reason"].replace("failsafe: ", "").split(":")[0] + ":", first["state"]) if first else "none"
            firsts.setdefault(key, []).append(s)
            if first is not None:
                react.append(first["time"] - at)
        exc = [m["fault_reactions"][0]["excursion_m"] for s, m in ms
               if m.get("fault_reactions") and m["fault_reactions"][0].get("excursion_m") is not None]
        td = [m["touchdown_speed_mps"] for s, m in ms if m.get("touchdown_speed_mps") is not None]
        clear = [m["min_clearance_m"] for s, m in ms if m.get("min_clearance_m") is not None]
        failed = {s: why for s, _, why in flights if why}
        rows.append("| %s | %s | %s | %s | %s | %s | %d/%d | %s | %s |" % (
            fault, "; ".join("%s (%s)" % (k, ",".join(map(str, v))) for k, v in firsts.items()),
            mw(react), mw(exc), "%.2f" % min(clear) if clear else "-",
            sum(m["collisions"] for _, m in ms),
            sum(1 for _, m in ms if m["landed"] and m["flight_states"][-1]["state"] == "disarmed"), len(flights),
            mw(td), ", ".join(str(s) for s in failed) if failed else "none"))
        report[fault] = {"seeds": [s for s, _, _ in flights], "failed": failed, "first_failsafe": firsts,
                         "reaction_s": react, "excursion_m": exc, "touchdown_speed_mps": td}
    print("| fault | first failsafe after the fault (seeds) | reaction s | excursion m | min clearance m | contacts "
          "| landed, disarmed | touchdown m/s | seeds failing the rostest |")
    print("|---|---|---|---|---|---|---|---|---|")
    print("\n".join(rows))
    for fault in faults:
        for s, why in report[fault]["failed"].items():
            print("%s seed %d: %s" % (fault, s, "; ".join(why)))
    with open(os.path.join(out, "faults.json"), "w") as f:
        json.dump(report, f, indent=1)


if __name__ == "__main__":
    main()
