// Wall-following planner (paper V): artificial potential field on the laser scan
//   F = F_att - F_rep                                                   (eq. 15)
//   F_att = exp(-|T|^2 / 2 sigma1^2) T                                  (eq. 16)
//   F_rep = sum_{k=n1..n2} exp(-|W(k)|^2 / 2 sigma2^2) W(k) / (sigma2 K) (eq. 17)
// T: virtual target 2 m ahead at left-front (follow left) or right-front; W(k): beam k's hit
// point; K: number of valid beams used. The velocity reference is proportional to F (speed
// limited), smoothed and integrated into a position reference at constant height. Heading:
// the followed side's points are fitted with a line (PCL RANSAC, then least squares on the
// inliers) and the heading reference moves a% of the difference each scan.
//
// Frames: points and forces in the body frame FLU (x forward, y left); references in the
// state's world frame, ENU (REP-103), yaw counter-clockwise from +x. ROS-free; times in s.
//
// Beyond the paper (measured in the closed-loop harness test/planner/loop_harness.h and in the
// simulator; WallFollowParams::literal restores the law as written, which hit a wall within
// ~3 m in every shipped world): target bearing 12 deg; beam window n1..n2 = the followed side
// and the front (-45..135 deg, mirrored); reference speed 0.8 m/s; forward speed scaled down
// by the frontal clearance; a proximity guard on the speed toward the nearest point; corner
// logic (wall ahead -> turn along it, committed; side wall lost -> doorway bridged for
// gap_length, then a convex turn toward the side; a second side line kept consistent with the
// wall followed so far; lines shorter than min_wall_length are no wall; straight-on search
// until the first wall).
//
// Real floors (beyond the paper, each switchable and off with literal; docs/planner_floors.md):
//  - gap closing: an opening in the scan narrower than 2 body_radius + door_margin (a narrow
//    door, chair legs, mullions) is closed with virtual points: a wall for every rule below,
//    so clutter is followed along its free-space boundary (bug-style) and narrow doors are not
//    entered;
//  - clearance guarantee: the commanded velocity u is admissible if the straight path over
//    the stopping distance |u| reaction_time + |u|^2 / 2 max_decel keeps body_radius +
//    clearance_margin from every scan point (a velocity-obstacle check on the raw scan), and
//    near a point it does not approach it; else the admissible candidate closest to u (speeds
//    and directions around it, a dynamic window) is commanded. The reference's lead is checked
//    the same way;
//  - narrow passages: abeam free width below 2 standoff -> the lateral command centres;
//  - island orbits: a full turn toward the followed side within orbit_max_length of travel,
//    back near where it began -> leave: turn away from the side, fly escape_distance, search;
//  - stuck: net displacement under stuck_distance over stuck_window -> recover toward the most
//    open direction of the scan for escape_distance, then search;
//  - junction turns: with a wall ahead, an opening on the followed side (a free path toward the
//    side from a point ahead) is taken first (left-hand rule: the followed wall ends before the
//    wall ahead); in a passage the turn away from the side waits until the opening on the other
//    side is abeam (not 2 m early, into the corner);
//  - stall escape: blocked ahead and (nearly) stopped: the free direction nearest the heading.
// The state (following, corner, passage, escape, ...) and the reason of the last escape are in
// PlannerDebug::status / reason.
#pragma once

#include <Eigen/Dense>
#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

