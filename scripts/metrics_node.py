#!/usr/bin/python3
"""Flight metrics for sim.launch (DESIGN.md "Running a flight").

Records ground truth, the estimate, the flow sensor and the clearance for `~duration` sim
seconds, prints a progress line every `~progress_period` sim seconds, then writes
<results_dir>/metrics.json and <results_dir>/trajectory.png and shuts itself down (the launch
marks it required, so the whole flight ends with it).

Inputs (all optional but ground truth; a metric whose inputs never arrived is null):
  ground_truth/odom       nav_msgs/Odometry, frame map, child base_link_truth, twist in body FLU
  ground_truth/clearance  std_msgs/Float64 [m], distance body centre -> nearest obstacle
  odom                    nav_msgs/Odometry, frame odom (static TF map -> odom = start pose)
  flow/twist              geometry_msgs/TwistWithCovarianceStamped, body FLU, stamp = middle
                          of the frame interval
  flow/status             uav_indoor_nav/FlowStatus, one per camera frame
  /tf_static              map -> odom (the start pose)

The flight spans sim time [t_start, t_start + duration], t_start = ~t_start (default 0, where the
simulator's clock starts); samples stamped before t_start are left out. Sim time is taken from
the ground-truth stamps, so /clock (1 kHz) need not reach this node (sim.launch remaps it away).

Definitions (keys of metrics.json):
  sim_time_s            sim seconds from t_start to the last ground-truth stamp
  wall_time_s           wall seconds from the first ground truth to the end; real_time_factor =
                        sim / wall
  lockstep_timeouts     simulator lockstep waits that timed out (simulator/lockstep_timeouts);
                        any > 0: the flight is not deterministic; null if never received
  distance_flown_m      sum of the horizontal (x, y) ground-truth position increments
  collisions            contact events: times the clearance went from >= body_radius (0.43 m, config/metrics.yaml)
                        to < body_radius (a contact lasting many samples counts once)
  min_clearance_m       smallest ground_truth/clearance value
  loop_closed           true if the truth got > 5 m (horizontal) from the start (start_pose,
                        read from the static TF map -> odom) and afterwards came back within
                        1.5 m of it
  flow_velocity_rmse_mps  RMS over flow/twist messages of the horizontal (body x, y) velocity
                        error against the truth's body twist linearly interpolated at the flow
                        stamp (both body FLU)
  flow_valid_fraction   flow/status messages with quality > 0 over all flow/status messages
  est_velocity_rmse_mps RMS of the horizontal world-velocity error: estimate (odom twist
                        rotated into map through odom -> base_link and map -> odom) vs truth
                        (its body twist rotated into map), truth interpolated at the estimate
                        stamp
  est_height_rmse_m     RMS of (estimate z in map) - (truth z)
  yaw_error_deg_final   heading error (estimate yaw in map - truth yaw, wrapped, degrees) at the
                        last estimate sample of the flight
  position_drift_m      horizontal distance estimate (in map) - truth at the last estimate
  drift_percent         100 * max over estimate samples with distance_flown(t) >= 10 m of
                        horizontal error(t) / distance_flown(t); null if < 10 m were flown
  ate_rmse_m            RMS over all estimate samples of the horizontal position error, with
                        the same origin (map -> odom from TF) and no alignment
  hover_rms_m           hover mode: RMS horizontal truth distance from the hold point (the
                        start, as above), over samples after start + 2 s and not
                        within [push, push + 8 s]
  step_overshoot_m      hover mode with a step (~step_at >= 0): the largest truth travel along
                        the step (the odom frame's x axis in map) beyond ~step_m after step_at
  step_settling_s       seconds from step_at until the truth is within 5 % of |step_m| of the
                        new hold point and stays there to the end; null if it never settles
                        (hover_rms_m then measures from the new hold point, skipping
                        [step_at, step_at + 8 s])
  push_recovery_s       hover mode with a push: seconds from the push (sim time push_at) until
                        the truth is back within 0.2 m of the hold point and stays within it
                        to the end (or to a later step_at); null if no push, or if it never
                        got back (see push_recovered)
Flight manager (flight/state, uav_indoor_nav/FlightState; functions flight_state_figures and
fault_reactions below):
  failsafes             list of {time, reason, state}: every state change whose reason is a failsafe
  takeoff_time_s        seconds from entering taking_off until the truth height first reaches
                        ~flight_height - 0.1 m; null if no take-off
  takeoff_overshoot_m   max truth height from take-off until 10 s after reaching it, minus
                        ~flight_height (>= 0)
  touchdown_speed_mps   the largest truth descent speed in the 0.2 s before the truth first
                        reaches the floor (standing height ~ground_height + 0.01 m) after landing
                        began; null if it never did
  flight_states         every state change {time, state, reason}
  landed                true if the last state is landed or disarmed after a take-off or an
                        airborne start, and the truth stands on the floor at the end
  fault_reactions       per scripted fault (~faults): what, at, reaction_s (first failsafe at or
                        after it, minus at), excursion_m (max horizontal truth distance from the
                        position at `at`, over the fault [at, at + duration])
  The flight ends early (~end_when_disarmed) once disarmed after having flown.
Wall following (mode wall_follow, from ground truth and the world's map; null without a map):
  wall_hold_fraction    fraction of the truth samples (5 Hz) with an obstacle on the followed
                        side within standoff_m +- 0.3 m (~standoff_m, default 1.2, the planner's
                        stand-off); "on the side": the nearest occupied cell along rays at
                        30..150 deg from the direction of travel (mirrored for right)
  standoff_rms_m        RMS of (side distance - standoff_m) over the samples with an obstacle on
                        the followed side within 2 standoff_m
  stuck_events          entries into "net displacement under 2 m over the last 30 s" (1 Hz)
  island_orbits         loops of the path (0.25 m arc samples) of 4-30 m closing within 1 m
                        around at least one occupied cell; the same loop (centres within
                        1.5 m) closed more than twice counts as one island orbit
  perimeter_coverage    fraction of the reachable free-space boundary (free cells next to
                        occupied or unknown ones, bordering the free space reachable from the
                        start with body_radius clearance) within 1.5 m of the path
Identification (mode identify; ident/status, std_msgs/String from IdentifyNodelet): no hover
figures (the excitation moves the vehicle on purpose); ident_status (the last status line) and
ident_phases (every status change {time, status}, time = the latest ground-truth stamp when it
arrived). Once the status is done or aborted, ~ident_land_delay_s (10) sim s later it calls
flight/land (std_srvs/Trigger), and the flight ends when disarmed (~end_when_disarmed).
Publishes its progress lines on metrics/progress (std_msgs/String).
Extra keys: mode, state_source, seed, world, side, literal, push_at, push_recovered, counts of each input.
"""

