#include "uav_indoor_nav/laser_odom/scan_matcher.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>

namespace uav_indoor_nav {
namespace laser_odom {

namespace {
constexpr double kPi = 3.14159265358979323846;
Eigen::Vector2d perp(const Eigen::Vector2d& v) { return {-v.y(), v.x()}; }

// The laser frame tilted by roll/pitch, to the level frame of the same heading.
Eigen::Matrix3d levelling(double roll, double pitch) {
  return (Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) * Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

// Tilt of a normal fitted over ~0.3 m of wall per metre of range noise [rad/m] (conservative:
// the walls of grid maps are staircases, worse than the noise alone).
constexpr double kNormalSigmaPerRangeSigma = 1.0 / 0.15;
}  // namespace

double wrapAngle(double a) {
  a = std::fmod(a + kPi, 2.0 * kPi);
  if (a <= 0.0) a += 2.0 * kPi;
  return a - kPi;
}

Eigen::Matrix2d Pose2::R() const {
  const double c = std::cos(yaw), s = std::sin(yaw);
  Eigen::Matrix2d r;
  r << c, -s, s, c;
  return r;
}

Pose2 Pose2::operator*(const Pose2& b) const {
  const Eigen::Vector2d p = apply(b.t());
  return {p.x(), p.y(), wrapAngle(yaw + b.yaw)};
}

Pose2 Pose2::inverse() const {
  const Eigen::Vector2d p = -(R().transpose() * t());
  return {p.x(), p.y(), wrapAngle(-yaw)};
}

Eigen::Matrix3d composeCovariance(const Pose2& a, const Eigen::Matrix3d& ca, const Pose2& b, const Eigen::Matrix3d& cb) {
  // d(a*b)/da and d(a*b)/db at the estimates.
  Eigen::Matrix3d Ja = Eigen::Matrix3d::Identity();
  Ja.block<2, 1>(0, 2) = perp(a.R() * b.t());
  Eigen::Matrix3d Jb = Eigen::Matrix3d::Identity();
  Jb.topLeftCorner<2, 2>() = a.R();
  return Ja * ca * Ja.transpose() + Jb * cb * Jb.transpose();
}

std::string toString(MatchStatus s) {
  switch (s) {
    case MatchStatus::kOk: return "ok";
    case MatchStatus::kDegenerate: return "degenerate";
    case MatchStatus::kTooFewPoints: return "too few points";
    case MatchStatus::kNotConverged: return "not converged";
    case MatchStatus::kBadInput: return "bad input";
  }
  return "?";
}

// ---------------------------------------------------------------- PreparedScan

PreparedScan::PreparedScan(const Scan& scan, const MatcherConfig& cfg, bool line_index) : stamp_(scan.stamp) {
  if (!std::isfinite(scan.stamp) || !std::isfinite(scan.angle_min) || !std::isfinite(scan.angle_increment) ||
      scan.angle_increment == 0.0 || !std::isfinite(scan.time_increment) || !std::isfinite(scan.yaw_rate) ||
      !scan.velocity.allFinite() || !std::isfinite(scan.roll) || !std::isfinite(scan.pitch) ||
      !scan.lever_arm.allFinite() || !scan.mount_rotation.allFinite()) {
    problem_ = "non-finite or zero scan geometry (stamp, angles, time increment, motion, lever arm or mount)";
    return;
  }
  // Levelling: the laser plane turned into the body's axes by the mount, tilted by the body's
  // roll/pitch, points taken to the horizontal plane.
  const Eigen::Matrix3d tilt = levelling(scan.roll, scan.pitch) * scan.mount_rotation;
  // Floor hits lie floor_below_m under the laser; only above twice the margin (on the ground the
  // whole scan is near the floor), and not when the height is unknown (NaN).
  const double floor_z = scan.floor_below_m >= 2.0 * cfg.floor_margin_m ? cfg.floor_margin_m - scan.floor_below_m
                                                                          : -std::numeric_limits<double>::infinity();
  const std::size_t n = scan.ranges.size();
  std::vector<int> beam;
  points_.reserve(n);
  beam.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double r = scan.ranges[i];
    if (!std::isfinite(r) || r < scan.range_min || r > scan.range_max) continue;
    const double a = scan.angle_min + static_cast<double>(i) * scan.angle_increment;
    const Eigen::Vector3d p3 = tilt * Eigen::Vector3d(r * std::cos(a), r * std::sin(a), 0.0);
    if (p3.z() < floor_z) {
      ++floor_points_;
      continue;
    }
    Eigen::Vector2d p = p3.head<2>();
    // De-skew: beam i is measured tau after the stamp; express it in the laser frame at the stamp.
    const double tau = static_cast<double>(i) * scan.time_increment;
    if (tau != 0.0) {
      const double c = std::cos(scan.yaw_rate * tau), s = std::sin(scan.yaw_rate * tau);
      p = Eigen::Vector2d(c * p.x() - s * p.y(), s * p.x() + c * p.y()) + scan.velocity * tau;
    }
    points_.push_back(p);
    beam.push_back(static_cast<int>(i));
  }
  beam_ = std::move(beam);
  angle_increment_ = scan.angle_increment;
  fitNormals(cfg);
  if (line_index) buildLineIndex(cfg);
}

void PreparedScan::fitNormals(const MatcherConfig& cfg) {
  const std::vector<int>& beam = beam_;
  // Line normals from the neighbours in beam order, over about 0.3 m of wall.
  normals_.assign(points_.size(), Eigen::Vector2d::Zero());
  const int m = static_cast<int>(points_.size());
  for (int j = 0; j < m; ++j) {
    const double rj = points_[j].norm();
    const double gap = cfg.normal_max_gap_m + 0.02 * rj;
    const double spacing = std::max(1e-3, rj * std::abs(angle_increment_));
    const int half = std::max(2, std::min(20, static_cast<int>(0.15 / spacing)));
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    Eigen::Matrix2d sq = Eigen::Matrix2d::Zero();
    int count = 0;
    bool broken = false;
    for (int k = j - half; k <= j + half && !broken; ++k) {
      if (k < 0 || k >= m) continue;
      if (std::abs(beam[k] - beam[j]) > half + 2) continue;
      if ((points_[k] - points_[j]).norm() > gap * (1.0 + std::abs(k - j))) {
        if (std::abs(k - j) <= 1) broken = true;  // a jump right next to the point: an edge
        continue;
      }
      sum += points_[k];
      sq += points_[k] * points_[k].transpose();
      ++count;
    }
    if (broken || count < 5) continue;
    const Eigen::Vector2d mean = sum / count;
    const Eigen::Matrix2d cov = sq / count - mean * mean.transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(cov);
    const double l0 = es.eigenvalues()(0), l1 = es.eigenvalues()(1);
    if (!(l1 > 0.0) || 1.0 - l0 / l1 < cfg.normal_min_planarity) continue;
    Eigen::Vector2d nrm = es.eigenvectors().col(0);
    if (nrm.dot(points_[j]) > 0.0) nrm = -nrm;  // towards the sensor
    normals_[j] = nrm;
  }
}

void PreparedScan::buildLineIndex(const MatcherConfig& cfg) {
  (void)cfg;
  if (indexed_) return;
  indexed_ = true;
  const int m = static_cast<int>(points_.size());
  // Bearing bins of the points that have a normal.
  bin_width_ = std::abs(angle_increment_);
  const int bins = static_cast<int>(std::ceil(2.0 * kPi / bin_width_));
  bins_.assign(bins, {});
  for (int j = 0; j < m; ++j) {
    if (normals_[j].isZero()) continue;
    const double b = std::atan2(points_[j].y(), points_[j].x()) + kPi;
    bins_[std::min(bins - 1, static_cast<int>(b / bin_width_))].push_back(j);
  }
}

int PreparedScan::nearest(const Eigen::Vector2d& p, int half_width, double* d2, const Eigen::Vector2d& normal,
                          double min_cos) const {
  if (bins_.empty()) return -1;
  const int bins = static_cast<int>(bins_.size());
  const int k = std::min(bins - 1, static_cast<int>((std::atan2(p.y(), p.x()) + kPi) / bin_width_));
  int best = -1;
  double best_d2 = std::numeric_limits<double>::infinity();
  const bool check_normal = !normal.isZero();
  for (int o = -half_width; o <= half_width; ++o) {
    const int b = (k + o + bins) % bins;
    for (int j : bins_[b]) {
      if (check_normal && normals_[j].dot(normal) < min_cos) continue;
      const double d = (points_[j] - p).squaredNorm();
      if (d < best_d2) {
        best_d2 = d;
        best = j;
      }
    }
  }
  *d2 = best_d2;
  return best;
}

// ---------------------------------------------------------------- ICP

MatchResult matchScans(const PreparedScan& reference, const PreparedScan& scan, const Pose2& guess,
                       const MatcherConfig& cfg) {
  MatchResult res;
  res.pose = guess;
  if (!reference.problem().empty() || !scan.problem().empty() || !reference.indexed()) {
    res.status = MatchStatus::kBadInput;
    return res;
  }
  if (static_cast<int>(reference.size()) < cfg.min_points || static_cast<int>(scan.size()) < cfg.min_points) {
    res.status = MatchStatus::kTooFewPoints;
    return res;
  }
  const double sigma = cfg.range_sigma_m;
  const double huber = cfg.huber_k * sigma;
  // Only points of walls facing the same way are associated (a wall's end at the edge of the
  // field of view, which moves with the vehicle, is not slid onto the wall round the corner).
  const double min_cos = std::cos(std::min(cfg.max_normal_angle_rad, kPi));
  Pose2 x = guess;
  Eigen::Matrix3d H_info = Eigen::Matrix3d::Zero();  // information, with the normal-noise correction
  Eigen::Matrix3d degenerate_projector = Eigen::Matrix3d::Zero();
  double sum_r2 = 0.0;
  int matched = 0;
  bool converged = false;
  double last_step = 0.0;
  double last_gate = cfg.max_match_distance_m;
  std::vector<int> assoc(scan.size(), -1);  // reference point of each scan point at the last iteration
  std::vector<double> weight(scan.size(), 0.0);
  Eigen::Matrix3d H_last = Eigen::Matrix3d::Zero();  // at the last associations, weighted
  for (int it = 0; it < cfg.max_iterations; ++it) {
    const double gate = std::max(cfg.min_match_distance_m, cfg.max_match_distance_m * std::pow(0.6, it));
    const Eigen::Matrix2d R = x.R();
    Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
    Eigen::Matrix2d tangent_info = Eigen::Matrix2d::Zero();
    Eigen::Vector3d g = Eigen::Vector3d::Zero();
    sum_r2 = 0.0;
    matched = 0;
    last_gate = gate;
    for (std::size_t i = 0; i < scan.size(); ++i) {
      const Eigen::Vector2d& p = scan.points()[i];
      const Eigen::Vector2d q = R * p + x.t();
      double d2 = 0.0;
      const int j = reference.nearest(q, cfg.search_half_width, &d2, R * scan.normals()[i], min_cos);
      assoc[i] = -1;
      if (j < 0 || d2 > gate * gate) continue;
      const Eigen::Vector2d& n = reference.normals()[j];
      const double r = n.dot(q - reference.points()[j]);
      const double w = std::abs(r) <= huber ? 1.0 : huber / std::abs(r);
      assoc[i] = j;
      weight[i] = w;
      Eigen::Vector3d J;
      J << n.x(), n.y(), n.dot(perp(R * p));
      H += w * J * J.transpose();
      g += w * J * r;
      // A normal fitted to noisy points tilts by ~sigma / (half the fitted length): it adds
      // spurious information along the wall, which is taken out of the covariance below.
      const Eigen::Vector2d t = perp(n);
      tangent_info += w * kNormalSigmaPerRangeSigma * kNormalSigmaPerRangeSigma * sigma * sigma * t * t.transpose();
      sum_r2 += w * r * r;
      ++matched;
    }
    if (matched < cfg.min_points) {
      res.status = MatchStatus::kTooFewPoints;
      res.matched = matched;
      res.iterations = it + 1;
      return res;
    }
    // Information with the along-wall part of the normal noise removed (translation block).
    H_info = H;
    H_last = H;
    H_info.topLeftCorner<2, 2>() -= tangent_info;
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(H_info);
    const double lambda_degenerate = sigma * sigma / (cfg.degenerate_sigma_m * cfg.degenerate_sigma_m);
    degenerate_projector.setZero();
    for (int k = 0; k < 3; ++k)
      if (es.eigenvalues()(k) < lambda_degenerate)
        degenerate_projector += es.eigenvectors().col(k) * es.eigenvectors().col(k).transpose();
    // Gauss-Newton step, kept out of the degenerate directions (there the guess stands).
    const Eigen::Matrix3d Hr = H + 1e-9 * H.trace() * Eigen::Matrix3d::Identity();
    Eigen::Vector3d step = -Hr.ldlt().solve(g);
    step -= degenerate_projector * step;
    if (!step.allFinite()) {
      res.status = MatchStatus::kNotConverged;
      return res;
    }
    // Left-multiplied update: q = R p + t, perturbed about the current estimate.
    const double c = std::cos(step(2)), s = std::sin(step(2));
    Eigen::Matrix2d dR;
    dR << c, -s, s, c;
    const Eigen::Vector2d t_new = dR * x.t() + step.head<2>();
    x = Pose2{t_new.x(), t_new.y(), wrapAngle(x.yaw + step(2))};
    res.iterations = it + 1;
    last_step = std::max(step.head<2>().norm(), std::abs(step(2)));
    if (step.head<2>().norm() < cfg.convergence_m && std::abs(step(2)) < cfg.convergence_m &&
        gate <= cfg.min_match_distance_m + 1e-12) {
      converged = true;
      break;
    }
  }
  res.pose = x;
  res.matched = matched;
  res.overlap = static_cast<double>(matched) / std::max<std::size_t>(1, scan.size());
  const double sw = std::max(1, matched);
  res.residual_m = std::sqrt(sum_r2 / sw);
  // Covariance sigma^2 (J^T W J)^-1 with the eigenvalues floored so a degenerate axis gets a
  // large, capped variance. The Jacobian is at the left perturbation; the covariance of
  // (x, y, yaw) differs by the rotation of t, which is taken into account here.
  const double s2 = std::max(sigma * sigma, res.residual_m * res.residual_m);
  if (cfg.profile_step_m > 0.0) {
    // Cost profile along the principal translation axes, re-associated, weights of the optimum
    // held (a quadratic cost: its rise over d^2 is the information u' H u when nothing slides).
    const Eigen::Matrix2d R = x.R();
    auto cost = [&](const Eigen::Vector2d& shift) {
      double c = 0.0;
      for (std::size_t i = 0; i < scan.size(); ++i) {
        if (assoc[i] < 0) continue;
        const Eigen::Vector2d q = R * scan.points()[i] + x.t() + shift;
        double d2 = 0.0;
        int j = reference.nearest(q, cfg.search_half_width, &d2, R * scan.normals()[i], min_cos);
        if (j < 0 || d2 > last_gate * last_gate) j = assoc[i];  // lost: the optimum's line, extended
        const double r = reference.normals()[j].dot(q - reference.points()[j]);
        c += weight[i] * r * r;
      }
      return c;
    };
    const double c0 = cost(Eigen::Vector2d::Zero());
    const double d = cfg.profile_step_m;
    const Eigen::Matrix2d Ht = H_last.topLeftCorner<2, 2>();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> et(Ht);
    // Along an axis u whose profile rises by the fraction rho of the Hessian's, the Jacobians'
    // u-components are scaled by sqrt(rho): H <- T H T, T = I - (1 - sqrt(rho)) u u' (the
    // cross terms with yaw shrink with it, so no other axis is widened).
    Eigen::Matrix3d T = Eigen::Matrix3d::Identity();
    for (int k = 0; k < 2; ++k) {
      const Eigen::Vector2d v = et.eigenvectors().col(k);
      const double rise = std::min(cost(d * v), cost(-d * v)) - c0;
      const double lambda_h = v.dot(Ht * v);
      if (!(lambda_h > 0.0)) continue;
      const double rho = std::min(1.0, std::max(0.0, rise) / (d * d) / lambda_h);
      if (k == 0) res.profile_ratio = rho;
      Eigen::Vector3d u = Eigen::Vector3d::Zero();
      u.head<2>() = v;
      T -= (1.0 - std::sqrt(rho)) * u * u.transpose();
    }
    H_info = T * H_info * T;
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(H_info);
  const double floor_l = sigma * sigma / (cfg.max_sigma_m * cfg.max_sigma_m);
  Eigen::Vector3d inv = Eigen::Vector3d::Zero();
  for (int k = 0; k < 3; ++k) inv(k) = 1.0 / std::max(es.eigenvalues()(k), floor_l);
  const Eigen::Matrix3d cov_left = s2 * es.eigenvectors() * inv.asDiagonal() * es.eigenvectors().transpose();
  // delta t = step_t + perp(t) * step_yaw  (left perturbation to the (x, y, yaw) parameters).
  Eigen::Matrix3d A = Eigen::Matrix3d::Identity();
  A.block<2, 1>(0, 2) = perp(x.t());
  Eigen::Matrix3d cov = A * cov_left * A.transpose();
  cov(2, 2) = std::min(cov(2, 2), cfg.max_sigma_rad * cfg.max_sigma_rad);
  res.covariance = cov;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> ec(cov.topLeftCorner<2, 2>());
  res.weakest_sigma_m = std::sqrt(ec.eigenvalues()(1));
  res.weakest_axis = ec.eigenvectors().col(1);
  // Associations flipping between neighbours can keep the last steps from vanishing: accept a
  // step within 100 times the convergence threshold.
  if (!converged && last_step > 100.0 * cfg.convergence_m) {
    res.status = MatchStatus::kNotConverged;
  } else {
    const bool weak = res.weakest_sigma_m > cfg.degenerate_sigma_m;  // the profile may have found it
    res.status = degenerate_projector.isZero() && !weak ? MatchStatus::kOk : MatchStatus::kDegenerate;
  }
  return res;
}

// ---------------------------------------------------------------- LaserOdometry

LaserOdometry::LaserOdometry(const MatcherConfig& m, const KeyframeConfig& k) : mcfg_(m), kcfg_(k) {}

void LaserOdometry::reset() { *this = LaserOdometry(mcfg_, kcfg_); }

Eigen::Vector2d bodyFromLaser(const Eigen::Vector3d& lever_arm, double roll, double pitch) {
  return -(levelling(roll, pitch) * lever_arm).head<2>();
}

OdometryStep LaserOdometry::addScan(const Scan& in) {
  const bool out_of_order = !std::isfinite(in.stamp) || (started_ && in.stamp <= last_stamp_);
  OdometryStep out = addLaserScan(in);
  if (out_of_order) {
    out.pose = last_body_pose_;  // changes nothing
    return out;
  }
  // A scan without a usable lever arm or attitude (bad input, named in the step) keeps the last.
  // The lever arm in the axes the points are levelled in (the body's when the mount turns them).
  const Eigen::Vector2d offset =
      in.lever_arm.allFinite() && in.mount_rotation.allFinite() && std::isfinite(in.roll) && std::isfinite(in.pitch)
          ? bodyFromLaser(in.mount_rotation * in.lever_arm, in.roll, in.pitch)
          : last_body_offset_;
  const Eigen::Vector2d p = out.pose.t() + out.pose.R() * offset;
  const Pose2 body_pose{p.x(), p.y(), out.pose.yaw};
  // The laser's increment is the previous pose's inverse times this one (addLaserScan), so the
  // body's is too.
  if (out.has_increment) out.increment = last_body_pose_.inverse() * body_pose;
  out.pose = body_pose;
  last_body_pose_ = body_pose;
  last_body_offset_ = offset;
  return out;
}

OdometryStep LaserOdometry::addLaserScan(const Scan& in) {
  OdometryStep out;
  out.stamp = in.stamp;
  if (!std::isfinite(in.stamp) || (started_ && in.stamp <= last_stamp_)) {
    out.status = MatchStatus::kBadInput;
    out.message = std::isfinite(in.stamp) ? "scan stamp not after the previous one" : "non-finite scan stamp";
    out.pose = last_pose_;
    out.pose_covariance = last_pose_cov_;
    return out;
  }
  const double dt = started_ ? in.stamp - last_stamp_ : 0.0;
  out.dt = dt;
  Scan scan = in;
  scan.velocity = velocity_;
  PreparedScan prepared(scan, mcfg_, false);  // bearing bins only if it becomes the keyframe
  out.floor_points = prepared.floorPoints();
  // Pose carried on with the last velocity when a scan gives no match.
  auto carryOn = [&](const std::string& why) {
    Pose2 pred{velocity_.x() * dt, velocity_.y() * dt, yaw_rate_ * dt};
    Eigen::Matrix3d grow = Eigen::Matrix3d::Zero();
    grow(0, 0) = grow(1, 1) = std::pow(0.5 * dt, 2) + 1e-4;  // 0.5 m/s unknown, per second
    grow(2, 2) = std::pow(0.2 * dt, 2) + 1e-6;
    last_pose_cov_ = composeCovariance(last_pose_, last_pose_cov_, pred, grow);
    last_pose_ = last_pose_ * pred;
    has_keyframe_ = false;
    has_previous_ = false;
    last_matched_ = false;
    out.new_keyframe = false;
    out.pose = last_pose_;
    out.pose_covariance = last_pose_cov_;
    out.message = why;
  };
  if (!prepared.problem().empty()) {
    out.status = MatchStatus::kBadInput;
    carryOn(prepared.problem());
    started_ = true;
    last_stamp_ = in.stamp;
    return out;
  }
  started_ = true;
  last_stamp_ = in.stamp;
  yaw_rate_ = in.yaw_rate;
  if (!has_keyframe_) {
    if (static_cast<int>(prepared.size()) < mcfg_.min_points) {
      out.status = MatchStatus::kTooFewPoints;
      carryOn("too few valid ranges for a keyframe");
      return out;
    }
    if (keyframes_ > 0) {
      // Restart after a failure: the unknown motion since the last match is carried on.
      Pose2 pred{velocity_.x() * dt, velocity_.y() * dt, yaw_rate_ * dt};
      last_pose_ = last_pose_ * pred;
    }
    makeKeyframe(std::move(prepared), last_pose_, last_pose_cov_);
    last_increment_ = Pose2{};
    last_weak_ = false;
    has_keyframe_ = true;
    last_matched_ = true;
    out.status = MatchStatus::kOk;
    out.new_keyframe = true;
    out.keyframes = keyframes_;
    out.pose = last_pose_;
    out.pose_covariance = last_pose_cov_;
    out.message = "new keyframe (no previous match)";
    return out;
  }
  Pose2 step = last_increment_;
  if (last_weak_ && in.prior_velocity.allFinite() && dt > 0.0) {
    // Along the previous match's weak axis the increment is the guess's own: the prior's instead.
    Eigen::Vector2d t = step.t();
    t += weak_axis_ * (weak_axis_.dot(in.prior_velocity * dt) - weak_axis_.dot(t));
    step = Pose2{t.x(), t.y(), step.yaw};
  }
  const Pose2 guess = last_rel_ * step;
  MatchResult m = matchScans(keyframe_, prepared, guess, mcfg_);
  if (!m.usable() && has_previous_ && last_matched_) {
    // The keyframe is too far from this scan: the previous scan (matched, one step away)
    // becomes the keyframe and the match is tried once more against it.
    makeKeyframe(std::move(previous_), last_pose_, last_pose_cov_);
    out.new_keyframe = true;
    m = matchScans(keyframe_, prepared, last_increment_, mcfg_);
  }
  has_previous_ = false;
  out.match = m;
  out.status = m.status;
  if (!m.usable()) {
    carryOn("match failed: " + toString(m.status));
    return out;
  }
  const Pose2 rel = m.pose;
  // Increment since the previous scan, in its frame; covariance of the two matches (their
  // correlation through the keyframe is ignored).
  out.increment = last_rel_.inverse() * rel;
  Eigen::Matrix3d rot = Eigen::Matrix3d::Identity();
  rot.topLeftCorner<2, 2>() = last_rel_.R().transpose();
  out.increment_covariance = rot * (m.covariance + last_rel_cov_) * rot.transpose();
  out.has_increment = last_matched_ && dt > 0.0;
  out.pose = keyframe_pose_ * rel;
  out.pose_covariance = composeCovariance(keyframe_pose_, keyframe_cov_, rel, m.covariance);
  if (dt > 0.0) {
    // Carried on after a failure and used to de-skew: one increment's noise is ~mm per scan,
    // so the velocity is averaged over about 0.1 s.
    const double a = out.has_increment ? std::exp(-dt / 0.1) : 0.0;
    velocity_ = a * velocity_ + (1.0 - a) * out.increment.t() / dt;
  }
  last_increment_ = out.increment;
  last_weak_ = m.status == MatchStatus::kDegenerate;
  if (last_weak_) weak_axis_ = rel.R().transpose() * m.weakest_axis;  // into this scan's frame
  last_pose_ = out.pose;
  last_pose_cov_ = out.pose_covariance;
  last_matched_ = true;
  const bool switch_kf = rel.t().norm() > kcfg_.max_distance_m || std::abs(rel.yaw) > kcfg_.max_angle_rad ||
                         m.overlap < kcfg_.min_overlap || in.stamp - keyframe_.stamp() > kcfg_.max_age_s;
  if (switch_kf) {
    if (kcfg_.symmetric) {
      // The keyframe matched against the new scan estimates rel the other way; used when it
      // agrees (5 cm, 0.6 deg), else rel alone.
      prepared.buildLineIndex(mcfg_);  // the new scan as the reference (makeKeyframe keeps it)
      const MatchResult back = matchScans(prepared, keyframe_, rel.inverse(), mcfg_);
      if (back.status == MatchStatus::kOk && back.overlap >= kcfg_.min_overlap) {
        const Pose2 rel2 = back.pose.inverse();
        const Eigen::Vector3d d(rel2.x - rel.x, rel2.y - rel.y, wrapAngle(rel2.yaw - rel.yaw));
        if (d.head<2>().norm() < 0.05 && std::abs(d.z()) < 0.01) {
          out.pose = keyframe_pose_ * Pose2{rel.x + 0.5 * d.x(), rel.y + 0.5 * d.y(), wrapAngle(rel.yaw + 0.5 * d.z())};
          last_pose_ = out.pose;
        }
      }
    }
    makeKeyframe(std::move(prepared), out.pose, out.pose_covariance);
    out.new_keyframe = true;
  } else {
    last_rel_ = rel;
    last_rel_cov_ = m.covariance;
    previous_ = std::move(prepared);
    has_previous_ = true;
  }
  out.keyframes = keyframes_;
  return out;
}

void LaserOdometry::makeKeyframe(PreparedScan&& scan, const Pose2& pose, const Eigen::Matrix3d& cov) {
  scan.buildLineIndex(mcfg_);
  keyframe_ = std::move(scan);
  keyframe_pose_ = pose;
  keyframe_cov_ = cov;
  last_rel_ = Pose2{};
  last_rel_cov_.setZero();
  ++keyframes_;
}

}  // namespace laser_odom
}  // namespace uav_indoor_nav