namespace uav_indoor_nav {
namespace planner {

enum class Side { kLeft, kRight };

/// A laser scan as the planner reads it; ranges is borrowed (not copied), NaN/inf allowed.
struct ScanView {
  const float* ranges = nullptr;
  std::size_t count = 0;
  double angle_min = 0.0;        // [rad], first beam, counter-clockwise from the laser's x
  double angle_max = 0.0;        // [rad], last beam
  double angle_increment = 0.0;  // [rad]
  double range_min = 0.0;        // [m]
  double range_max = 0.0;        // [m]
};

/// Pose of the laser in the body frame (TF base_link -> laser), planar.
struct LaserMount {
  double x = 0.0, y = 0.0, yaw = 0.0;  // [m], [m], [rad]
};

/// Why a scan was rejected (or kOk).
enum class ScanStatus { kOk, kEmpty, kBadGeometry, kNoValidBeams };
const char* toString(ScanStatus s);

/// Checks the scan's geometry: count > 0, finite angles, angle_increment consistent with the
/// beam count ((angle_max - angle_min) / increment + 1 = count, to 1 beam), finite limits.
ScanStatus checkScanGeometry(const ScanView& scan);

/// Valid beams (finite, within [range_min, range_max] and the angular window n1..n2) as points
/// in the body frame. points/bearings are reused between calls to avoid allocation.
struct ScanPoints {
  std::vector<Eigen::Vector2d> points;  // W(k) in the body frame [m]
  std::vector<double> bearings;         // beam bearing in the body frame [rad]
  std::size_t beams = 0;                // beams in the scan
  std::size_t nonfinite = 0;            // NaN ranges seen (inf = out of range is normal)
};
/// window_min/max: the beam window n1..n2 as bearings in the laser frame [rad].
ScanStatus extractPoints(const ScanView& scan, const LaserMount& mount, double window_min,
                         double window_max, ScanPoints& out);

struct PotentialFieldParams {
  double sigma1 = 2.0;           // attractive width sigma1 [m] (paper)
  double sigma2 = 1.0;           // repulsive width sigma2 [m] (paper)
  double target_distance = 2.0;  // |T| [m] (paper: 2 m ahead)
  double target_bearing = 12.0 * M_PI / 180.0;  // T off the heading toward the followed side [rad] (measured)
  double repulsive_gain = 1.0;   // multiplies eq. 17 (1 = paper)
};

struct Forces {
  Eigen::Vector2d target = Eigen::Vector2d::Zero();      // T, body [m]
  Eigen::Vector2d attractive = Eigen::Vector2d::Zero();  // F_att (eq. 16)
  Eigen::Vector2d repulsive = Eigen::Vector2d::Zero();   // F_rep (eq. 17)
  Eigen::Vector2d total = Eigen::Vector2d::Zero();       // F (eq. 15)
  std::size_t used = 0;                                  // K
};

/// Eq. 15-17 on the body-frame points; with no points F_rep = 0.
Forces potentialField(const std::vector<Eigen::Vector2d>& points, Side side,
                      const PotentialFieldParams& p);

struct LineFitParams {
  double distance_threshold = 0.05;  // RANSAC inlier distance [m]
  int max_iterations = 60;           // RANSAC bound (time)
  double probability = 0.99;         // RANSAC stop probability
  std::size_t min_points = 10;       // fewer points (or inliers) -> no line
  std::size_t max_points = 400;      // larger sets are decimated evenly before RANSAC
};

struct WallLine {
  bool valid = false;
  Eigen::Vector2d point = Eigen::Vector2d::Zero();      // a point on the line (inlier centroid)
  Eigen::Vector2d direction = Eigen::Vector2d::UnitX();  // unit, pointing along +x of the frame
  double distance = 0.0;                                // from the origin to the line [m]
  std::size_t inliers = 0;
  Eigen::Vector2d first = Eigen::Vector2d::Zero(), last = Eigen::Vector2d::Zero();  // extent
};

/// SAC_RANSAC with SACMODEL_LINE (deterministic seed), then total least squares on the inliers.
/// Not thread-safe per instance (it reuses its buffers).
class WallLineFit {
 public:
  explicit WallLineFit(const LineFitParams& p = {});
  void setParams(const LineFitParams& p) { p_ = p; }
  WallLine fit(const std::vector<Eigen::Vector2d>& points) const;