import json
import math
import os
import threading
import time

import numpy as np
import rospy
import yaml
from geometry_msgs.msg import TwistWithCovarianceStamped
from nav_msgs.msg import Odometry
from tf2_msgs.msg import TFMessage
from std_msgs.msg import Float64, String, UInt32
from std_srvs.srv import Trigger
from uav_indoor_nav.msg import FlightState, FlowStatus


def _definition_file():
    here = os.path.join(os.path.dirname(os.path.realpath(__file__)), "..", "config", "metrics.yaml")
    if os.path.isfile(here):
        return here
    import rospkg  # installed: config/ is under share/, not beside the script
    return os.path.join(rospkg.RosPack().get_path("uav_indoor_nav"), "config", "metrics.yaml")


DEFS = yaml.safe_load(open(_definition_file()))  # config/metrics.yaml: body_radius, loop_leave_m, loop_return_m


def quat_to_matrix(q):
    """Rotation matrix of a (normalised) quaternion message (x, y, z, w)."""
    x, y, z, w = q.x, q.y, q.z, q.w
    n = math.sqrt(x * x + y * y + z * z + w * w)
    if not n > 0.0:
        return np.full((3, 3), np.nan)
    x, y, z, w = x / n, y / n, z / n, w / n
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])


def rms(values):
    values = np.asarray(values, dtype=float)
    values = values[np.isfinite(values)]
    return float(np.sqrt(np.mean(values ** 2))) if values.size else None


def interp_rows(t_query, t, rows):
    """Linear interpolation of each column of rows (N x k) at t_query; NaN outside [t0, tN]."""
    out = np.empty((len(t_query), rows.shape[1]))
    for k in range(rows.shape[1]):
        out[:, k] = np.interp(t_query, t, rows[:, k], left=np.nan, right=np.nan)
    return out


class Definitions:
    """The numbers in the metric definitions (see the module doc); defaults as DESIGN.md."""

    def __init__(self, mode="wall_follow", t_start=0.0, push_at=-1.0, body_radius=DEFS["body_radius"],
                 loop_leave_m=DEFS["loop_leave_m"], loop_return_m=DEFS["loop_return_m"], drift_min_distance_m=10.0, hover_skip_s=2.0, push_skip_s=8.0,
                 push_radius_m=0.2, step_at=-1.0, step_m=1.0, step_dir=None, step_band=0.05):
        self.mode, self.t_start, self.push_at = mode, t_start, push_at
        # Hover step: at step_at the hold point moves step_m along step_dir (unit, map frame).
        self.step_at, self.step_m, self.step_dir, self.step_band = step_at, step_m, step_dir, step_band
        self.body_radius, self.loop_leave_m, self.loop_return_m = body_radius, loop_leave_m, loop_return_m
        self.drift_min_distance_m = drift_min_distance_m
        self.hover_skip_s, self.push_skip_s, self.push_radius_m = hover_skip_s, push_skip_s, push_radius_m


def path_length(xy):
    """Cumulative horizontal path length at each sample [m] (0 at the first)."""
    if xy.shape[0] < 2:
        return np.zeros(xy.shape[0])
    return np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(xy, axis=0), axis=1))])


def contact_events(clearance, radius):
    """Entries into contact (clearance < radius); a contact already on at the first sample counts."""
    inside = np.asarray(clearance) < radius
    if inside.size == 0:
        return 0
    return int(inside[0]) + int(np.count_nonzero(inside[1:] & ~inside[:-1]))


def loop_closed(r, leave_m, return_m):
    """r: distance from the start per sample. True if it got > leave_m away and then back < return_m."""
    left = np.nonzero(r > leave_m)[0]
    return bool(left.size and np.any(r[left[0]:] < return_m))


def drift_percent(error, distance, min_distance):
    """100 * max(error / distance) over samples with distance >= min_distance; None if none."""
    far = distance >= min_distance
    return float(100.0 * np.max(error[far] / distance[far])) if np.any(far) else None


def hover_figures(t, r, d):
    """(hover_rms_m, push_recovery_s, push_recovered) from the distance r to the hold point."""
    keep = t >= d.t_start + d.hover_skip_s
    if d.push_at >= 0:
        keep &= ~((t >= d.push_at) & (t <= d.push_at + d.push_skip_s))
    if d.step_at >= 0:
        keep &= ~((t >= d.step_at) & (t <= d.step_at + d.push_skip_s))
    hover_rms = rms(r[keep]) if np.any(keep) else None
    if d.push_at < 0 or t.size == 0 or t[-1] <= d.push_at:
        return hover_rms, None, None
    # A later step ends the push's window: recovery is judged before it.
    end = d.step_at if d.step_at > d.push_at else np.inf
    inside = t < end
    out = np.nonzero((t >= d.push_at) & inside & (r > d.push_radius_m))[0]
    if out.size == 0:
        return hover_rms, 0.0, True
    if out[-1] + 1 < np.count_nonzero(inside):  # back inside from the next sample on, to the end
        return hover_rms, float(t[out[-1] + 1] - d.push_at), True
    return hover_rms, None, False


def step_figures(t, xy, start, d):
    """(step_overshoot_m, step_settling_s) of a hover step: the largest truth travel along the
    step beyond step_m, and the seconds from step_at until the truth is within step_band * |step_m|
    of the new hold point and stays there to the end (None: never settled, or no step)."""
    if d.step_at < 0 or d.step_dir is None or t.size == 0 or t[-1] <= d.step_at:
        return None, None
    after = t >= d.step_at
    target = start + d.step_m * d.step_dir
    along = (xy[after] - start).dot(d.step_dir) * np.sign(d.step_m)
    overshoot = max(float(np.max(along)) - abs(d.step_m), 0.0)
    out = np.nonzero(after & (np.linalg.norm(xy - target, axis=1) > d.step_band * abs(d.step_m)))[0]
    if out.size == 0:
        return overshoot, 0.0
    if out[-1] + 1 < t.size:
        return overshoot, float(t[out[-1] + 1] - d.step_at)
    return overshoot, None


