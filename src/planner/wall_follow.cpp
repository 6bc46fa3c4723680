#include "uav_indoor_nav/planner/wall_follow.h"

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/sample_consensus/ransac.h>
#include <pcl/sample_consensus/sac_model_line.h>

#include <algorithm>
#include <cmath>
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

WallLine WallLineFit::fit(const std::vector<Eigen::Vector2d>& points) {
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

WallFollowParams WallFollowParams::effective() const {
  WallFollowParams e = *this;
  if (literal) {
    e.field.target_bearing = M_PI / 4.0;  // "left-front"
    e.window_min = -M_PI;
    e.window_max = M_PI;
    e.slow_distance = 0.0;
    e.guard_distance = 0.0;
    e.corner_handling = false;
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
}

PlannerReference WallFollower::holdCurrent(double t, const PlannerState& state) {
  if (!init_) initialise(t, state);
  t_last_ = t;
  v_f_.setZero();
  a_f_.setZero();
  debug_.forces = Forces{};
  debug_.velocity_body.setZero();
  debug_.heading = PlannerDebug::Heading::kHold;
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
  PlannerReference r;
  r.position = p_ref_;
  r.yaw = yaw_ref_;
  r.hover = true;
  return r;
}

double WallFollower::frontClearance(const std::vector<Eigen::Vector2d>& pts) const {
  const double half = p_.body_radius + p_.corridor_margin;
  double c = kInf;
  for (const auto& q : pts)
    if (q.x() > 0.0 && std::abs(q.y()) < half) c = std::min(c, q.x());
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
  // Beam window n1..n2, given for the left side and mirrored for the right.
  const bool left = p_.side == Side::kLeft;
  debug_.status = extractPoints(scan, mount_, left ? p_.window_min : -p_.window_max,
                                left ? p_.window_max : -p_.window_min, scan_points_);
  if (debug_.status != ScanStatus::kOk || !state_ok) return holdCurrent(t, st);
  if (!init_) initialise(t, st);
  const double dt = clamp(t - t_last_, 0.0, 0.2);
  t_last_ = t;
  const double s = sideSign(p_.side);
  const auto& pts = scan_points_.points;

  // Velocity command from eq. 15, in the body frame.
  debug_.forces = potentialField(pts, p_.side, p_.field);
  Eigen::Vector2d v = p_.gain * debug_.forces.total;
  debug_.front_clearance = frontClearance(pts);
  if (p_.slow_distance > p_.stop_distance && v.x() > 0.0) {
    // Frontal clearance: full speed beyond slow_distance, 0 at stop_distance, backing off closer.
    v.x() *= clamp((debug_.front_clearance - p_.stop_distance) / (p_.slow_distance - p_.stop_distance), -0.5, 1.0);
  }
  // Proximity guard (beyond the paper; eq. 17 with 1/K hardly sees a pillar): the speed toward
  // the nearest point is limited, from max_speed at guard_distance to 0 at guard_stop, and
  // reversed closer.
  debug_.nearest = kInf;
  if (p_.guard_distance > p_.guard_stop) {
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
  debug_.velocity_body = v;

  // Heading: the followed side's points, a line fit, a% of the difference per scan.
  side_pts_.clear();
  front_pts_.clear();
  const double front_cone = 0.6;  // [rad] points considered for the wall ahead
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const double b = s * scan_points_.bearings[i];
    const double r = pts[i].norm();
    if (b >= p_.side_min && b <= p_.side_max && r <= p_.fit_range) side_pts_.push_back(pts[i]);
    if (std::abs(scan_points_.bearings[i]) <= front_cone && r <= p_.turn_distance + 1.0)
      front_pts_.push_back(pts[i]);
  }
  debug_.side_line = fit_.fit(side_pts_);
  debug_.front_line = WallLine{};
  double target = yaw_ref_;
  using H = PlannerDebug::Heading;
  debug_.heading = H::kHold;
  // A followed wall: a line of at least min_wall_length (pillars and clutter are not walls).
  const bool side_ok = debug_.side_line.valid &&
                       (!p_.corner_handling || (debug_.side_line.distance < p_.lost_distance &&
                                                (debug_.side_line.last - debug_.side_line.first).norm() >= p_.min_wall_length));
  if (p_.corner_handling && debug_.front_clearance < p_.turn_distance) {
    // Concave corner: the wall ahead becomes the heading target, turning away from the side.
    debug_.front_line = fit_.fit(front_pts_);
    Eigen::Vector2d d = debug_.front_line.valid ? debug_.front_line.direction : Eigen::Vector2d(0.0, 1.0);
    if (s * d.y() > 0.0) d = -d;
    target = st.yaw + std::atan2(d.y(), d.x());
    debug_.heading = H::kFrontWall;
    lost_travel_ = lost_turned_ = 0.0;
  } else if (side_ok) {
    const Eigen::Vector2d& d = debug_.side_line.direction;  // d.x >= 0: along the heading
    target = st.yaw + std::atan2(d.y(), d.x());
    debug_.heading = H::kSideWall;
    lost_travel_ = lost_turned_ = 0.0;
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
  debug_.heading_target = frames::wrapAngle(target);
  const double dyaw = 0.01 * p_.heading_rate * frames::wrapAngle(target - yaw_ref_);
  yaw_ref_ = frames::wrapAngle(yaw_ref_ + dyaw);

  // World velocity command, critically damped filter (continuous acceleration), integration.
  const double cy = std::cos(st.yaw), sy = std::sin(st.yaw);
  const Eigen::Vector2d v_cmd(cy * v.x() - sy * v.y(), sy * v.x() + cy * v.y());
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
  const Eigen::Vector2d lead = p_ref_.head<2>() - st.position.head<2>();
  if (lead.norm() > p_.max_lead) p_ref_.head<2>() = st.position.head<2>() + lead * (p_.max_lead / lead.norm());

  PlannerReference r;
  r.position = p_ref_;
  r.velocity << v_f_, 0.0;
  r.acceleration << a_f_, 0.0;
  r.yaw = yaw_ref_;
  r.yaw_rate = dt > 0.0 ? dyaw / dt : 0.0;
  r.hover = false;
  return r;
}

}  // namespace planner
}  // namespace uav_indoor_nav