 private:
  LineFitParams p_;
};

/// Gap closing: appends to `points` virtual points (spacing `spacing` [m]) on the segment between
/// the two edges of every opening of the scan narrower than min_width [m] whose near edge is
/// within max_range [m]. points/ranges are the valid beams in beam order (body frame). Returns
/// the number of openings closed.
std::size_t closeNarrowGaps(const std::vector<Eigen::Vector2d>& beam_points, double min_width, double max_range,
                            double spacing, std::vector<Eigen::Vector2d>& points);

/// Length [m] of the longest run of the line's inliers (within threshold) without a gap wider
/// than max_gap: a chair and a distant wall point on one line are not a wall.
double longestRun(const WallLine& l, const std::vector<Eigen::Vector2d>& points, double threshold, double max_gap);

/// Clearance guarantee parameters (see the header comment).
struct ClearanceParams {
  double radius = 0.55;         // body_radius + clearance_margin [m]
  double reaction_time = 0.4;   // [s]
  double max_decel = 1.0;       // [m/s^2]
};
/// True if the stopping path of body velocity u comes too close to a point (inside radius, or,
/// already inside it, closer than the clearance one has less 0.03 m); *nearest (if given) is then
/// the nearest such point (body frame).
bool velocityThreat(const Eigen::Vector2d& u, const std::vector<Eigen::Vector2d>& points, const ClearanceParams& c,
                    Eigen::Vector2d* nearest);
/// True if body velocity u is admissible against the body-frame points (no threat).
bool velocityAdmissible(const Eigen::Vector2d& u, const std::vector<Eigen::Vector2d>& points,
                        const ClearanceParams& c);
/// The admissible velocity closest to u: u itself, else speeds 0.75, 0.5, 0.25 of |u| (and
/// max_speed 0.3) in directions up to +-165 deg around u, else 0 or the way out of contact.
Eigen::Vector2d admissibleVelocity(const Eigen::Vector2d& u, const std::vector<Eigen::Vector2d>& points,
                                   const ClearanceParams& c, double max_speed);

/// Junction probe (real floors): the openings on one side ahead. For forward distances d in
/// [0, max_ahead] (steps of `step`), the side is open at d if the straight path from the
/// vehicle to (d, 0) and the straight path from there of side_length toward the side (+90 deg
/// for sign +1 = left, -90 deg for -1 = right) keep `radius` from every point (body frame).
/// Returns the first open d and the end of that open stretch (first, end; -1, -1 if never open).
struct SideOpening {
  double first = -1.0, end = -1.0;  // [m] ahead
  bool found() const { return first >= 0.0; }
  /// Where to turn into it: the middle of the stretch, at most 0.5 m past its start.
  double turnAt() const { return std::min(0.5 * (first + end), first + 0.5); }
};
SideOpening sideOpening(const std::vector<Eigen::Vector2d>& points, double sign, double radius, double max_ahead,
                        double side_length, double step = 0.1);

/// Free direction (real floors, a local minimum of the field ahead): the body bearing closest
/// to `preferred` [rad] (steps of 5 deg, up to max_dev either way, the followed side first on a
/// tie) whose straight path of `length` keeps `radius` from every point; NaN if none.
double freeDirection(const std::vector<Eigen::Vector2d>& points, double preferred, double sign, double radius,
                     double length, double max_dev);

/// What the planner adds to the paper where the paper leaves it open (see DESIGN.md).
struct WallFollowParams {
  Side side = Side::kLeft;       // paper default: follow the left wall
  PotentialFieldParams field;
  LineFitParams line;
  double heading_rate = 5.0;     // a [% of the heading difference per scan] (paper)
  // Beam window n1..n2 as laser bearings [rad] for the left side (mirrored for the right):
  // the followed side and the front. With the full 270 deg the opposite wall both doubles K
  // and pushes back, so 0.5 m from a wall in a 3 m corridor eq. 15 pulled toward it (measured).
  double window_min = -45.0 * M_PI / 180.0;
  double window_max = 135.0 * M_PI / 180.0;
  double side_min = 10.0 * M_PI / 180.0;       // followed side's points for the line fit: bearings [rad]
  double side_max = 135.0 * M_PI / 180.0;       //   (mirrored for the right side)
  double fit_range = 4.0;        // side points farther than this are not fitted [m]
  double gain = 1.0;             // velocity reference per unit force [m/s]
  double max_speed = 0.8;        // |v_ref| limit [m/s] (measured: vehicle peaks ~1 m/s)
  double height = 1.5;           // constant flight height [m]
  double velocity_bandwidth = 3.0;  // critically damped velocity filter natural freq. [rad/s]
  double max_lead = 1.0;         // position reference kept within this of the vehicle [m]
  // Frontal clearance (beyond the paper): forward speed scaled from 1 at slow_distance to 0 at
  // stop_distance, measured in a corridor of half width body_radius + margin ahead. 0 = off.
  double slow_distance = 2.5;    // [m]
  double stop_distance = 0.9;    // [m]
  double body_radius = 0.43;     // [m] (86 cm tip to tip)
  double corridor_margin = 0.2;  // [m]
  // Proximity guard (beyond the paper): speed toward the nearest point limited from max_speed
  // at guard_distance to 0 at guard_stop (backing off closer). guard_distance 0 = off.
  double guard_distance = 1.5;   // [m] (measured)
  double guard_stop = 0.9;       // [m]
  // Corner handling (beyond the paper): a wall ahead closer than turn_distance becomes the
  // heading target (concave corner); a followed wall lost for more than gap_length of travel
  // turns the heading toward the side (convex corner) while shorter gaps (doorways) are
  // bridged by keeping the heading. Before the first wall is found it flies straight on (search).
  bool corner_handling = true;
  double turn_distance = 2.2;    // [m]
  double turn_hysteresis = 0.5;  // the corner turn ends beyond turn_distance + this [m]
  double lost_distance = 2.5;    // side wall farther than this (perpendicular) = lost [m]
  double min_wall_length = 1.0;  // shorter fitted lines (pillars, clutter) are no wall [m]
  double gap_length = 1.5;       // [m] of travel
  double lost_turn_rate = 0.6;   // heading turn toward the side when lost [rad/s]
  double lost_turn_max = 3.2;    // at most this much turning per loss [rad]
  // Real floors (each off with literal).
  bool gap_closing = true;
  double door_margin = 0.1;      // an opening is passable if wider than 2 body_radius + this [m]
  double gap_range = 4.0;        // openings with the near edge within this are considered [m]
  bool clearance_check = true;
  double clearance_margin = 0.05;  // [m] beyond body_radius (a 2 body_radius + door_margin door still passes)
  double reaction_time = 0.4;    // [s] reference -> motion latency in the stopping distance
  double max_decel = 1.0;        // [m/s^2] braking in the stopping distance
  bool passage_centring = true;
  double standoff = 1.2;         // [m] distance the law holds from the followed wall (measured)
  double centring_gain = 0.6;    // lateral speed per metre off-centre [1/s] (at most 0.3 m/s)
  bool orbit_escape = true;
  double orbit_max_length = 30.0;  // a full turn toward the side within this travel = island [m]
  double orbit_close = 2.0;      // ... back within this of where the turn began [m]
  double orbit_min_length = 4.0;   // ... of at least this travel (2 pi x 0.6 m) [m]
  double orbit_min_area = 1.0;     // ... enclosing at least this on the followed side [m^2]
  bool stuck_recovery = true;
  double stuck_window = 15.0;    // [s]
  double stuck_distance = 2.0;   // net displacement under this over stuck_window = stuck [m]
  double escape_distance = 3.0;  // travel of the leave / recovery manoeuvre [m]
  double escape_speed = 0.5;     // [m/s]
  bool junction_turns = true;    // turn at a junction where the opening is, followed side first
  double junction_side_length = 1.5;  // [m] of free path toward a side = an opening there
  bool stall_escape = true;      // blocked ahead and stalled: move along the free direction nearest the heading
  double blind_memory_s = 0.0;   // points seen within this long that are now in the laser's blind
                                 // sector (the rear 90 deg) stay in the clearance guarantee [s]; 0 = off
                                 // (harness A/B better, not flown on the twin yet: docs/planner_floors.md)
  double max_yaw_rate = 1.0;     // heading reference rate limit [rad/s] (0 = off; clutter made
                                 // the corner target jump and the vehicle spin)
  /// The literal law of the paper: target bearing 45 deg, all beams (n1..n2 = the full scan),
  /// no frontal slow-down, no proximity guard, no corner logic, none of the real-floor rules.
  bool literal = false;
  /// Copy with literal applied.
  WallFollowParams effective() const;
};

/// Vehicle state the planner reads, in the world frame (ENU).
struct PlannerState {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // [m]
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  // [m/s]
  double yaw = 0.0;                                    // [rad], CCW from +x
};

struct PlannerReference {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();      // [m]
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();      // [m/s]
  Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();  // [m/s^2]
  double yaw = 0.0;                                        // [rad]
  double yaw_rate = 0.0;                                   // [rad/s]
  bool hover = true;  // a hover (hold) reference
};

/// What the planner is doing (planner/status).
enum class PlannerStatus { kHover, kBadInput, kSearch, kFollow, kCorner, kGap, kWallLost, kPassage,
                           kLeaveIsland, kStuckRecovery };
const char* toString(PlannerStatus s);

/// Diagnostics of the last scan (markers, logs, tests).
struct PlannerDebug {
  PlannerStatus status_mode = PlannerStatus::kHover;
  /// The last escape's reason, e.g. "island orbit: turned 6.3 rad in 12.1 m" ("" before any).
  std::string reason;
  int island_orbits = 0;  // leaves since reset()
  int stuck_events = 0;   // recoveries since reset()
  std::size_t gaps_closed = 0;      // openings closed in this scan
  bool clearance_limited = false;   // the command was replaced by an admissible one
  double sidestep = 0.0;            // lateral sidestep round a short obstacle ahead [m/s]
  SideOpening side_opening, other_opening;  // junction probe (with a wall ahead), body frame
  bool stalled = false;             // the stall escape chose the command
  double escape_clearance = 0.0;    // [m] free way along a leave / recovery's heading (inf: open)
  std::size_t remembered = 0;       // points of the blind sector from the memory in the guarantee
  double free_direction = 0.0;      // ...along this body bearing [rad]
  double passage_width = 0.0;       // abeam free width [m] (+inf: open on a side)
  Eigen::Vector2d velocity_requested = Eigen::Vector2d::Zero();  // before the clearance check
  ScanStatus status = ScanStatus::kEmpty;
  Forces forces;
  WallLine side_line;   // body frame
  WallLine front_line;  // body frame (corner handling)
  double front_clearance = 0.0;  // [m], +inf if nothing ahead
  double nearest = 0.0;          // [m] nearest valid point (proximity guard)
  double heading_target = 0.0;   // [rad], world
  enum class Heading { kHold, kSideWall, kFrontWall, kWallLost, kGap } heading = Heading::kHold;
  Eigen::Vector2d velocity_body = Eigen::Vector2d::Zero();  // unfiltered command, body [m/s]
};

/// The planner: one reference per scan. Not thread-safe (one caller at a time).
class WallFollower {
 public:
  explicit WallFollower(const WallFollowParams& p = {});
  void setParams(const WallFollowParams& p);
  const WallFollowParams& params() const { return p_; }
  void setMount(const LaserMount& m) { mount_ = m; }