def flight_state_figures(states, truth, flight_height, ground_height):
    """failsafes, takeoff_time_s, takeoff_overshoot_m, touchdown_speed_mps, landed (module doc).
    states: [(t, state_name, reason)] in order; truth: rows (t, x, y, z, vx, vy, vz, ...)."""
    m = {"failsafes": [{"time": round(t, 3), "reason": r, "state": n} for t, n, r in states
                       if r.startswith("failsafe")],
         "takeoff_time_s": None, "takeoff_overshoot_m": None, "touchdown_speed_mps": None, "landed": False,
         "flight_states": [{"time": round(t, 3), "state": n, "reason": r} for t, n, r in states]}
    if truth.shape[0] == 0:
        return m
    t, z = truth[:, 0], truth[:, 3]
    t_takeoff = next((s[0] for s in states if s[1] == "taking_off"), None)
    if t_takeoff is not None:
        up = np.nonzero((t >= t_takeoff) & (z >= flight_height - 0.1))[0]
        if up.size:
            t_up = t[up[0]]
            m["takeoff_time_s"] = round(float(t_up - t_takeoff), 3)
            win = (t >= t_takeoff) & (t <= t_up + 10.0)
            m["takeoff_overshoot_m"] = round(max(0.0, float(np.max(z[win])) - flight_height), 4)
    t_land = next((s[0] for s in states if s[1] == "landing"), None)
    if t_land is not None:
        down = np.nonzero((t >= t_land) & (z <= ground_height + 0.01))[0]
        if down.size:
            t_down = t[down[0]]
            win = (t >= t_down - 0.2) & (t <= t_down)
            m["touchdown_speed_mps"] = round(max(0.0, float(np.max(-truth[win, 6]))), 4)
    flew = t_takeoff is not None or any(s[2] == "airborne start" for s in states)
    last = states[-1][1] if states else None
    m["landed"] = bool(flew and last in ("landed", "disarmed") and z[-1] <= ground_height + 0.01)
    return m


def fault_reactions(faults, failsafes, truth):
    """Per scripted fault: reaction time to the first failsafe and the horizontal excursion."""
    out = []
    for f in faults:
        at, dur = float(f.get("at", 0.0)), float(f.get("duration", 0.0))
        react = next((x["time"] - at for x in failsafes if x["time"] >= at - 1e-6), None)
        exc = None
        if truth.shape[0]:
            i0 = int(np.searchsorted(truth[:, 0], at))
            win = (truth[:, 0] >= at) & (truth[:, 0] <= at + dur)
            if i0 < truth.shape[0] and np.any(win):
                exc = round(float(np.max(np.linalg.norm(truth[win, 1:3] - truth[i0, 1:3], axis=1))), 4)
        out.append({"what": f.get("what"), "at": at, "duration": dur,
                    "reaction_s": round(react, 3) if react is not None else None, "excursion_m": exc})
    return out


def final_yaw_error_deg(truth_yaw, est_yaw, map_yaw, t_end):
    """Heading error [deg] at the last estimate sample at or before t_end: est_yaw (t, yaw in
    the estimate frame) rotated into map by map_yaw, minus the truth yaw (t, yaw in map) at
    that time; None without samples."""
    est = [e for e in est_yaw if e[0] <= t_end]
    if not est or not truth_yaw or map_yaw is None:
        return None
    t, yaw = est[-1]
    tt = np.array([r[0] for r in truth_yaw])
    ty = np.unwrap(np.array([r[1] for r in truth_yaw]))
    d = yaw + map_yaw - float(np.interp(t, tt, ty))
    return round(math.degrees(math.atan2(math.sin(d), math.cos(d))), 3)


def flight_metrics(truth, est_map, clr, flow, frames, valid, start, d):
    """Every figure but the timing ones, from the records (rows as in Metrics; truth sorted by
    time; est_map = estimate rows (t, position, velocity) in map, or None). Returns
    (dict, push_recovered)."""
    m = {}
    push_recovered = None
    if clr.shape[0]:
        m["collisions"] = contact_events(clr[:, 1], d.body_radius)
        m["min_clearance_m"] = round(float(np.min(clr[:, 1])), 4)
    if frames:
        m["flow_valid_fraction"] = round(valid / frames, 4)
    if truth.shape[0] < 2:
        return m, push_recovered
    dist = path_length(truth[:, 1:3])
    m["distance_flown_m"] = round(float(dist[-1]), 3)
    r = np.linalg.norm(truth[:, 1:3] - start, axis=1)
    m["loop_closed"] = loop_closed(r, d.loop_leave_m, d.loop_return_m)
    if flow.shape[0]:
        tb = interp_rows(flow[:, 0], truth[:, 0], truth[:, 7:9])
        m["flow_velocity_rmse_mps"] = rms(np.linalg.norm(flow[:, 1:3] - tb, axis=1))
    if est_map is not None and est_map.shape[0]:
        tp = interp_rows(est_map[:, 0], truth[:, 0], truth[:, 1:7])
        ok = np.all(np.isfinite(tp), axis=1) & np.all(np.isfinite(est_map), axis=1)
        if np.any(ok):
            e_xy = np.linalg.norm(est_map[ok, 1:3] - tp[ok, 0:2], axis=1)
            m["ate_rmse_m"] = rms(e_xy)
            m["position_drift_m"] = round(float(e_xy[-1]), 4)
            m["est_height_rmse_m"] = rms(est_map[ok, 3] - tp[ok, 2])
            m["est_velocity_rmse_mps"] = rms(np.linalg.norm(est_map[ok, 4:6] - tp[ok, 3:5], axis=1))
            dp = drift_percent(e_xy, np.interp(est_map[ok, 0], truth[:, 0], dist), d.drift_min_distance_m)
            m["drift_percent"] = round(dp, 3) if dp is not None else None
    if d.mode == "hover":
        r_hold = r
        if d.step_at >= 0 and d.step_dir is not None:
            stepped = (truth[:, 0] >= d.step_at)[:, None] * (d.step_m * d.step_dir)[None, :]
            r_hold = np.linalg.norm(truth[:, 1:3] - start - stepped, axis=1)
            ov, ts = step_figures(truth[:, 0], truth[:, 1:3], start, d)
            m["step_overshoot_m"] = round(ov, 4) if ov is not None else None
            m["step_settling_s"] = round(ts, 3) if ts is not None else None
        m["hover_rms_m"], push_s, push_recovered = hover_figures(truth[:, 0], r_hold, d)
        m["push_recovery_s"] = round(push_s, 3) if push_s is not None else None
    return m, push_recovered


# ---- wall-following metrics (ground truth + the world's map) ----

