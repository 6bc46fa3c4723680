#include "uav_indoor_nav/planner/wall_follow.h"

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/sample_consensus/ransac.h>
#include <pcl/sample_consensus/sac_model_line.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "uav_indoor_nav/common/frames.h"

namespace uav_indoor_nav {
namespace planner {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
double sideSign(Side s) { return s == Side::kLeft ? 1.0 : -1.0; }
double clamp(double v, double lo, double hi) { return std::max(lo, std::min(hi, v)); }
bool finite2(const Eigen::Vector2d& v) { return std::isfinite(v.x()) && std::isfinite(v.y()); }
}  // namespace

const char* toString(ScanStatus s) {
  switch (s) {
    case ScanStatus::kOk: return "ok";
    case ScanStatus::kEmpty: return "empty scan (no beams)";
    case ScanStatus::kBadGeometry: return "bad scan geometry (angles, increment vs beam count, range limits)";
    case ScanStatus::kNoValidBeams: return "no valid beam (all NaN / out of range)";
  }
  return "?";
}

ScanStatus checkScanGeometry(const ScanView& scan) {
  if (scan.count == 0 || scan.ranges == nullptr) return ScanStatus::kEmpty;
  if (!std::isfinite(scan.angle_min) || !std::isfinite(scan.angle_max) ||
      !std::isfinite(scan.angle_increment) || scan.angle_increment == 0.0)
    return ScanStatus::kBadGeometry;
  if (std::isnan(scan.range_min) || std::isnan(scan.range_max) || !(scan.range_max > scan.range_min))
    return ScanStatus::kBadGeometry;
  const double beams = (scan.angle_max - scan.angle_min) / scan.angle_increment + 1.0;
  if (!(std::abs(beams - static_cast<double>(scan.count)) <= 1.0)) return ScanStatus::kBadGeometry;
  return ScanStatus::kOk;
}

ScanStatus extractPoints(const ScanView& scan, const LaserMount& mount, double window_min,
                         double window_max, ScanPoints& out) {
  out.points.clear();
  out.bearings.clear();
  out.beams = scan.count;
  out.nonfinite = 0;
  const ScanStatus geometry = checkScanGeometry(scan);
  if (geometry != ScanStatus::kOk) return geometry;
  const double c = std::cos(mount.yaw), s = std::sin(mount.yaw);
  for (std::size_t i = 0; i < scan.count; ++i) {
    const double r = scan.ranges[i];
    if (std::isnan(r)) {
      ++out.nonfinite;
      continue;
    }
    // Out-of-range beams (inf, below range_min, at or beyond range_max) are dropped (eq. 17).
    if (!(r >= scan.range_min && r < scan.range_max)) continue;
    const double a = scan.angle_min + static_cast<double>(i) * scan.angle_increment;
    if (a < window_min || a > window_max) continue;
    const double lx = r * std::cos(a), ly = r * std::sin(a);
    out.points.emplace_back(mount.x + c * lx - s * ly, mount.y + s * lx + c * ly);
    out.bearings.push_back(frames::wrapAngle(a + mount.yaw));
  }
  return out.points.empty() ? ScanStatus::kNoValidBeams : ScanStatus::kOk;
}

Forces potentialField(const std::vector<Eigen::Vector2d>& points, Side side,
                      const PotentialFieldParams& p) {
  Forces f;
  const double b = p.target_bearing;
  f.target = p.target_distance * Eigen::Vector2d(std::cos(b), sideSign(side) * std::sin(b));
  // eq. 16: F_att = exp(-|T|^2 / 2 sigma1^2) T
  f.attractive = std::exp(-f.target.squaredNorm() / (2.0 * p.sigma1 * p.sigma1)) * f.target;
  // eq. 17: F_rep = sum exp(-|W|^2 / 2 sigma2^2) W / (sigma2 K), K = valid beams used
  f.used = points.size();
  if (f.used > 0) {
    const double inv2s2 = 1.0 / (2.0 * p.sigma2 * p.sigma2);
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    for (const auto& w : points) sum += std::exp(-w.squaredNorm() * inv2s2) * w;
    f.repulsive = p.repulsive_gain * sum / (p.sigma2 * static_cast<double>(f.used));
  }
  f.total = f.attractive - f.repulsive;  // eq. 15
  return f;
}

WallLineFit::WallLineFit(const LineFitParams& p) : p_(p) {}

WallLine WallLineFit::fit(const std::vector<Eigen::Vector2d>& points) const {
  WallLine line;
  if (points.size() < std::max<std::size_t>(p_.min_points, 2)) return line;
  // Evenly decimated sample bounds RANSAC's cost.
  const std::size_t stride = p_.max_points > 0 ? (points.size() + p_.max_points - 1) / p_.max_points : 1;
  auto cloud = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  cloud->reserve(points.size() / stride + 1);
  for (std::size_t i = 0; i < points.size(); i += stride)
    cloud->push_back(pcl::PointXYZ(static_cast<float>(points[i].x()), static_cast<float>(points[i].y()), 0.f));
  // random = false: fixed seed, deterministic (CONTRACT.md).
  auto model = pcl::make_shared<pcl::SampleConsensusModelLine<pcl::PointXYZ>>(cloud, false);
  pcl::RandomSampleConsensus<pcl::PointXYZ> ransac(model, p_.distance_threshold);
  ransac.setMaxIterations(std::max(1, p_.max_iterations));
  ransac.setProbability(p_.probability);
  if (!ransac.computeModel()) return line;
  Eigen::VectorXf coeff;
  ransac.getModelCoefficients(coeff);
  if (coeff.size() < 6) return line;
  Eigen::Vector2d c0(coeff[0], coeff[1]), d0(coeff[3], coeff[4]);
  if (!(d0.norm() > 1e-9)) return line;
  d0.normalize();
  // Least squares (total) on every point within the threshold of the RANSAC line.
  const Eigen::Vector2d n0(-d0.y(), d0.x());
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  std::size_t m = 0;
  for (const auto& q : points)
    if (std::abs(n0.dot(q - c0)) <= p_.distance_threshold) {
      mean += q;
      ++m;
    }
  if (m < std::max<std::size_t>(p_.min_points, 2)) return line;
  mean /= static_cast<double>(m);
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  double smin = kInf, smax = -kInf;
  for (const auto& q : points)
    if (std::abs(n0.dot(q - c0)) <= p_.distance_threshold) {
      const Eigen::Vector2d e = q - mean;
      cov += e * e.transpose();
      const double s = d0.dot(e);
      smin = std::min(smin, s);
      smax = std::max(smax, s);
    }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(cov);
  Eigen::Vector2d d = es.eigenvectors().col(1);  // largest eigenvalue: the line direction
  if (!finite2(d) || !finite2(mean)) return line;
  if (d.dot(d0) < 0.0) d = -d;
  // Extent along the refined direction, from the RANSAC projection (same points).
  line.first = mean + smin * d;
  line.last = mean + smax * d;
  if (d.x() < 0.0 || (d.x() == 0.0 && d.y() < 0.0)) {
    d = -d;
    std::swap(line.first, line.last);
  }
  line.valid = true;
  line.point = mean;
  line.direction = d;
  line.distance = std::abs(mean.x() * d.y() - mean.y() * d.x());
  line.inliers = m;
  return line;
}

const char* toString(PlannerStatus s) {
  switch (s) {
    case PlannerStatus::kHover: return "hover";
    case PlannerStatus::kBadInput: return "bad_input";
    case PlannerStatus::kSearch: return "search";
    case PlannerStatus::kFollow: return "follow";
    case PlannerStatus::kCorner: return "corner";
    case PlannerStatus::kGap: return "gap";
    case PlannerStatus::kWallLost: return "wall_lost";
    case PlannerStatus::kPassage: return "passage";
    case PlannerStatus::kLeaveIsland: return "leave_island";
    case PlannerStatus::kStuckRecovery: return "stuck_recovery";
  }
  return "?";
}

std::size_t closeNarrowGaps(const std::vector<Eigen::Vector2d>& beam_points, double min_width, double max_range,
                            double spacing, std::vector<Eigen::Vector2d>& points) {
  const std::size_t n = beam_points.size();
  const double w2 = min_width * min_width, step = 0.15;  // [m] a jump between neighbours opens
  std::size_t closed = 0;
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const Eigen::Vector2d& a = beam_points[i];
    const double ra = a.norm();
    if (ra > max_range || (beam_points[i + 1] - a).squaredNorm() < step * step) continue;
    // An opening begins after beam i: the first later beam k within min_width of a, with every
    // beam between behind both edges, is its other edge (up to 90 deg on).
    double between = kInf;
    for (std::size_t k = i + 1; k < n; ++k) {
      const Eigen::Vector2d& b = beam_points[k];
      const double rb = b.norm();
      if (a.dot(b) <= 0.0) break;
      if ((b - a).squaredNorm() < w2 && between > std::min(ra, rb) + 0.05) {
        // Not an opening the vehicle is in (its centre within 0.15 m of the segment).
        const Eigen::Vector2d e = b - a;
        const double len = e.norm();
        const double u = clamp(-a.dot(e) / std::max(1e-12, e.squaredNorm()), 0.0, 1.0);
        if ((a + u * e).norm() < 0.15) break;
        const int m = std::max(1, static_cast<int>(std::ceil(len / spacing)));
        for (int j = 1; j < m; ++j) points.push_back(a + (static_cast<double>(j) / m) * e);
        ++closed;
        i = k - 1;
        break;
      }
      between = std::min(between, rb);
    }
  }
  return closed;
}

