"""The flight manager's record of one flight (metrics.json) against a fault rostest's criteria.

failures(m, p) -> list of strings, empty when the flight passes. p holds the rostest's params
(test/flight/check_flight_states.py documents them); the same function scores the rostest's
one seed and scripts/fault_table.py's many (make bench with BENCH_FAULTS=1)."""


def first_failsafe_after(m, at):
    fs = [x for x in m.get("failsafes", []) if x["time"] >= at - 1e-6]
    return fs[0] if fs else None


def failures(m, p):
    out = []
    if m["collisions"] != 0:
        out.append("collided (%d)" % m["collisions"])
    if not m["landed"] or m["flight_states"][-1]["state"] != "disarmed":
        out.append("did not end landed and disarmed (last state %s)" % m["flight_states"][-1]["state"])
    if m.get("takeoff_time_s") is None:
        out.append("no take-off")
    td = m.get("touchdown_speed_mps")
    if td is None:
        out.append("no touchdown")
    elif td > float(p.get("max_touchdown_speed_mps", 0.3)):
        out.append("touchdown %.2f m/s > %.2f" % (td, float(p.get("max_touchdown_speed_mps", 0.3))))
    if "takeoff_after_s" in p:
        starts = [x["time"] for x in m["flight_states"] if x["state"] == "taking_off"]
        if not starts:
            out.append("never took off")
        elif not float(p["takeoff_after_s"]) - 1e-6 <= starts[0] <= float(p["max_takeoff_start_s"]):
            out.append("take-off started at %.2f s" % starts[0])
    if "max_est_height_rmse_m" in p:
        h = m.get("est_height_rmse_m")
        if h is None or h > float(p["max_est_height_rmse_m"]):
            out.append("est_height_rmse_m %s > %s" % (h, p["max_est_height_rmse_m"]))
    want = p.get("expect_failsafe", "")
    at = float(p.get("fault_at", 0.0))
    if not want:
        if m.get("failsafes"):
            out.append("unexpected failsafe: %s" % m["failsafes"][0]["reason"])
        return out
    first = first_failsafe_after(m, at)
    if first is None:
        out.append("no failsafe after the fault at %.2f s" % at)
        return out
    if want not in first["reason"]:
        out.append("first failsafe '%s', expected '%s'" % (first["reason"], want))
    if first["state"] != p.get("expect_failsafe_state"):
        out.append("failsafe state %s, expected %s" % (first["state"], p.get("expect_failsafe_state")))
    if first["time"] - at > float(p["max_reaction_s"]):
        out.append("reaction %.2f s > %.2f" % (first["time"] - at, float(p["max_reaction_s"])))
    if "max_excursion_m" in p:
        exc = m["fault_reactions"][0]["excursion_m"]
        if exc > float(p["max_excursion_m"]):
            out.append("excursion %.2f m > %.2f" % (exc, float(p["max_excursion_m"])))
    if str(p.get("expect_resume", False)).lower() == "true":
        later = [s for s in m["flight_states"] if s["time"] >= first["time"]]
        if not any(s["state"] == "mission" and "resumed" in s["reason"] for s in later):
            out.append("the mission did not resume")
    return out