def load_occupancy(world_yaml):
    """(occupied, free, res, origin_xy) of a map_server map as the simulator reads it (trinary;
    row 0 = top = largest y); None if it cannot be read."""
    from PIL import Image
    with open(world_yaml) as f:
        w = yaml.safe_load(f)
    img = np.asarray(Image.open(os.path.join(os.path.dirname(os.path.abspath(world_yaml)), w["image"])))
    if img.ndim == 3:
        img = img[..., :3].mean(axis=2)
    img = img.astype(float)
    if int(w.get("negate", 0)):
        img = 255.0 - img
    mode = str(w.get("mode", "trinary"))
    occ_t, free_t = float(w["occupied_thresh"]), float(w["free_thresh"])
    if mode == "raw":
        occ = (img <= 100.0) & (img >= 100.0 * occ_t)
        free = img <= 100.0 * free_t
    else:
        p = (255.0 - img) / 255.0
        occ, free = p > occ_t, p < free_t
    return occ, free, float(w["resolution"]), (float(w["origin"][0]), float(w["origin"][1]))


def _cells(xy, res, origin, shape):
    """(row, col, inside) of map points."""
    col = np.floor((xy[..., 0] - origin[0]) / res).astype(int)
    row = shape[0] - 1 - np.floor((xy[..., 1] - origin[1]) / res).astype(int)
    inside = (row >= 0) & (col >= 0) & (row < shape[0]) & (col < shape[1])
    return np.clip(row, 0, shape[0] - 1), np.clip(col, 0, shape[1] - 1), inside


def side_distance(xy, heading, occ, res, origin, side, max_range):
    """Per sample: the nearest occupied cell [m] along rays 30..150 deg from heading toward the
    followed side (10 deg apart, steps of res / 2, up to max_range); inf if none."""
    sgn = 1.0 if side == "left" else -1.0
    angles = sgn * np.radians(np.arange(30.0, 151.0, 10.0))
    steps = np.arange(0.5 * res, max_range, 0.5 * res)
    a = heading[:, None, None] + angles[None, :, None]
    pts = np.stack([xy[:, 0, None, None] + steps[None, None, :] * np.cos(a),
                    xy[:, 1, None, None] + steps[None, None, :] * np.sin(a)], axis=-1)
    r, c, inside = _cells(pts, res, origin, occ.shape)
    hit = occ[r, c] & inside
    first = np.where(hit.any(axis=2), steps[np.argmax(hit, axis=2)], np.inf)
    return first.min(axis=1)


def travel_heading(truth):
    """Direction of travel per truth row from the world velocity; held while slower than 0.1 m/s."""
    h = np.arctan2(truth[:, 5], truth[:, 4])
    slow = np.hypot(truth[:, 4], truth[:, 5]) < 0.1
    last = 0.0
    for i in range(h.size):
        if slow[i]:
            h[i] = last
        last = h[i]
    return h


def wall_hold(truth, occ, res, origin, side, standoff, band=0.3, rate_hz=5.0):
    """(wall_hold_fraction, standoff_rms_m) from truth rows (t, x, y, z, vx, vy, ...)."""
    if truth.shape[0] < 2:
        return None, None
    keep = np.concatenate([[True], np.diff(np.floor(truth[:, 0] * rate_hz)) > 0])
    tr = truth[keep]
    d = side_distance(tr[:, 1:3], travel_heading(tr), occ, res, origin, side, 2.0 * standoff)
    held = np.abs(d - standoff) <= band
    seen = np.isfinite(d)
    rms_v = float(np.sqrt(np.mean((d[seen] - standoff) ** 2))) if np.any(seen) else None
    return round(float(np.mean(held)), 4), (round(rms_v, 4) if rms_v is not None else None)


def stuck_events(truth, window_s=30.0, min_displacement_m=2.0):
    """Entries into 'net displacement under min_displacement_m over the last window_s' (1 Hz)."""
    if truth.shape[0] < 2:
        return 0
    t = truth[:, 0]
    grid = np.arange(t[0] + window_s, t[-1] + 1e-9, 1.0)
    if grid.size == 0:
        return 0
    x, y = np.interp(grid, t, truth[:, 1]), np.interp(grid, t, truth[:, 2])
    x0, y0 = np.interp(grid - window_s, t, truth[:, 1]), np.interp(grid - window_s, t, truth[:, 2])
    stuck = np.hypot(x - x0, y - y0) < min_displacement_m
    return int(stuck[0]) + int(np.count_nonzero(stuck[1:] & ~stuck[:-1]))


def path_loops(xy, occ, res, origin, min_len=4.0, max_len=30.0, close_m=1.0, step=0.25):
    """Small closed loops of the path around an obstacle: list of (centre_x, centre_y, length)."""
    from matplotlib.path import Path
    if xy.shape[0] < 2:
        return []
    s = path_length(xy)
    grid = np.arange(0.0, s[-1], step)
    p = np.column_stack([np.interp(grid, s, xy[:, 0]), np.interp(grid, s, xy[:, 1])])
    k_min, k_max = int(min_len / step), int(max_len / step)
    loops, i = [], 0
    occ_rc = None
    while i + k_min < p.shape[0]:
        seg = p[i + k_min:min(p.shape[0], i + k_max + 1)]
        near = np.nonzero(np.hypot(seg[:, 0] - p[i, 0], seg[:, 1] - p[i, 1]) < close_m)[0]
        found = False
        for j in (i + k_min + near):
            poly = p[i:j + 1]
            lo, hi = poly.min(axis=0), poly.max(axis=0)
            # occupied cells inside the loop's bounding box, then inside the loop
            c0, c1 = int((lo[0] - origin[0]) / res), int((hi[0] - origin[0]) / res) + 1
            r1 = occ.shape[0] - 1 - int((lo[1] - origin[1]) / res)
            r0 = occ.shape[0] - 1 - int((hi[1] - origin[1]) / res)
            r0, r1, c0, c1 = max(r0, 0), min(r1, occ.shape[0] - 1), max(c0, 0), min(c1, occ.shape[1] - 1)
            rr, cc = np.nonzero(occ[r0:r1 + 1, c0:c1 + 1])
            if rr.size == 0:
                continue
            cx = origin[0] + (cc + c0 + 0.5) * res
            cy = origin[1] + (occ.shape[0] - 1 - (rr + r0) + 0.5) * res
            if np.any(Path(poly).contains_points(np.column_stack([cx, cy]))):
                loops.append((float(poly[:, 0].mean()), float(poly[:, 1].mean()), (j - i) * step))
                i, found = j, True
                break
        if not found:
            i += 1
    return loops