double longestRun(const WallLine& l, const std::vector<Eigen::Vector2d>& points, double threshold, double max_gap) {
  if (!l.valid) return 0.0;
  const Eigen::Vector2d n(-l.direction.y(), l.direction.x());
  std::vector<double> s;
  s.reserve(points.size());
  for (const auto& q : points)
    if (std::abs(n.dot(q - l.point)) <= threshold) s.push_back(l.direction.dot(q - l.point));
  if (s.empty()) return 0.0;
  std::sort(s.begin(), s.end());
  double best = 0.0, start = s[0];
  for (std::size_t i = 1; i < s.size(); ++i) {
    if (s[i] - s[i - 1] > max_gap) start = s[i];
    best = std::max(best, s[i] - start);
  }
  return best;
}

namespace {
// The radius kept by a path: r, or, already inside r of a point (clearance c0 < r), c0 - 0.03 m
// (moving along a wall at the clearance one has is allowed; getting closer to anything is not).
double keptRadius(const std::vector<Eigen::Vector2d>& points, double r) {
  double c02 = r * r;
  for (const auto& q : points) c02 = std::min(c02, q.squaredNorm());
  return c02 < r * r ? std::max(0.0, std::sqrt(c02) - 0.03) : r;
}

// The nearest point that comes inside `keep` (keptRadius of the points, computed once by the
// caller for all its paths) of the straight path from 0 along unit dir over length L (the
// path's threat); false if there is none (the path is clear).
bool pathThreat(const Eigen::Vector2d& dir, double L, const std::vector<Eigen::Vector2d>& points, double keep,
                Eigen::Vector2d* nearest) {
  const double keep2 = keep * keep;
  bool blocked = false;
  double best = kInf;
  for (const auto& q : points) {
    const double along = q.dot(dir);
    if (along <= 0.0) continue;  // behind: the path moves away
    const double t = std::min(along, L);
    if ((q - t * dir).squaredNorm() >= keep2) continue;
    if (!nearest) return true;
    blocked = true;
    if (q.squaredNorm() < best) best = q.squaredNorm(), *nearest = q;
  }
  return blocked;
}

// The threat of velocity u's stopping path (|u| reaction_time + |u|^2 / 2 max_decel), `keep` as above.
bool stoppingThreat(const Eigen::Vector2d& u, const std::vector<Eigen::Vector2d>& points, const ClearanceParams& c,
                    double keep, Eigen::Vector2d* nearest) {
  const double v = u.norm();
  if (!(v > 1e-6)) return false;
  const double L = v * c.reaction_time + v * v / (2.0 * std::max(1e-3, c.max_decel));
  return pathThreat(u / v, L, points, keep, nearest);
}
}  // namespace

namespace {
// True if every point keeps r from the segment a-b.
bool segmentClear(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const std::vector<Eigen::Vector2d>& points,
                  double r) {
  const Eigen::Vector2d e = b - a;
  const double l2 = std::max(1e-12, e.squaredNorm()), r2 = r * r;
  for (const auto& q : points) {
    const double u = clamp((q - a).dot(e) / l2, 0.0, 1.0);
    if ((q - a - u * e).squaredNorm() < r2) return false;
  }
  return true;
}
}  // namespace