  /// Forgets the reference; the next call starts from the state (at the flight height).
  void reset();
  /// Wall following on one scan at time t [s] with the latest state. A bad scan (see
  /// ScanStatus) or a scan without valid beams gives a hover reference at the current
  /// reference position (velocity 0), never NaN.
  PlannerReference update(double t, const ScanView& scan, const PlannerState& state);
  /// Hover: hold `hold_position` (x, y; z = flight height) and hold_yaw.
  PlannerReference hover(double t, const Eigen::Vector2d& hold_position, double hold_yaw);

  const PlannerDebug& debug() const { return debug_; }

 private:
  PlannerReference holdCurrent(double t, const PlannerState& state);
  void trackProgress(double t, const PlannerState& st, double dt);
  double openDirection(const ScanView& scan) const;
  void initialise(double t, const PlannerState& state);
  /// Nearest point ahead along `bearing` (body frame) within half_width of that line [m].
  double frontClearance(const std::vector<Eigen::Vector2d>& pts, double half_width, double bearing = 0.0) const;

  WallFollowParams p_;  // effective
  LaserMount mount_;
  WallLineFit fit_;
  ScanPoints scan_points_;
  std::vector<Eigen::Vector2d> side_pts_, front_pts_, rest_pts_;
  PlannerDebug debug_;
  bool init_ = false;
  double t_last_ = 0.0;
  Eigen::Vector3d p_ref_ = Eigen::Vector3d::Zero();
  Eigen::Vector2d v_f_ = Eigen::Vector2d::Zero(), a_f_ = Eigen::Vector2d::Zero();  // filter
  double yaw_ref_ = 0.0;
  double lost_travel_ = 0.0;  // [m] travelled since the followed wall was lost
  double lost_turned_ = 0.0;  // [rad] turned toward the side since then
  bool acquired_ = false;     // a wall has been followed since the start (else: search)
  bool front_mode_ = false;       // turning at a concave corner...
  double front_target_ = 0.0;     // ...toward this world heading [rad]
  bool have_prev_line_ = false;   // the last scan followed a side wall...
  double prev_line_angle_ = 0.0;  // ...with this world direction [rad]
  std::vector<Eigen::Vector2d> all_pts_, win_pts_, near_pts_;  // full scan (+ virtual), window, near
  std::vector<double> win_bearings_;
  // Blind-sector memory: near points in the state's world frame and when they were seen.
  struct SeenPoint { double t; Eigen::Vector2d p; };
  std::vector<SeenPoint> seen_;
  double seen_last_ = -1e18;
  // Orbit / stuck detection: travel samples every 0.25 m (s, unwrapped heading, x, y) and
  // time samples every 0.5 s (t, x, y).
  struct TravelSample { double s, heading; Eigen::Vector2d p; };
  std::vector<TravelSample> travel_;
  std::vector<std::pair<double, Eigen::Vector2d>> timeline_;
  double travel_total_ = 0.0, heading_unwrapped_ = 0.0, last_heading_ = 0.0;
  double open_direction_ = 0.0;   // body bearing of the most open direction of the last scan
  bool junction_hold_ = false;    // holding the heading to reach a junction's opening
  double junction_left_ = -1.0;   // [m] of travel to the turn into the side opening (< 0: none)
  bool side_turn_ = false;        // turning toward the side into a junction's opening (to front_target_)
  bool escaping_ = false;         // leaving an island or recovering...
  double escape_heading_ = 0.0;   // ...toward this world heading...
  double escape_travel_ = 0.0;    // ...for this much more travel [m]
  PlannerStatus escape_kind_ = PlannerStatus::kLeaveIsland;
};

}  // namespace planner
}  // namespace uav_indoor_nav