def island_orbits(loops, same_m=1.5, more_than=2):
    """Loops grouped by centre (within same_m); groups closed more than `more_than` times."""
    groups = []
    for cx, cy, _ in loops:
        for g in groups:
            if math.hypot(g[0] - cx, g[1] - cy) < same_m:
                g[2] += 1
                break
        else:
            groups.append([cx, cy, 1])
    return sum(1 for g in groups if g[2] > more_than)


def perimeter_coverage(xy, start, occ, free, res, origin, body_radius=DEFS["body_radius"], reach_m=1.5):
    """Fraction of the reachable free-space boundary within reach_m of the path."""
    from scipy import ndimage
    if xy.shape[0] < 1:
        return None
    clear = ndimage.distance_transform_edt(~occ & free) * res  # unknown counts as not free
    ok = free & (clear >= body_radius)
    labels, _ = ndimage.label(ok)
    r, c, inside = _cells(np.asarray(start, float)[None, :], res, origin, occ.shape)
    if not inside[0] or labels[r[0], c[0]] == 0:
        return None
    reach = labels == labels[r[0], c[0]]
    near_reach = ndimage.binary_dilation(reach, iterations=int(math.ceil(body_radius / res)) + 1)
    boundary = free & near_reach & ndimage.binary_dilation(~free, iterations=1)
    if not np.any(boundary):
        return None
    path_mask = np.zeros(occ.shape, bool)
    pr, pc, pin = _cells(xy, res, origin, occ.shape)
    path_mask[pr[pin], pc[pin]] = True
    d = ndimage.distance_transform_edt(~path_mask) * res
    return round(float(np.mean(d[boundary] <= reach_m)), 4)


def wall_following_metrics(truth, world_yaml, side, standoff, start, body_radius=DEFS["body_radius"]):
    """The five wall-following keys (None where they cannot be computed)."""
    out = {"wall_hold_fraction": None, "standoff_rms_m": None, "stuck_events": None, "island_orbits": None,
           "perimeter_coverage": None}
    if truth.shape[0] < 2:
        return out
    out["stuck_events"] = stuck_events(truth)
    if not world_yaml:
        return out
    occ, free, res, origin = load_occupancy(world_yaml)
    out["wall_hold_fraction"], out["standoff_rms_m"] = wall_hold(truth, occ, res, origin, side, standoff)
    out["island_orbits"] = island_orbits(path_loops(truth[:, 1:3], occ, res, origin))
    if start is not None:
        out["perimeter_coverage"] = perimeter_coverage(truth[:, 1:3], start, occ, free, res, origin, body_radius)
    return out