SideOpening sideOpening(const std::vector<Eigen::Vector2d>& points, double sign, double radius, double max_ahead,
                        double side_length, double step) {
  SideOpening o;
  if (!(max_ahead >= 0.0) || !(step > 0.0) || !(radius > 0.0)) return o;
  // Free run straight ahead (radius kept), and the points that can block a side path.
  double ahead = max_ahead;
  std::vector<Eigen::Vector2d> cand;
  for (const auto& q : points) {
    if (q.x() > 0.0 && std::abs(q.y()) < radius) ahead = std::min(ahead, q.x() - std::sqrt(radius * radius - q.y() * q.y()));
    const double lat = sign * q.y();
    if (q.x() > -radius && q.x() < max_ahead + radius && lat > -radius && lat < side_length + radius) cand.push_back(q);
  }
  for (double d = 0.0; d <= ahead + 1e-9; d += step) {
    const Eigen::Vector2d a(d, 0.0), b(d, sign * side_length);
    const bool open = segmentClear(a, b, cand, radius);
    if (open && !o.found()) o.first = d;
    if (open) o.end = d;
    if (!open && o.found()) break;
  }
  return o;
}

double freeDirection(const std::vector<Eigen::Vector2d>& points, double preferred, double sign, double radius,
                     double length, double max_dev) {
  const double step = 5.0 * M_PI / 180.0, keep = keptRadius(points, radius);
  for (int k = 0; k * step <= max_dev + 1e-9; ++k)
    for (double sg : {sign, -sign}) {
      if (k == 0 && sg != sign) continue;
      const double a = frames::wrapAngle(preferred + sg * k * step);
      if (!pathThreat(Eigen::Vector2d(std::cos(a), std::sin(a)), length, points, keep, nullptr)) return a;
    }
  return std::numeric_limits<double>::quiet_NaN();
}

bool velocityThreat(const Eigen::Vector2d& u, const std::vector<Eigen::Vector2d>& points, const ClearanceParams& c,
                    Eigen::Vector2d* nearest) {
  return stoppingThreat(u, points, c, keptRadius(points, c.radius), nearest);
}

bool velocityAdmissible(const Eigen::Vector2d& u, const std::vector<Eigen::Vector2d>& points,
                        const ClearanceParams& c) {
  return !velocityThreat(u, points, c, nullptr);
}

Eigen::Vector2d admissibleVelocity(const Eigen::Vector2d& u, const std::vector<Eigen::Vector2d>& points,
                                   const ClearanceParams& c, double max_speed) {
  const double keep = keptRadius(points, c.radius);
  auto admissible = [&](const Eigen::Vector2d& cand) { return !stoppingThreat(cand, points, c, keep, nullptr); };
  if (admissible(u)) return u;
  const double v = u.norm();
  const double th = std::atan2(u.y(), u.x());
  Eigen::Vector2d best = Eigen::Vector2d::Zero();
  double best_cost = u.squaredNorm();
  auto consider = [&](const Eigen::Vector2d& cand) {
    const double cost = (cand - u).squaredNorm();
    if (cost < best_cost && admissible(cand)) best = cand, best_cost = cost;
  };
  const double speeds[] = {v, 0.75 * v, 0.5 * v, 0.25 * v, std::min(0.3, max_speed)};
  for (double sp : speeds)
    for (int k = -11; k <= 11; ++k) {
      const double a = th + k * 15.0 * M_PI / 180.0;
      consider(sp * Eigen::Vector2d(std::cos(a), std::sin(a)));
    }
  // Inside the radius of a point: the way out, away from the nearest one.
  double nearest = kInf;
  Eigen::Vector2d qn = Eigen::Vector2d::Zero();
  for (const auto& q : points)
    if (q.squaredNorm() < nearest) nearest = q.squaredNorm(), qn = q;
  if (nearest < c.radius * c.radius && nearest > 1e-12) {
    const Eigen::Vector2d out = -qn / std::sqrt(nearest) * std::min(0.3, max_speed);
    if (best.squaredNorm() < 1e-12 && admissible(out)) best = out;
  }
  return best;
}

WallFollowParams WallFollowParams::effective() const {
  WallFollowParams e = *this;
  if (literal) {
    e.field.target_bearing = M_PI / 4.0;  // "left-front"
    e.window_min = -M_PI;
    e.window_max = M_PI;
    e.slow_distance = 0.0;
    e.guard_distance = 0.0;
    e.corner_handling = false;
    e.gap_closing = false;
    e.clearance_check = false;
    e.passage_centring = false;
    e.orbit_escape = false;
    e.stuck_recovery = false;
    e.junction_turns = false;
    e.stall_escape = false;
    e.blind_memory_s = 0.0;
    e.max_yaw_rate = 0.0;
  }
  return e;
}

WallFollower::WallFollower(const WallFollowParams& p) { setParams(p); }

void WallFollower::setParams(const WallFollowParams& p) {
  p_ = p.effective();
  fit_.setParams(p_.line);
}

void WallFollower::reset() { init_ = false; }

void WallFollower::initialise(double t, const PlannerState& state) {
  init_ = true;
  t_last_ = t;
  p_ref_ = Eigen::Vector3d(state.position.x(), state.position.y(), p_.height);
  v_f_.setZero();
  a_f_.setZero();
  yaw_ref_ = frames::wrapAngle(state.yaw);
  lost_travel_ = lost_turned_ = 0.0;
  acquired_ = false;
  have_prev_line_ = false;
  front_mode_ = false;
  escaping_ = false;
  side_turn_ = junction_hold_ = false;
  junction_left_ = -1.0;
  travel_.clear();
  timeline_.clear();
  seen_.clear();
  seen_last_ = -1e18;
  travel_total_ = heading_unwrapped_ = last_heading_ = 0.0;
  debug_.island_orbits = debug_.stuck_events = 0;
  debug_.reason.clear();
}

PlannerReference WallFollower::holdCurrent(double t, const PlannerState& state) {
  if (!init_) initialise(t, state);
  t_last_ = t;
  v_f_.setZero();
  a_f_.setZero();
  debug_.forces = Forces{};
  debug_.velocity_body.setZero();
  debug_.heading = PlannerDebug::Heading::kHold;
  debug_.status_mode = PlannerStatus::kBadInput;
  debug_.side_line = WallLine{};
  debug_.front_line = WallLine{};
  PlannerReference r;
  r.position = p_ref_;
  r.yaw = yaw_ref_;
  r.hover = true;
  return r;
}

PlannerReference WallFollower::hover(double t, const Eigen::Vector2d& hold_position, double hold_yaw) {
  init_ = true;
  t_last_ = t;
  p_ref_ = Eigen::Vector3d(hold_position.x(), hold_position.y(), p_.height);
  v_f_.setZero();
  a_f_.setZero();
  yaw_ref_ = frames::wrapAngle(hold_yaw);
  debug_.status_mode = PlannerStatus::kHover;
  timeline_.clear();  // hovering is not being stuck
  travel_.clear();
  PlannerReference r;
  r.position = p_ref_;
  r.yaw = yaw_ref_;
  r.hover = true;
  return r;
}

double WallFollower::frontClearance(const std::vector<Eigen::Vector2d>& pts, double half, double bearing) const {
  const double cb = std::cos(bearing), sb = std::sin(bearing);
  double c = kInf;
  for (const auto& q : pts) {
    const double x = cb * q.x() + sb * q.y(), y = -sb * q.x() + cb * q.y();
    if (x > 0.0 && std::abs(y) < half) c = std::min(c, x);
  }
  return c;
}

PlannerReference WallFollower::update(double t, const ScanView& scan, const PlannerState& state) {
  const bool state_ok = finite2(state.position.head<2>()) && std::isfinite(state.yaw);
  PlannerState st = state;
  if (!state_ok) {  // never propagate NaN: hold the last reference
    st.position = init_ ? p_ref_ : Eigen::Vector3d::Zero();
    st.velocity.setZero();
    st.yaw = init_ ? yaw_ref_ : 0.0;
  }
  // Every valid beam (the clearance guarantee and gap closing see the whole scan).
  debug_.status = extractPoints(scan, mount_, -M_PI, M_PI, scan_points_);
  if (debug_.status != ScanStatus::kOk || !state_ok) return holdCurrent(t, st);
  all_pts_ = scan_points_.points;
  debug_.gaps_closed = 0;
  if (p_.gap_closing)
    debug_.gaps_closed = closeNarrowGaps(scan_points_.points, 2.0 * p_.body_radius + p_.door_margin, p_.gap_range,
                                         0.05, all_pts_);
  // Beam window n1..n2 (body bearings), given for the left side and mirrored for the right.
  const bool left = p_.side == Side::kLeft;
  const double wmin = left ? p_.window_min : -p_.window_max, wmax = left ? p_.window_max : -p_.window_min;
  win_pts_.clear();
  win_bearings_.clear();
  const std::size_t real = scan_points_.points.size();
  for (std::size_t i = 0; i < all_pts_.size(); ++i) {
    const double b = i < real ? scan_points_.bearings[i] : std::atan2(all_pts_[i].y(), all_pts_[i].x());
    if (b < wmin || b > wmax) continue;
    win_pts_.push_back(all_pts_[i]);
    win_bearings_.push_back(b);
  }
  if (win_pts_.empty()) {
    debug_.status = ScanStatus::kNoValidBeams;
    return holdCurrent(t, st);
  }
  if (!init_) initialise(t, st);
  const double dt = clamp(t - t_last_, 0.0, 0.2);
  t_last_ = t;
  const double s = sideSign(p_.side);
  const auto& pts = win_pts_;

  // Velocity command from eq. 15, in the body frame.
  debug_.forces = potentialField(pts, p_.side, p_.field);
  Eigen::Vector2d v = p_.gain * debug_.forces.total;
  // Free width abeam (|x| <= 0.5 m, every point, virtual ones included).
  double dl = kInf, dr = kInf;
  for (const auto& q : all_pts_)
    if (std::abs(q.x()) <= 0.5) {
      if (q.y() > 0.0) dl = std::min(dl, q.y());
      else dr = std::min(dr, -q.y());
    }
  debug_.passage_width = dl + dr;
  const bool passage = p_.passage_centring && debug_.passage_width < 2.0 * p_.standoff;
  // In a passage the frontal corridor is narrowed to clear the side walls (a wall abeam is not
  // a wall ahead).
  double front_half = p_.body_radius + p_.corridor_margin;
  if (passage) front_half = clamp(std::min(dl, dr) - 0.05, 0.7 * p_.body_radius, front_half);
  debug_.front_clearance = frontClearance(pts, front_half);
  double front_factor = 1.0;
  if (p_.slow_distance > p_.stop_distance && v.x() > 0.0) {
    // Frontal clearance: full speed beyond slow_distance, 0 at stop_distance, backing off closer.
    // (With the stall escape no blind backing off: backing and surging made a limit cycle
    // into what is behind; the guard still pushes away from the nearest point.)
    front_factor = clamp((debug_.front_clearance - p_.stop_distance) / (p_.slow_distance - p_.stop_distance),
                         p_.stall_escape ? 0.0 : -0.5, 1.0);
    v.x() *= front_factor;
  }
  // Real floors: something ahead that is not a wall being turned along (a chair, a pillar, a
  // desk end): sidestep past the edge of it on the side with more room, so the slow-down does not end in the field's
  // local minimum in front of it.
  debug_.sidestep = 0.0;
  if (p_.gap_closing && !front_mode_ && debug_.front_clearance < p_.slow_distance && !passage) {
    double ymin = kInf, ymax = -kInf;
    for (const auto& q : pts)
      if (q.x() > 0.0 && q.x() < debug_.front_clearance + 0.6 && std::abs(q.y()) < front_half)
        ymin = std::min(ymin, q.y()), ymax = std::max(ymax, q.y());
    if (ymax >= ymin && ymax - ymin < 1.5 * front_half) {  // not filling the way: not a wall
      const double left_shift = ymax + front_half, right_shift = front_half - ymin;
      // The side with more room left after the shift (free width abeam minus the shift).
      const bool go_left = dl - left_shift > dr - right_shift;
      debug_.sidestep = go_left ? std::min(0.4, left_shift) : -std::min(0.4, right_shift);
      v.y() = debug_.sidestep;
    }
  }
  // Narrow passage: the free width abeam (|x| <= 0.5 m, every point) below twice the stand-off
  // -> the lateral command centres; the forward one keeps at least 0.35 m/s (frontal factor on).
  if (passage) {
    v.y() = clamp(p_.centring_gain * 0.5 * (dl - dr), -0.3, 0.3);
    v.x() = std::max(v.x(), 0.35 * clamp(front_factor, 0.0, 1.0));
  }
  // Proximity guard (beyond the paper; eq. 17 with 1/K hardly sees a pillar): the speed toward
  // the nearest point is limited, from max_speed at guard_distance to 0 at guard_stop, and
  // reversed closer.
  debug_.nearest = kInf;
  // (In a passage the centring holds the sides; the clearance guarantee stays on.)
  if (p_.guard_distance > p_.guard_stop && !passage) {
    std::size_t k_near = 0;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const double d = pts[i].squaredNorm();
      if (d < debug_.nearest) debug_.nearest = d, k_near = i;
    }
    debug_.nearest = std::sqrt(debug_.nearest);
    if (debug_.nearest < p_.guard_distance && debug_.nearest > 1e-6) {
      const Eigen::Vector2d n = pts[k_near] / debug_.nearest;
      const double allowed =
          p_.max_speed * clamp((debug_.nearest - p_.guard_stop) / (p_.guard_distance - p_.guard_stop), -0.5, 1.0);
      const double toward = v.dot(n);
      if (toward > allowed) v -= (toward - allowed) * n;
    }
  }
  // Speed limit; the lateral component keeps priority over the forward one.
  v.y() = clamp(v.y(), -p_.max_speed, p_.max_speed);
  const double vx_max = std::sqrt(std::max(0.0, p_.max_speed * p_.max_speed - v.y() * v.y()));
  v.x() = clamp(v.x(), -vx_max, vx_max);

  // Heading: the followed side's points, a line fit, a% of the difference per scan.
  side_pts_.clear();
  front_pts_.clear();
  const double front_cone = 0.6;  // [rad] points considered for the wall ahead
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const double b = s * win_bearings_[i];
    const double r = pts[i].norm();
    if (b >= p_.side_min && b <= p_.side_max && r <= p_.fit_range) side_pts_.push_back(pts[i]);
    if (std::abs(win_bearings_[i]) <= front_cone && r <= p_.turn_distance + 1.0) front_pts_.push_back(pts[i]);
  }
  debug_.side_line = fit_.fit(side_pts_);
  // A followed wall: a line of at least min_wall_length (pillars and clutter are not walls).
  auto isWall = [&](const WallLine& l) {
    return l.valid && l.distance < p_.lost_distance && (l.last - l.first).norm() >= p_.min_wall_length;
  };
  if (p_.corner_handling && debug_.side_line.valid && have_prev_line_) {
    // Two walls on the side (a convex corner): a second line on the first one's outliers, and
    // the one closer in direction to the wall followed so far is kept (no chatter between them).
    rest_pts_.clear();
    const Eigen::Vector2d n(-debug_.side_line.direction.y(), debug_.side_line.direction.x());
    for (const auto& q : side_pts_)
      if (std::abs(n.dot(q - debug_.side_line.point)) > 2.0 * p_.line.distance_threshold) rest_pts_.push_back(q);
    const WallLine second = fit_.fit(rest_pts_);
    auto diff = [&](const WallLine& l) {  // undirected line angle vs the previous one [rad]
      const double a = st.yaw + std::atan2(l.direction.y(), l.direction.x());
      return std::abs(0.5 * frames::wrapAngle(2.0 * (a - prev_line_angle_)));
    };
    if (isWall(second) && (!isWall(debug_.side_line) || diff(second) < diff(debug_.side_line)))
      debug_.side_line = second;
  }
  debug_.front_line = WallLine{};
  double target = yaw_ref_;
  using H = PlannerDebug::Heading;
  debug_.heading = H::kHold;
  const bool side_ok = debug_.side_line.valid && (!p_.corner_handling || isWall(debug_.side_line));
  have_prev_line_ = false;
  // Concave corner: the wall ahead becomes the heading target, turning away from the side. The
  // turn, once begun, is finished (to within turn_done) unless the way ahead stays clear beyond
  // turn_distance + turn_hysteresis: no chatter between this and the side wall.
  const double turn_done = 5.0 * M_PI / 180.0;
  bool front_wall = false;
  if (p_.corner_handling && debug_.front_clearance < p_.turn_distance && !escaping_) {
    debug_.front_line = fit_.fit(front_pts_);
    if (p_.gap_closing && debug_.front_line.valid && std::abs(debug_.front_line.direction.y()) < 0.5) {
      // Real floors: a line within 30 deg of the heading is a side wall seen ahead, not a wall
      // across the way: the wall ahead is fitted on the rest (if any).
      rest_pts_.clear();
      const Eigen::Vector2d n(-debug_.front_line.direction.y(), debug_.front_line.direction.x());
      for (const auto& q : front_pts_)
        if (std::abs(n.dot(q - debug_.front_line.point)) > 2.0 * p_.line.distance_threshold) rest_pts_.push_back(q);
      debug_.front_line = fit_.fit(rest_pts_);
      if (debug_.front_line.valid && std::abs(debug_.front_line.direction.y()) < 0.5) debug_.front_line = WallLine{};
    }
    // Real floors: an obstacle ahead shorter than min_wall_length (a chair, a pillar) is no
    // corner: the field, the guard and the clearance guarantee take the vehicle round it.
    front_wall = !p_.gap_closing ||
                 longestRun(debug_.front_line, front_pts_, p_.line.distance_threshold, 0.3) >= p_.min_wall_length;
  }
  // Junction turns (real floors): with a wall ahead, an opening on the followed side comes
  // first (left-hand rule: the followed wall ends before the wall ahead): hold on to the middle
  // of it, then turn toward the side. In a passage, the turn away from the side waits until
  // the opening on the other side is abeam (turning 2 m early ends in the corner).
  debug_.side_opening = debug_.other_opening = SideOpening{};
  junction_hold_ = false;
  const double junction_left = junction_left_;
  junction_left_ = -1.0;
  const double probe_radius = p_.body_radius + p_.clearance_margin;
  if (side_turn_) {
    front_wall = false;
    if (std::abs(frames::wrapAngle(front_target_ - yaw_ref_)) < turn_done || escaping_) side_turn_ = false;
  } else if (p_.junction_turns && front_wall && !front_mode_ && side_ok && acquired_) {
    // Following a wall that ends (not the search meeting its first wall, seen across the way on
    // the side's front: that one is a corner, turned away from the side).
    const double ahead = std::max(0.0, debug_.front_clearance - probe_radius);
    // An opening goes beyond the followed wall: 1 m past its line, at least junction_side_length.
    const double side_len = std::max(p_.junction_side_length,
                                     debug_.side_line.valid ? debug_.side_line.distance + 1.0 : 0.0);
    debug_.side_opening = sideOpening(all_pts_, s, probe_radius, ahead, side_len);
    if (debug_.side_opening.found()) {
      front_wall = false;
      // Where to turn is fixed in travel when the opening is first found: once the vehicle is in
      // it, the probe's start is abeam (first = 0) and the middle moves on with the vehicle
      // (it turned at the far end, next to the wall ahead).
      junction_left_ = junction_left < 0.0 ? debug_.side_opening.turnAt()
                                            : junction_left - st.velocity.head<2>().norm() * dt;
      if (std::min(debug_.side_opening.turnAt(), junction_left_) <= 0.15) {
        side_turn_ = true;
        front_target_ = st.yaw + s * 0.5 * M_PI;
      } else {
        junction_hold_ = true;
      }
    } else if (passage) {
      debug_.other_opening = sideOpening(all_pts_, -s, probe_radius, ahead, p_.junction_side_length);
      if (debug_.other_opening.found() && debug_.other_opening.turnAt() > 0.15) {
        front_wall = false;
        junction_hold_ = true;
      }
    }
  }
  if (front_wall) {
    Eigen::Vector2d d = debug_.front_line.valid ? debug_.front_line.direction : Eigen::Vector2d(0.0, 1.0);
    if (s * d.y() > 0.0) d = -d;
    front_target_ = st.yaw + std::atan2(d.y(), d.x());
    front_mode_ = true;
  } else if (front_mode_ && debug_.front_clearance >= p_.turn_distance + p_.turn_hysteresis &&
             std::abs(frames::wrapAngle(front_target_ - yaw_ref_)) < turn_done) {
    front_mode_ = false;
  }
  if (!p_.corner_handling || escaping_) front_mode_ = side_turn_ = false;
  if (escaping_) {
    // Leaving an island / recovering: fly the escape heading; the followed wall is ignored.
    target = escape_heading_;
    const double err = frames::wrapAngle(escape_heading_ - st.yaw);
    const double fwd = p_.escape_speed * std::max(0.0, std::cos(err));
    v = fwd * Eigen::Vector2d(std::cos(err), std::sin(err));
    escape_travel_ -= st.velocity.head<2>().norm() * dt;
    // Blocked along the escape's own way (every beam), not the heading's: stuck facing what
    // stopped it, the recovery ended on its first step and the vehicle stayed in the trap.
    debug_.escape_clearance = frontClearance(all_pts_, front_half, err);
    if (escape_travel_ <= 0.0 || debug_.escape_clearance < p_.stop_distance + 0.3) {
      escaping_ = false;
      acquired_ = false;  // search: straight on until a wall ahead or on the side
      have_prev_line_ = false;
      lost_travel_ = lost_turned_ = 0.0;
    }
  } else if (junction_hold_) {
    target = yaw_ref_;  // straight on to the opening (the wall beyond it is no side wall)
    debug_.heading = H::kGap;
  } else if (side_turn_) {
    target = front_target_;
    debug_.heading = H::kFrontWall;
    lost_travel_ = lost_turned_ = 0.0;
  } else if (front_mode_) {
    target = front_target_;
    debug_.heading = H::kFrontWall;
    lost_travel_ = lost_turned_ = 0.0;
  } else if (side_ok) {
    const Eigen::Vector2d& d = debug_.side_line.direction;  // d.x >= 0: along the heading
    target = st.yaw + std::atan2(d.y(), d.x());
    have_prev_line_ = true;
    prev_line_angle_ = target;
    debug_.heading = H::kSideWall;
    lost_travel_ = lost_turned_ = 0.0;
    // A wall is followed (acquired). On real floors (gap_closing) only one along the way (within
    // 30 deg) with a run of min_wall_length without a gap the gap closing would leave open
    // (2 body_radius + door_margin): a line fitted through a row of pillars is not one.
    const double wall_gap = 2.0 * p_.body_radius + p_.door_margin;
    if (!p_.gap_closing || (std::abs(d.y()) < 0.5 && longestRun(debug_.side_line, side_pts_,
                                                                p_.line.distance_threshold, wall_gap) >= p_.min_wall_length))
      acquired_ = true;
  } else if (p_.corner_handling) {
    lost_travel_ += st.velocity.head<2>().norm() * dt;
    // Before any wall was followed (search from the start): straight on until a wall ahead.
    if (acquired_ && lost_travel_ > p_.gap_length && lost_turned_ < p_.lost_turn_max) {
      // Convex corner: turn toward the side at lost_turn_rate (through the a% law), at most
      // lost_turn_max in all; then straight on until a wall shows up ahead or on the side.
      target = yaw_ref_ + s * p_.lost_turn_rate * dt / std::max(1e-3, 0.01 * p_.heading_rate);
      lost_turned_ += p_.lost_turn_rate * dt;
      debug_.heading = H::kWallLost;
    } else {
      debug_.heading = H::kGap;  // doorway: keep the heading
    }
  }
  if (junction_hold_) v.x() = std::max(v.x(), std::min(0.3, p_.max_speed));  // on to the opening (path probed)
  debug_.heading_target = frames::wrapAngle(target);
  double dyaw = 0.01 * p_.heading_rate * frames::wrapAngle(target - yaw_ref_);
  if (p_.max_yaw_rate > 0.0 && dt > 0.0) dyaw = clamp(dyaw, -p_.max_yaw_rate * dt, p_.max_yaw_rate * dt);
  yaw_ref_ = frames::wrapAngle(yaw_ref_ + dyaw);

  // Clearance guarantee on every point (virtual ones included) within reach.
  ClearanceParams cp;
  cp.radius = p_.body_radius + p_.clearance_margin;
  cp.reaction_time = p_.reaction_time;
  cp.max_decel = p_.max_decel;
  const double reach = std::max(p_.max_speed * cp.reaction_time + p_.max_speed * p_.max_speed / (2.0 * cp.max_decel),
                                 1.2) + cp.radius + 0.1;
  near_pts_.clear();
  for (const auto& q : all_pts_)
    if (q.squaredNorm() < reach * reach) near_pts_.push_back(q);
  // Body <-> world (the state's frame) by the state's yaw.
  const double cy = std::cos(st.yaw), sy = std::sin(st.yaw);
  auto toWorld = [&](const Eigen::Vector2d& b) { return Eigen::Vector2d(cy * b.x() - sy * b.y(), sy * b.x() + cy * b.y()); };
  auto toBody = [&](const Eigen::Vector2d& w) { return Eigen::Vector2d(cy * w.x() + sy * w.y(), -sy * w.x() + cy * w.y()); };
  // Blind-sector memory (real floors): what was seen within blind_memory_s and now lies behind
  // the scan's angular range (the rear 90 deg of a 270 deg laser) stays in the guarantee, so a
  // backing or sideways command is not checked against nothing. World frame of the state: its
  // drift over two seconds is millimetres.
  debug_.remembered = 0;
  if (p_.blind_memory_s > 0.0) {
    const Eigen::Vector2d pos = st.position.head<2>();
    std::size_t recent = 0;
    for (const auto& seen : seen_)
      if (t - seen.t <= p_.blind_memory_s && t >= seen.t) seen_[recent++] = seen;
    seen_.resize(recent);
    const Eigen::Vector2d lo(mount_.x, mount_.y);
    for (const auto& seen : seen_) {
      const Eigen::Vector2d q = toBody(seen.p - pos);
      if (q.squaredNorm() >= reach * reach) continue;
      const Eigen::Vector2d ql = q - lo;
      const double b = frames::wrapAngle(std::atan2(ql.y(), ql.x()) - mount_.yaw);
      if (b >= scan.angle_min && b <= scan.angle_max) continue;  // in view: the scan has it now
      near_pts_.push_back(q);
      ++debug_.remembered;
    }
    if (t - seen_last_ >= 0.1) {  // remember at 10 Hz, every second near point
      seen_last_ = t;
      for (std::size_t i = 0; i < scan_points_.points.size(); i += 2) {
        const Eigen::Vector2d& q = scan_points_.points[i];
        if (q.squaredNorm() < reach * reach) seen_.push_back({t, pos + toWorld(q)});
      }
    }
  }
  // Stall escape (real floors): blocked ahead and (nearly) stopped in the field's local minimum:
  // the free direction (1.2 m of path) nearest the heading target, at 0.3 m/s.
  debug_.stalled = false;
  if (p_.stall_escape && !escaping_ && v.x() < 0.1 && v.norm() < 0.25 && st.velocity.head<2>().norm() < 0.25 &&
      debug_.front_clearance < p_.stop_distance + 0.3) {
    const double dir = freeDirection(near_pts_, frames::wrapAngle(target - st.yaw), s, cp.radius, 1.2, 120.0 * M_PI / 180.0);
    if (std::isfinite(dir)) {
      v = std::min(0.3, p_.max_speed) * Eigen::Vector2d(std::cos(dir), std::sin(dir));
      debug_.stalled = true;
      debug_.free_direction = dir;
    }
  }
  debug_.velocity_requested = v;
  debug_.clearance_limited = false;
  if (p_.clearance_check) {
    const Eigen::Vector2d u = admissibleVelocity(v, near_pts_, cp, p_.max_speed);
    debug_.clearance_limited = (u - v).squaredNorm() > 1e-12;
    v = u;
  }
  debug_.velocity_body = v;

  // World velocity command, critically damped filter (continuous acceleration), integration.
  const Eigen::Vector2d v_cmd = toWorld(v);
  const double wn = p_.velocity_bandwidth;
  if (dt > 0.0) {
    const int n = std::max(1, static_cast<int>(std::ceil(dt * wn / 0.05)));
    const double h = dt / n;
    for (int i = 0; i < n; ++i) {  // semi-implicit Euler of v'' = wn^2 (v_cmd - v) - 2 wn v'
      a_f_ += h * (wn * wn * (v_cmd - v_f_) - 2.0 * wn * a_f_);
      v_f_ += h * a_f_;
      p_ref_.head<2>() += h * v_f_;
    }
  }
  p_ref_.z() = p_.height;
  Eigen::Vector2d lead = p_ref_.head<2>() - st.position.head<2>();
  if (lead.norm() > p_.max_lead) lead *= p_.max_lead / lead.norm();
  if (p_.clearance_check) {
    // The published velocity and the reference's lead obey the same guarantee (the filter and
    // the position loop must not carry the vehicle where the command may not).
    const Eigen::Vector2d vb = toBody(v_f_);
    if (!velocityAdmissible(vb, near_pts_, cp)) {
      v_f_ = toWorld(admissibleVelocity(vb, near_pts_, cp, p_.max_speed));
      a_f_.setZero();
      debug_.clearance_limited = true;
    }
    // The vehicle's own motion too: if its velocity (the filter and the vehicle lag a reversed
    // command) leads inside the radius within its stopping distance, the reference brakes it
    // toward that threat: no velocity, acceleration or lead toward the nearest point it would
    // come too close to (along a wall: the lateral part only; the way on is kept).
    const Eigen::Vector2d va = toBody(st.velocity.head<2>());
    Eigen::Vector2d threat;
    if (va.norm() > 0.05 && velocityThreat(va, near_pts_, cp, &threat) && threat.norm() > 1e-6) {
      // Toward the threatening object's nearest point (within 0.5 m of the threat): a wall's
      // normal, not the bearing of the point ahead on it that the path would graze.
      Eigen::Vector2d q_near = threat;
      for (const auto& q : near_pts_)
        if ((q - threat).squaredNorm() < 0.25 && q.squaredNorm() < q_near.squaredNorm()) q_near = q;
      const Eigen::Vector2d n = toWorld(q_near.normalized());
      v_f_ -= std::max(0.0, v_f_.dot(n)) * n;
      a_f_ -= std::max(0.0, a_f_.dot(n)) * n;
      lead -= std::max(0.0, lead.dot(n)) * n;
      debug_.clearance_limited = true;
    }
    const Eigen::Vector2d lb = toBody(lead);
    const double ll = lb.norm();
    if (ll > 1e-6) {
      double f = 1.0;
      const double keep = keptRadius(near_pts_, cp.radius);
      while (f > 0.05 && pathThreat(lb / ll, f * ll, near_pts_, keep, nullptr)) f *= 0.5;
      if (f <= 0.05) f = 0.0;
      lead *= f;
    }
  }
  p_ref_.head<2>() = st.position.head<2>() + lead;

  if (p_.stuck_recovery) open_direction_ = openDirection(scan);
  trackProgress(t, st, dt);

  using S = PlannerStatus;
  if (escaping_) debug_.status_mode = escape_kind_;
  else if (passage) debug_.status_mode = S::kPassage;
  else if (debug_.heading == H::kFrontWall) debug_.status_mode = S::kCorner;
  else if (debug_.heading == H::kWallLost) debug_.status_mode = S::kWallLost;
  else if (debug_.heading == H::kGap) debug_.status_mode = acquired_ ? S::kGap : S::kSearch;
  else debug_.status_mode = S::kFollow;

  PlannerReference r;
  r.position = p_ref_;
  r.velocity << v_f_, 0.0;
  r.acceleration << a_f_, 0.0;
  r.yaw = yaw_ref_;
  r.yaw_rate = dt > 0.0 ? dyaw / dt : 0.0;
  r.hover = false;
  return r;
}