class Metrics:
    def __init__(self):
        self.duration = float(rospy.get_param("~duration", 60.0))
        self.results_dir = os.path.expanduser(rospy.get_param("~results_dir", "results"))
        self.world = rospy.get_param("~world", "")
        self.mode = rospy.get_param("~mode", "wall_follow")
        self.state_source = rospy.get_param("~state_source", "estimate")
        self.seed = rospy.get_param("~seed", 0)
        push_at = rospy.get_param("~push_at", -1.0)
        self.push_at = float(push_at) if str(push_at).strip() not in ("", "none", "None") else -1.0
        self.progress_period = float(rospy.get_param("~progress_period", 5.0))
        self.body_radius = float(rospy.get_param("~body_radius", DEFS["body_radius"]))
        self.loop_leave_m = float(rospy.get_param("~loop_leave_m", DEFS["loop_leave_m"]))
        self.loop_return_m = float(rospy.get_param("~loop_return_m", DEFS["loop_return_m"]))
        self.drift_min_distance_m = float(rospy.get_param("~drift_min_distance_m", 10.0))
        self.hover_skip_s = float(rospy.get_param("~hover_skip_s", 2.0))
        self.push_skip_s = float(rospy.get_param("~push_skip_s", 8.0))
        self.push_radius_m = float(rospy.get_param("~push_radius_m", 0.2))
        self.step_at = float(rospy.get_param("~step_at", -1.0))
        self.step_m = float(rospy.get_param("~step_m", 1.0))
        self.side = str(rospy.get_param("~side", "left"))
        self.literal = bool(rospy.get_param("~literal", False))
        self.standoff_m = float(rospy.get_param("~standoff_m", 1.2))
        if self.side not in ("left", "right"):
            rospy.logwarn("metrics: ~side '%s' is neither left nor right; using left", self.side)
            self.side = "left"
        self.map_frame = rospy.get_param("~map_frame", "map")
        self.stall_timeout = float(rospy.get_param("~stall_timeout", 60.0))
        self.odom_frame = rospy.get_param("~odom_frame", "odom")
        self.start = None
        # The flight is sim time [t_start, t_start + duration]; the simulator starts its clock at 0.
        self.t_start = float(rospy.get_param("~t_start", 0.0))
        self.flight_height = float(rospy.get_param("~flight_height", 1.5))
        self.ground_height = float(rospy.get_param("~ground_height", 0.1))
        self.end_when_disarmed = bool(rospy.get_param("~end_when_disarmed", True))
        self.faults = self.read_faults(rospy.get_param("~faults", ""))
        self.states = []  # (t, state_name, reason) from flight/state
        self.ident_land_delay_s = float(rospy.get_param("~ident_land_delay_s", 10.0))
        self.ident_phases = []     # (t, status) from ident/status, mode identify
        self.ident_land_at = None  # sim time to call flight/land (mode identify, once finished)

        self.lock = threading.Lock()
        self.truth = []      # (t, x, y, z, vx, vy, vz world, vbx, vby body)
        self.estimate = []   # (t, x, y, z, vx, vy, vz) in the estimate's frame, world velocity
        self.truth_yaw = []  # (t, yaw in map) of the truth
        self.est_yaw = []    # (t, yaw in the estimate frame), the latest samples
        self.estimate_frame = None
        self.clearance = []  # (t, clearance)
        self.flow = []       # (t, vx, vy) body
        self.flow_frames = 0
        self.flow_valid = 0
        self.map_T_odom = None  # (R 3x3, p 3) from TF, looked up once (static)
        self.finished = False

        self.static_tf = {}       # (parent, child) -> (R, p), from /tf_static
        self.lockstep_timeouts = None
        self.latest_truth_t = None
        # Queues long enough that a busy CPU delays but never drops a sample.
        q = 5000
        self.subs = [
            rospy.Subscriber("ground_truth/odom", Odometry, self.on_truth, queue_size=q),
            rospy.Subscriber("ground_truth/clearance", Float64, self.on_clearance, queue_size=q),
            rospy.Subscriber("odom", Odometry, self.on_estimate, queue_size=q),
            rospy.Subscriber("flow/twist", TwistWithCovarianceStamped, self.on_flow, queue_size=q),
            rospy.Subscriber("flow/status", FlowStatus, self.on_flow_status, queue_size=q),
            rospy.Subscriber("/tf_static", TFMessage, self.on_tf_static, queue_size=100),
            # Latched count of simulator lockstep waits that timed out (any: not deterministic).
            rospy.Subscriber("simulator/lockstep_timeouts", UInt32, self.on_lockstep_timeouts, queue_size=10),
            rospy.Subscriber("flight/state", FlightState, self.on_flight_state, queue_size=q),
        ]
        if self.mode == "identify":
            self.subs.append(rospy.Subscriber("ident/status", String, self.on_ident_status, queue_size=100))
        # Advertised once the ground-truth topics are connected (bounded wait): the simulator
        # waits for this publisher (start_after_publishers), so the flight starts with this node
        # listening and no early sample is lost.
        deadline = time.time() + float(rospy.get_param("~connect_timeout", 10.0))
        while (not rospy.is_shutdown() and time.time() < deadline and
               min(self.subs[0].get_num_connections(), self.subs[1].get_num_connections()) == 0):
            time.sleep(0.01)
        if min(self.subs[0].get_num_connections(), self.subs[1].get_num_connections()) == 0:
            rospy.logwarn("metrics: ground_truth/odom or ground_truth/clearance not connected yet; starting anyway")
        self.progress_pub = rospy.Publisher("metrics/progress", String, queue_size=10, latch=True)

    # ---- callbacks (rospy threads) ----
    def on_truth(self, msg):
        p, v = msg.pose.pose.position, msg.twist.twist.linear
        r = quat_to_matrix(msg.pose.pose.orientation)
        vw = r.dot([v.x, v.y, v.z])
        t = msg.header.stamp.to_sec()
        with self.lock:
            self.truth.append((t, p.x, p.y, p.z, vw[0], vw[1], vw[2], v.x, v.y))
            self.truth_yaw.append((t, math.atan2(r[1, 0], r[0, 0])))
            self.latest_truth_t = t if self.latest_truth_t is None else max(self.latest_truth_t, t)

    def on_clearance(self, msg):
        # std_msgs/Float64 has no stamp: it is published on the ground-truth tick, so it gets the
        # newest ground-truth stamp (only the order within the clearance series matters).
        with self.lock:
            self.clearance.append((self.latest_truth_t if self.latest_truth_t is not None else 0.0, msg.data))

    def on_lockstep_timeouts(self, msg):
        self.lockstep_timeouts = int(msg.data)

    def on_tf_static(self, msg):
        with self.lock:
            for tf in msg.transforms:
                t = tf.transform.translation
                self.static_tf[(tf.header.frame_id.lstrip("/"), tf.child_frame_id.lstrip("/"))] = (
                    quat_to_matrix(tf.transform.rotation), np.array([t.x, t.y, t.z]))

    def on_estimate(self, msg):
        p, v = msg.pose.pose.position, msg.twist.twist.linear
        r = quat_to_matrix(msg.pose.pose.orientation)
        vw = r.dot([v.x, v.y, v.z])
        with self.lock:
            self.est_yaw.append((msg.header.stamp.to_sec(), math.atan2(r[1, 0], r[0, 0])))
            if len(self.est_yaw) > 200:
                del self.est_yaw[:100]
            self.estimate_frame = msg.header.frame_id
            self.estimate.append((msg.header.stamp.to_sec(), p.x, p.y, p.z, vw[0], vw[1], vw[2]))

    def on_flow(self, msg):
        v = msg.twist.twist.linear
        with self.lock:
            self.flow.append((msg.header.stamp.to_sec(), v.x, v.y))

    def on_flow_status(self, msg):
        with self.lock:
            self.flow_frames += 1
            self.flow_valid += 1 if msg.quality > 0.0 else 0

    def on_flight_state(self, msg):
        with self.lock:
            entry = (msg.header.stamp.to_sec(), msg.state_name, msg.reason)
            if not self.states or self.states[-1][1:] != entry[1:]:
                self.states.append(entry)

    def on_ident_status(self, msg):
        with self.lock:
            t = self.latest_truth_t if self.latest_truth_t is not None else 0.0
            self.ident_phases.append((t, msg.data))
            if self.ident_land_at is None and (msg.data == "done" or msg.data.startswith("aborted")):
                self.ident_land_at = t + self.ident_land_delay_s
                rospy.loginfo("metrics: identification %s at sim %.2f s; landing at %.2f s", msg.data, t,
                              self.ident_land_at)

    def land_after_identification(self, now):
        """mode identify: flight/land once the session has been over for ident_land_delay_s."""
        with self.lock:
            due = self.ident_land_at is not None and now >= self.ident_land_at
            if due:
                self.ident_land_at = float("inf")  # once
        if not due:
            return
        try:
            rospy.wait_for_service("flight/land", timeout=5.0)
            r = rospy.ServiceProxy("flight/land", Trigger)()
            rospy.loginfo("metrics: flight/land after the identification: %s (%s)",
                          "accepted" if r.success else "refused", r.message)
        except (rospy.ROSException, rospy.ServiceException) as e:
            rospy.logerr("metrics: flight/land failed after the identification: %s", e)

    @staticmethod
    def read_faults(path):
        """The scripted faults' {what, at, duration} (the simulator validates the file)."""
        if not path:
            return []
        try:
            with open(path) as f:
                y = yaml.safe_load(f) or []
            return list(y.get("faults", []) if isinstance(y, dict) else y)
        except (OSError, yaml.YAMLError, AttributeError) as e:
            rospy.logerr("metrics: faults %s: %s", path, e)
            return []

    def flown_and_disarmed(self):
        with self.lock:
            names = [s[1] for s in self.states]
        return "disarmed" in names[1:] and any(n in ("taking_off", "hovering", "mission") for n in names)

    # ---- helpers ----
    def lookup_map_T_odom(self):
        """Static map -> estimate frame; identity when the estimate is already in map."""
        if self.map_T_odom is not None or self.estimate_frame is None:
            return self.map_T_odom
        if self.estimate_frame == self.map_frame:
            self.map_T_odom = (np.eye(3), np.zeros(3))
            return self.map_T_odom
        with self.lock:
            self.map_T_odom = self.static_tf.get((self.map_frame, self.estimate_frame.lstrip("/")))
        return self.map_T_odom

    def snapshot(self):
        """Copies of the records, limited to the flight span [t_start, t_start + duration]."""
        with self.lock:
            arrays = (np.array(self.truth, dtype=float).reshape(-1, 9),
                      np.array(self.estimate, dtype=float).reshape(-1, 7),
                      np.array(self.clearance, dtype=float).reshape(-1, 2),
                      np.array(self.flow, dtype=float).reshape(-1, 3))
            frames, valid = self.flow_frames, self.flow_valid
        end = self.t_start + self.duration + 1e-6
        arrays = tuple(a[(a[:, 0] >= self.t_start) & (a[:, 0] <= end)] for a in arrays)
        return arrays + (frames, valid)

    def start_xy(self, truth):
        """The start (= hover hold) point: the static map -> odom origin (= start_pose), which
        the simulator publishes; the first ground-truth sample if that TF never came."""
        if self.start is None:
            with self.lock:
                tf = self.static_tf.get((self.map_frame, self.odom_frame))
            if tf is not None:
                self.start = tf[1][:2].copy()
            elif truth.shape[0]:
                rospy.logwarn("metrics: no static TF %s -> %s; the start is the first ground-truth sample",
                              self.map_frame, self.odom_frame)
                return truth[0, 1:3]
            else:
                return None
        return self.start

    def estimate_in_map(self, est):
        """Estimate positions and velocities in map, or None without the map -> odom TF."""
        if est.shape[0] == 0:
            return None
        tf = self.lookup_map_T_odom()
        if tf is None:
            return None
        r, p = tf
        pos = est[:, 1:4].dot(r.T) + p
        vel = est[:, 4:7].dot(r.T)
        return np.column_stack([est[:, 0], pos, vel])

    def definitions(self):
        return Definitions(mode=self.mode, t_start=self.t_start, push_at=self.push_at,
                           body_radius=self.body_radius, loop_leave_m=self.loop_leave_m,
                           loop_return_m=self.loop_return_m, drift_min_distance_m=self.drift_min_distance_m,
                           hover_skip_s=self.hover_skip_s, push_skip_s=self.push_skip_s,
                           push_radius_m=self.push_radius_m, step_at=self.step_at, step_m=self.step_m,
                           step_dir=self.step_direction())

    def step_direction(self):
        """The hover step's direction in map: the state frame's (odom's) x axis through the
        map -> odom TF; None without it."""
        tf = self.lookup_map_T_odom()
        if tf is None:
            return None
        return tf[0][:2, 0] / np.linalg.norm(tf[0][:2, 0])

    # ---- progress and final metrics ----
    def progress(self, now):
        truth, est, clr, _, _, _ = self.snapshot()
        dist = path_length(truth[:, 1:3])[-1] if truth.shape[0] else float("nan")
        c = clr[-1, 1] if clr.shape[0] else float("nan")
        err = float("nan")
        em = self.estimate_in_map(est)
        if em is not None and truth.shape[0] >= 2:
            em = em[em[:, 0] <= truth[-1, 0]]  # the newest estimate that truth already covers
            if em.shape[0]:
                tp = interp_rows(em[-1:, 0], truth[:, 0], truth[:, 1:3])
                err = float(np.linalg.norm(em[-1, 1:3] - tp[0]))
        def fmt(v, spec):
            return spec % v if np.isfinite(v) else "n/a"
        line = ("[metrics] t %7.1f s  distance %s m  clearance %s m  estimate error %s m"
                % (now - self.t_start, fmt(dist, "%7.2f"), fmt(c, "%5.2f"), fmt(err, "%6.3f")))
        print(line, flush=True)
        self.progress_pub.publish(String(line))

    def compute(self, sim_time, wall_time):
        truth, est, clr, flow, frames, valid = self.snapshot()
        m = {
            "sim_time_s": round(sim_time, 3),
            "wall_time_s": round(wall_time, 3),
            "real_time_factor": round(sim_time / wall_time, 3) if wall_time > 0 else None,
            "lockstep_timeouts": self.lockstep_timeouts,
            "distance_flown_m": None, "collisions": None, "min_clearance_m": None,
            "loop_closed": None, "flow_velocity_rmse_mps": None, "flow_valid_fraction": None,
            "est_velocity_rmse_mps": None, "est_height_rmse_m": None, "position_drift_m": None,
            "drift_percent": None, "ate_rmse_m": None, "hover_rms_m": None, "push_recovery_s": None,
            "step_overshoot_m": None, "step_settling_s": None,
            "wall_hold_fraction": None, "standoff_rms_m": None, "stuck_events": None, "island_orbits": None,
            "perimeter_coverage": None,
        }
        extra = {"mode": self.mode, "state_source": self.state_source, "seed": self.seed,
                 "world": self.world, "side": self.side, "literal": self.literal, "push_at": self.push_at if self.push_at >= 0 else None,
                 "step_at": self.step_at if self.step_at >= 0 else None, "step_m": self.step_m if self.step_at >= 0 else None,
                 "push_recovered": None,
                 "samples": {"ground_truth": int(truth.shape[0]), "estimate": int(est.shape[0]),
                             "clearance": int(clr.shape[0]), "flow_twist": int(flow.shape[0]),
                             "flow_status": int(frames)}}
        if truth.shape[0]:
            truth = truth[np.argsort(truth[:, 0], kind="stable")]
        figures, extra["push_recovered"] = flight_metrics(
            truth, self.estimate_in_map(est), clr, flow, frames, valid,
            self.start_xy(truth) if truth.shape[0] else None, self.definitions())
        m.update(figures)
        tf = self.lookup_map_T_odom()
        with self.lock:
            truth_yaw, est_yaw = list(self.truth_yaw), list(self.est_yaw)
        m["yaw_error_deg_final"] = final_yaw_error_deg(
            truth_yaw, est_yaw, math.atan2(tf[0][1, 0], tf[0][0, 0]) if tf is not None else None,
            self.t_start + self.duration + 1e-6)
        if self.mode == "wall_follow":
            try:
                m.update(wall_following_metrics(truth, self.world, self.side, self.standoff_m,
                                                self.start_xy(truth) if truth.shape[0] else None, self.body_radius))
            except Exception as e:  # noqa: BLE001 (a bad map must not lose the other metrics)
                rospy.logerr("metrics: wall-following metrics failed: %s", e)
        for k in ("flow_velocity_rmse_mps", "est_velocity_rmse_mps", "est_height_rmse_m", "ate_rmse_m",
                  "hover_rms_m"):
            if m[k] is not None:
                m[k] = round(m[k], 4)
        with self.lock:
            states = list(self.states)
        fs = flight_state_figures(states, truth, self.flight_height, self.ground_height)
        m.update(fs)
        if self.faults:
            m["fault_reactions"] = fault_reactions(self.faults, fs["failsafes"], truth)
        if self.mode == "identify":
            with self.lock:
                phases = list(self.ident_phases)
            m["ident_status"] = phases[-1][1] if phases else None
            m["ident_phases"] = [{"time": round(t, 3), "status": st} for t, st in phases]
        m.update(extra)
        return m, truth, est

    def plot(self, path, truth, est):
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(figsize=(8, 8), dpi=100)
        if self.world:
            try:
                with open(self.world) as f:
                    w = yaml.safe_load(f)
                img_path = os.path.join(os.path.dirname(os.path.abspath(self.world)), w["image"])
                img = plt.imread(img_path)
                if img.ndim == 3:
                    img = img[..., :3].mean(axis=2)
                img = img.astype(float)
                if img.max() > 1.0:
                    img = img / 255.0
                if int(w.get("negate", 0)):
                    img = 1.0 - img
                res, origin = float(w["resolution"]), w["origin"]
                h, wd = img.shape
                ax.imshow(img, cmap="gray", vmin=0, vmax=1, origin="upper",
                          extent=[origin[0], origin[0] + wd * res, origin[1], origin[1] + h * res])
            except Exception as e:  # noqa: BLE001 (a missing map must not lose the metrics)
                rospy.logwarn("metrics: could not draw the map of %s: %s", self.world, e)
        if truth.shape[0]:
            ax.plot(truth[:, 1], truth[:, 2], "-", color="tab:blue", lw=1.2, label="ground truth")
            start = self.start_xy(truth)
            ax.plot(truth[-1, 1], truth[-1, 2], "s", color="tab:red", ms=6, label="end (truth)")
            ax.plot(start[0], start[1], "o", color="tab:green", ms=12, mfc="none", mew=2, label="start", zorder=5)
        em = self.estimate_in_map(est)
        if em is not None:
            ax.plot(em[:, 1], em[:, 2], "-", color="tab:orange", lw=1.0, label="estimate")
            ax.plot(em[-1, 1], em[-1, 2], "x", color="tab:orange", ms=9, mew=2, label="end (estimate)")
        ax.set_aspect("equal")
        ax.set_xlabel("x [m] (map)")
        ax.set_ylabel("y [m] (map)")
        ax.set_title("%s, %s, state %s, seed %s" % (os.path.basename(self.world) or "no map", self.mode,
                                                   self.state_source, self.seed))
        ax.legend(loc="best", fontsize=8)
        if truth.shape[0] and not self.world:
            ax.margins(0.2)
        fig.tight_layout()
        fig.savefig(path)
        plt.close(fig)

    def finish(self, sim_time, wall_time):
        if self.finished:
            return
        self.finished = True
        for s in self.subs:
            s.unregister()
        m, truth, est = self.compute(sim_time, wall_time)
        os.makedirs(self.results_dir, exist_ok=True)
        path = os.path.join(self.results_dir, "metrics.json")
        with open(path + ".tmp", "w") as f:  # readers see the whole file or none
            json.dump(m, f, indent=2)
        os.replace(path + ".tmp", path)
        try:  # the ground-truth path for wall-following analysis (t, x, y, z, vx, vy; 5 Hz)
            if truth.shape[0]:
                keep = np.searchsorted(truth[:, 0], np.arange(truth[0, 0], truth[-1, 0], 0.2))
                np.savetxt(os.path.join(self.results_dir, "truth_path.csv"), truth[keep][:, :6], fmt="%.3f",
                           delimiter=",", header="t,x,y,z,vx,vy")
        except Exception as e:  # noqa: BLE001
            rospy.logerr("metrics: truth_path.csv failed: %s", e)
        try:
            self.plot(os.path.join(self.results_dir, "trajectory.png"), truth, est)
        except Exception as e:  # noqa: BLE001
            rospy.logerr("metrics: trajectory.png failed: %s", e)
        print("[metrics] ---- %s ----" % path, flush=True)
        for k, v in m.items():
            if k != "samples":
                print("[metrics] %-24s %s" % (k, v), flush=True)
        print("[metrics] samples %s" % m["samples"], flush=True)

    def sim_now(self):
        with self.lock:
            return self.latest_truth_t

    def run(self):
        # Sim time is read from the ground-truth stamps (50 Hz, on the 20 ms grid), not from
        # /clock: this node does not subscribe /clock at 1 kHz (sim.launch remaps it away), so a
        # busy CPU cannot make its clock lag or its end come late.
        while not rospy.is_shutdown() and self.sim_now() is None:
            time.sleep(0.01)
        if rospy.is_shutdown():
            return
        wall_start = time.time()
        if self.sim_now() > self.t_start + 1.0:
            rospy.logwarn("metrics: first ground truth at %.3f s is past the flight start %.3f s; the samples "
                          "before it are missing", self.sim_now(), self.t_start)
        next_progress = self.t_start + self.progress_period
        end = self.t_start + self.duration
        rospy.loginfo("metrics: flight from sim %.3f s for %.1f sim s; results in %s",
                      self.t_start, self.duration, self.results_dir)
        last_t, last_change = self.sim_now(), time.time()
        while not rospy.is_shutdown():
            now = self.sim_now()
            if now >= next_progress - 1e-9:
                self.progress(now)
                next_progress += self.progress_period
            if now >= end - 1e-9:
                break
            if self.mode == "identify":
                self.land_after_identification(now)
            if self.end_when_disarmed and self.flown_and_disarmed():
                rospy.loginfo("metrics: disarmed after the flight at sim %.3f s; ending it", now)
                break
            if now != last_t:
                last_t, last_change = now, time.time()
            elif time.time() - last_change > self.stall_timeout:
                rospy.logerr("metrics: no ground truth for %.0f s (wall) at sim %.3f s; ending the flight",
                             self.stall_timeout, now)
                break
            time.sleep(0.02)  # wall; polling, publishes nothing the flight uses
        # wall_time_s is measured from the first ground truth (the simulator's start, as it waits
        # for this node's publisher before stepping).
        self.finish(min(self.sim_now(), end) - self.t_start, time.time() - wall_start)
        rospy.signal_shutdown("flight of %.1f sim s done" % self.duration)


def main():
    rospy.init_node("metrics", disable_signals=False)
    Metrics().run()


if __name__ == "__main__":
    main()