double WallFollower::openDirection(const ScanView& scan) const {
  // Every 8th beam: the smallest range (capped at 5 m; inf = 5 m, NaN = 0) within +-12 beams,
  // plus a small preference for turning away from the followed side.
  const double cap = 5.0, away = -sideSign(p_.side) * 0.5 * M_PI;
  double best = -kInf, best_a = 0.0;
  const int n = static_cast<int>(scan.count);
  for (int i = 0; i < n; i += 8) {
    double m = cap;
    for (int k = std::max(0, i - 12); k <= std::min(n - 1, i + 12); ++k) {
      const double r = scan.ranges[k];
      m = std::min(m, std::isnan(r) ? 0.0 : (r < scan.range_min ? 0.0 : r));
    }
    const double a = frames::wrapAngle(scan.angle_min + i * scan.angle_increment + mount_.yaw);
    const double score = m + 0.3 * std::cos(a - away);
    if (score > best) best = score, best_a = a;
  }
  return best_a;
}

void WallFollower::trackProgress(double t, const PlannerState& st, double /*dt*/) {
  const Eigen::Vector2d p = st.position.head<2>();
  const double s = sideSign(p_.side);
  if (timeline_.empty()) {
    timeline_.emplace_back(t, p);
    travel_.clear();
    travel_total_ = 0.0;
    travel_.push_back({0.0, heading_unwrapped_, p});
    return;
  }
  // Travel samples every 0.25 m: unwrapped direction of travel.
  const TravelSample& last = travel_.back();
  const Eigen::Vector2d step = p - last.p;
  if (step.norm() >= 0.25) {
    const double dir = std::atan2(step.y(), step.x());
    if (travel_.size() > 1) heading_unwrapped_ += frames::wrapAngle(dir - last_heading_);
    last_heading_ = dir;
    travel_total_ += step.norm();
    travel_.push_back({travel_total_, heading_unwrapped_, p});
    while (travel_.size() > 2 && travel_total_ - travel_.front().s > p_.orbit_max_length + 1.0)
      travel_.erase(travel_.begin());
    // Island orbit: a full turn toward the followed side within orbit_max_length, back near
    // where it began (a wall followed around the outside of a room turns the other way).
    if (p_.orbit_escape && !escaping_ && travel_.size() > 8) {
      for (std::size_t j = 1; j + 4 < travel_.size(); ++j) {
        const TravelSample& o = travel_[j];
        const double turned = s * (heading_unwrapped_ - o.heading);
        if (travel_total_ - o.s < p_.orbit_min_length || turned < 2.0 * M_PI - 0.3 || (p - o.p).norm() >= p_.orbit_close)
          continue;
        // The loop encloses area on the followed side (shoelace): not a shuttle back and forth.
        double area2 = 0.0;
        for (std::size_t k = j; k + 1 < travel_.size(); ++k)
          area2 += travel_[k].p.x() * travel_[k + 1].p.y() - travel_[k + 1].p.x() * travel_[k].p.y();
        area2 += p.x() * o.p.y() - o.p.x() * p.y();
        if (s * 0.5 * area2 >= p_.orbit_min_area) {
          ++debug_.island_orbits;
          char buf[160];
          std::snprintf(buf, sizeof(buf), "island orbit: turned %.1f rad toward the %s in %.1f m of travel near (%.1f, %.1f)",
                        turned, s > 0 ? "left" : "right", travel_total_ - o.s, p.x(), p.y());
          debug_.reason = buf;
          escaping_ = true;
          escape_kind_ = PlannerStatus::kLeaveIsland;
          escape_heading_ = frames::wrapAngle(dir - s * 0.5 * M_PI);
          escape_travel_ = p_.escape_distance;
          travel_.clear();
          travel_.push_back({travel_total_, heading_unwrapped_, p});
          timeline_.clear();
          timeline_.emplace_back(t, p);
          return;
        }
      }
    }
  }
  // Time samples every 0.5 s: stuck if the net displacement over stuck_window is small.
  if (t - timeline_.back().first >= 0.5) {
    timeline_.emplace_back(t, p);
    while (timeline_.size() > 2 && t - timeline_[1].first >= p_.stuck_window) timeline_.erase(timeline_.begin());
    const auto& o = timeline_.front();
    if (p_.stuck_recovery && !escaping_ && t - o.first >= p_.stuck_window && (p - o.second).norm() < p_.stuck_distance) {
      ++debug_.stuck_events;
      char buf[160];
      std::snprintf(buf, sizeof(buf), "stuck: moved %.2f m in %.0f s near (%.1f, %.1f)", (p - o.second).norm(),
                    t - o.first, p.x(), p.y());
      debug_.reason = buf;
      escaping_ = true;
      escape_kind_ = PlannerStatus::kStuckRecovery;
      escape_heading_ = frames::wrapAngle(st.yaw + open_direction_);
      escape_travel_ = p_.escape_distance;
      timeline_.clear();
      timeline_.emplace_back(t, p);
      travel_.clear();
      travel_.push_back({travel_total_, heading_unwrapped_, p});
    }
  }
}

}  // namespace planner
}  // namespace uav_indoor_nav
