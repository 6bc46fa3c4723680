#include "uav_indoor_nav/estimator/state_estimator.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <limits>

#include "uav_indoor_nav/common/frames.h"

namespace uav_indoor_nav {
namespace estimator {

namespace {
constexpr double kEps = 1e-6;  // [s] stamp tolerance on the tick grid
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNoInformationVar = 1e8;  // [m^2] the variance of an axis that carries nothing

template <class Filter>
void initFilter(Filter& f, const EstimatorConfig& c, const ProcessNoise& q, double z0) {
  typename Filter::State x = Filter::State::Zero();
  x(2) = z0;
  typename Filter::Covariance P = Filter::Covariance::Zero();
  const InitialUncertainty& s = c.initial;
  P(0, 0) = P(1, 1) = s.position_xy * s.position_xy;
  P(2, 2) = s.position_z * s.position_z;
  for (int i = 3; i < 6; ++i) P(i, i) = s.velocity * s.velocity;
  if constexpr (Filter::kHasBias)
    for (int i = 6; i < 9; ++i) P(i, i) = s.bias * s.bias;
  f.reset(x, P);
  f.setProcessNoise(q);
}
}  // namespace

StateEstimator::StateEstimator(const EstimatorConfig& config) : cfg_(config) {
  setConfig(config);
  reset();
}

void StateEstimator::setConfig(const EstimatorConfig& config) {
  const bool restart = config.filter != cfg_.filter || config.rate_hz != cfg_.rate_hz ||
                       config.p0_pa != cfg_.p0_pa || config.baro_init_samples != cfg_.baro_init_samples ||
                       config.initial_height != cfg_.initial_height;
  cfg_ = config;
  if (!(cfg_.rate_hz > 0.0) || !std::isfinite(cfg_.rate_hz)) cfg_.rate_hz = 50.0;
  period_ = 1.0 / cfg_.rate_hz;
  now_.paper.setProcessNoise(cfg_.paper_noise);
  now_.bias.setProcessNoise(biasNoise());
  for (Interval& iv : history_) {
    iv.start.paper.setProcessNoise(cfg_.paper_noise);
    iv.start.bias.setProcessNoise(biasNoise());
  }
  if (restart) reset();
}

void StateEstimator::reset() {
  leak_uu_.setZero();
  leak_ur_.setZero();
  leak_t_ = -1.0;
  climb_leak_.setZero();
  baro_ref_ = BaroReference(static_cast<std::size_t>(std::max(1, cfg_.baro_init_samples)));
  if (cfg_.p0_pa > 0.0) baro_ref_.setP0(cfg_.p0_pa);
  history_.clear();
  pending_.clear();
  attitudes_.clear();
  initialized_ = false;
  accel_integral_.setZero();
  last_imu_t_ = last_baro_t_ = last_flow_t_ = -kInf;
  now_ = Snapshot{};
  offset_on_ = false;
  range_seen_ = false;
  initFilter(now_.paper, cfg_, cfg_.paper_noise, -cfg_.initial_height);
  initFilter(now_.bias, cfg_, biasNoise(), -cfg_.initial_height);
  out_ = EstimatorOutput{};
  nll_ = 0.0;
  nll_count_ = 0;
  raw_yaw_.clear();
  have_smooth_yaw_ = false;
  heading_offset_ = heading_var_ = heading_t_ = 0.0;
  heading_gated_ = 0;
  heading_init_n_ = 0;
  heading_init_sum_ = heading_init_t0_ = 0.0;
  have_laser_ = false;
  laser_window_.clear();
  heights_.clear();
  flow_path_.clear();
  scale_windows_.clear();
  laser_gated_t_.clear();
  last_range_ok_t_ = -1e9;
  last_scale_height_t_ = -1e9;
  have_scale_start_ = false;
  reanchor_ = false;
  flow_scale_ = 1.0;
}

ProcessNoise StateEstimator::biasNoise() const {
  ProcessNoise q = cfg_.bias_noise;
  q.baro_offset = offset_on_ ? cfg_.baro_offset_noise : 0.0;
  q.baro_offset_tau_s = range_seen_ ? 0.0 : cfg_.baro_offset_tau_s;
  return q;
}

void StateEstimator::enableBaroOffset() {
  // A second height source (the laser for the laser/flow height, range): from now on the baro's offset is
  // observable; the kept history gets it too, so the re-run from the measurement's stamp has it.
  if (offset_on_ || cfg_.filter != FilterType::kBias) return;
  offset_on_ = true;
  const double v = cfg_.baro_offset_sigma0_m * cfg_.baro_offset_sigma0_m;
  now_.bias.enableBaroOffset(v);
  for (Interval& iv : history_) iv.start.bias.enableBaroOffset(v);
  applyBiasNoise();
}

void StateEstimator::applyBiasNoise() {
  // Now and in the kept history, so a re-run from a late measurement's stamp has it too.
  now_.bias.setProcessNoise(biasNoise());
  for (Interval& iv : history_) iv.start.bias.setProcessNoise(biasNoise());
}

void StateEstimator::recalibrateBaro() {
  if (cfg_.p0_pa > 0.0) return;
  baro_ref_.restart();
}

Eigen::Vector3d StateEstimator::accelNed(const ImuSample& s) const {
  // Specific force rotated to NED, gravity removed: a = R_n/b f + (0, 0, g).
  return s.q_ned_frd * s.specific_force_frd + Eigen::Vector3d(0.0, 0.0, cfg_.gravity);
}

void StateEstimator::initialize(double t) {
  initialized_ = true;
  // The filter starts at the sample's time; the first tick is the next grid point (or this
  // one, if the sample lies on the grid).
  const double k = std::ceil(t / period_ - kEps / period_);
  next_tick_ = k * period_;
  t_last_tick_ = t;
  t_start_ = t;
  accel_integral_.setZero();
}

StateEstimator::ImuResult StateEstimator::addImu(const ImuSample& s) {
  ImuResult r;
  if (!std::isfinite(s.t) || !frames::usableQuaternion(s.q_ned_frd) || !s.specific_force_frd.allFinite() ||
      !s.angular_velocity_frd.allFinite()) {
    ++counters_.non_finite;
    r.status = InputStatus::kRejectedNonFinite;
    return r;
  }
  if (initialized_) {
    const double dt = s.t - last_imu_t_;
    if (dt < -cfg_.time_jump_reset_s || dt > cfg_.max_gap_s) {
      // A bag played in a loop (or a long dropout): start again cleanly from this sample. After a
      // dropout (forward) the barometer's reference stays: the vehicle may be in the air, where
      // new P0 samples would put the floor at its height.
      const BaroReference kept = baro_ref_;
      reset();
      if (dt > 0.0 && kept.calibrated()) baro_ref_ = kept;
      ++counters_.resets;
      r.reset = true;
    } else if (dt == 0.0) {
      ++counters_.non_positive_dt;
      r.status = InputStatus::kRejectedNonPositiveDt;
      return r;
    } else if (dt < 0.0) {
      ++counters_.backwards;
      r.status = InputStatus::kRejectedBackwards;
      return r;
    } else if (imu_dt_ > 0.0 && dt > 3.0 * imu_dt_) {
      ++counters_.imu_gaps;
      r.gap = dt;
    } else {
      imu_dt_ = imu_dt_ > 0.0 ? 0.95 * imu_dt_ + 0.05 * dt : dt;
    }
  }
  ImuSample imu = s;
  imu.q_ned_frd.normalize();
  ++counters_.imu;
  if (laserActive()) {
    // Heading corrected by the laser: the offset is added to the AHRS yaw (NED, about down).
    const double raw = frames::quaternionToYaw(imu.q_ned_frd);
    raw_yaw_.emplace_back(imu.t, raw);
    while (raw_yaw_.size() > 2 && raw_yaw_.front().first < imu.t - 1.0) raw_yaw_.pop_front();
    const double corrected = frames::wrapAngle(raw + heading_offset_);
    const double h = imu.t - smooth_yaw_t_;
    if (!have_smooth_yaw_ || cfg_.heading_smoothing_s <= 0.0 || !(h > 0.0) || h > 0.5) {
      smooth_yaw_ = corrected;
    } else {
      // Euler yaw rate from the body rates (FRD): (q sin(roll) + r cos(roll)) / cos(pitch).
      const frames::Euler e = frames::matrixToEuler(imu.q_ned_frd.toRotationMatrix());
      const Eigen::Vector3d& w = imu.angular_velocity_frd;
      const double cp = std::cos(e.pitch);
      const double rate = cp > 0.1 ? (w.y() * std::sin(e.roll) + w.z() * std::cos(e.roll)) / cp : w.z();
      const double pred = smooth_yaw_ + (std::isfinite(rate) ? rate : 0.0) * h;
      smooth_yaw_ = frames::wrapAngle(pred + h / (cfg_.heading_smoothing_s + h) * frames::wrapAngle(corrected - pred));
    }
    have_smooth_yaw_ = true;
    smooth_yaw_t_ = imu.t;
    imu.q_ned_frd = Eigen::Quaterniond(Eigen::AngleAxisd(frames::wrapAngle(smooth_yaw_ - raw), Eigen::Vector3d::UnitZ())) * imu.q_ned_frd;
  }
  const Eigen::Vector3d a = accelNed(imu);
  attitudes_.emplace_back(imu.t, imu.q_ned_frd);
  while (!attitudes_.empty() && attitudes_.front().first < imu.t - cfg_.history_s - 0.1) attitudes_.pop_front();

  if (!initialized_) {
    initialize(imu.t);
    last_imu_t_ = imu.t;
    last_accel_ned_ = a;
    last_imu_ = imu;
    if (std::abs(imu.t - next_tick_) <= kEps) {
      makeOutput(next_tick_);
      ++counters_.ticks;
      next_tick_ += period_;
      r.tick = true;
    }
    return r;
  }
  const double t_prev = last_imu_t_;
  last_imu_t_ = imu.t;
  last_imu_ = imu;
  if (imu.t + kEps < next_tick_) {
    accel_integral_ += 0.5 * (last_accel_ned_ + a) * (imu.t - t_prev);
    last_accel_ned_ = a;
    return r;
  }
  // This sample reaches the tick (or several, after a gap): integrate up to the last grid
  // point it reaches, run one cycle there, keep the remainder for the next interval.
  const double t_tick = std::floor((imu.t + kEps) / period_) * period_;
  const double span = imu.t - t_prev;
  const double f = span > 0.0 ? std::min(1.0, std::max(0.0, (t_tick - t_prev) / span)) : 1.0;
  const Eigen::Vector3d a_tick = last_accel_ned_ + f * (a - last_accel_ned_);
  accel_integral_ += 0.5 * (last_accel_ned_ + a_tick) * (t_tick - t_prev);
  tick(t_tick);
  accel_integral_ = 0.5 * (a_tick + a) * (imu.t - t_tick);
  last_accel_ned_ = a;
  next_tick_ = t_tick + period_;
  r.tick = true;
  return r;
}

InputStatus StateEstimator::addBaro(double t, double pressure_pa) {
  if (!std::isfinite(t) || !std::isfinite(pressure_pa) || !(pressure_pa > 0.0)) {
    ++counters_.non_finite;
    return InputStatus::kRejectedNonFinite;
  }
  if (t == last_baro_t_) {
    ++counters_.non_positive_dt;
    return InputStatus::kRejectedNonPositiveDt;
  }
  if (t < last_baro_t_) {
    ++counters_.backwards;
    return InputStatus::kRejectedBackwards;
  }
  if (initialized_ && t <= t_last_tick_ - cfg_.history_s) {
    ++counters_.too_old;
    return InputStatus::kRejectedTooOld;
  }
  last_baro_t_ = t;
  ++counters_.baro;
  baro_ref_.addSample(pressure_pa);  // P0: mean of the first samples (at rest)
  Measurement m{Kind::kBaro, t};
  m.z = baroHeightNed(pressure_pa, baro_ref_.p0()) - cfg_.initial_height;  // eq. 13
  pending_.push_back(m);
  return InputStatus::kAccepted;
}

InputStatus StateEstimator::addFlow(const FlowSample& s) {
  if (!std::isfinite(s.t) || !s.velocity_frd.allFinite() || !s.covariance.allFinite() ||
      s.covariance(0, 0) < 0.0 || s.covariance(1, 1) < 0.0 || !std::isfinite(s.climb_frd) ||
      !std::isfinite(s.climb_var)) {
    ++counters_.non_finite;
    return InputStatus::kRejectedNonFinite;
  }
  if (s.t == last_flow_t_) {
    ++counters_.non_positive_dt;
    return InputStatus::kRejectedNonPositiveDt;
  }
  if (s.t < last_flow_t_) {
    ++counters_.backwards;
    return InputStatus::kRejectedBackwards;
  }
  if (initialized_ && s.t <= t_last_tick_ - cfg_.history_s) {
    ++counters_.too_old;
    return InputStatus::kRejectedTooOld;
  }
  last_flow_t_ = s.t;
  ++counters_.flow;
  Measurement m{Kind::kFlow, s.t};
  m.v = s.velocity_frd;
  const bool has_cov = cfg_.use_flow_covariance && s.covariance(0, 0) > 0.0 && s.covariance(1, 1) > 0.0;
  m.cov = has_cov ? s.covariance : Eigen::Matrix2d::Identity() * cfg_.flow_sigma_mps * cfg_.flow_sigma_mps;
  pending_.push_back(m);
  // Only with a second height source (the laser/flow height, a range: the baro offset estimated).
  // With the baro the one height source, its errors must reach the health checks (a baro step
  // is the height-jump failsafe's, fault_baro_step_flow_baro.test), not an offset.
  if (cfg_.use_flow_climb && offset_on_ && s.climb_var > 0.0) {
    const double speed = s.velocity_frd.norm();
    // Faster than climb_max_speed_mps only where no other height came for climb_cruise_after_s:
    // the mount's leak is smaller than the baro's errors there (doors, the rotor wash).
    const double last_height = std::max(last_scale_height_t_, last_range_ok_t_);
    const bool cruise_ok = cfg_.climb_cruise_after_s > 0.0 && s.t - last_height > cfg_.climb_cruise_after_s;
    if (cfg_.climb_leak_tau_s > 0.0) calibrateClimbLeak(s, s.t - last_height < 1.0 && speed > cfg_.climb_max_speed_mps);
    if ((speed > cfg_.climb_max_speed_mps && !cruise_ok) || std::abs(s.climb_frd) > cfg_.climb_max_rate_mps) {
      ++counters_.climb_skipped_moving;
    } else {
      Measurement c{Kind::kClimb, s.t};
      c.z = s.climb_frd - climb_leak_.dot(s.velocity_frd);
      const double leak = cfg_.climb_mount_sigma_rad * speed;
      c.var = std::max(s.climb_var, cfg_.climb_min_sigma_mps * cfg_.climb_min_sigma_mps) + leak * leak;
      c.v = m.v;
      c.cov = m.cov;
      c.h_used = publishedHeightAt(s.t);
      pending_.push_back(c);
      ++counters_.climb;
    }
  }
  if (laserActive() && cfg_.laser_flow_height) {
    // The flow's horizontal displacement in NED, each velocity held over the interval before its stamp.
    const Eigen::Vector2d v = attitudeAt(s.t).topLeftCorner<2, 2>() * s.velocity_frd;
    if (!flow_path_.empty() && s.t - flow_path_.back().first <= 0.2)
      flow_path_.emplace_back(s.t, flow_path_.back().second + v * (s.t - flow_path_.back().first));
    else
      flow_path_.assign(1, {s.t, Eigen::Vector2d::Zero()});  // start (again): nothing spans the gap
    while (flow_path_.size() > 2 && flow_path_.front().first < s.t - 3.0 * cfg_.scale_window_s - 1.0)
      flow_path_.pop_front();
    scaleFromWindows();
  }
  return InputStatus::kAccepted;
}

namespace {
double wrapPi(double a) {
  a = std::fmod(a + M_PI, 2.0 * M_PI);
  if (a <= 0.0) a += 2.0 * M_PI;
  return a - M_PI;
}
}  // namespace

double StateEstimator::rawYawAt(double t) const {
  if (raw_yaw_.empty()) return 0.0;
  auto it = std::lower_bound(raw_yaw_.begin(), raw_yaw_.end(), t,
                             [](const std::pair<double, double>& a, double v) { return a.first < v; });
  if (it == raw_yaw_.begin()) return it->second;
  if (it == raw_yaw_.end()) return raw_yaw_.back().second;
  const auto& a = *(it - 1);
  const double f = (t - a.first) / (it->first - a.first);
  return wrapPi(a.second + f * wrapPi(it->second - a.second));
}

double StateEstimator::rawYawFit(double t) const {
  // A line through the AHRS yaws of the last 0.3 s, at t: its white noise averaged, a steady
  // turn followed.
  double n = 0.0, st = 0.0, sy = 0.0, stt = 0.0, sty = 0.0;
  const double ref = rawYawAt(t);
  for (const auto& r : raw_yaw_) {
    if (r.first < t - 0.3 || r.first > t + 0.05) continue;
    const double x = r.first - t, y = wrapPi(r.second - ref);
    n += 1.0;
    st += x;
    sy += y;
    stt += x * x;
    sty += x * y;
  }
  if (n < 5.0) return ref;
  const double den = n * stt - st * st;
  const double a = den > 1e-12 ? (sy * stt - st * sty) / den : sy / n;  // intercept at t
  return wrapPi(ref + a);
}

InputStatus StateEstimator::addLaser(const LaserSample& s) {
  if (!std::isfinite(s.t) || !s.velocity_flu.allFinite() || !s.covariance.allFinite() || !std::isfinite(s.yaw_enu) ||
      !std::isfinite(s.dt) || s.covariance(0, 0) < 0.0 || s.covariance(1, 1) < 0.0) {
    ++counters_.non_finite;
    return InputStatus::kRejectedNonFinite;
  }
  if (have_laser_ && s.t == last_laser_.t) {
    ++counters_.non_positive_dt;
    return InputStatus::kRejectedNonPositiveDt;
  }
  if (have_laser_ && s.t < last_laser_.t) {
    ++counters_.backwards;
    return InputStatus::kRejectedBackwards;
  }
  ++counters_.laser;
  if (!laserActive() || !initialized_) return InputStatus::kAccepted;  // the paper's filter: no laser
  if (s.t <= t_last_tick_ - cfg_.history_s) {
    ++counters_.too_old;
    return InputStatus::kRejectedTooOld;
  }
  const double raw = rawYawAt(s.t);
  if (!have_laser_ || s.t - last_laser_.t > cfg_.laser_max_gap_s) {
    // First sample or after a gap: the laser heading starts again from the corrected heading
    // (no jump); the increment spans the gap and is not used.
    if (have_laser_) ++counters_.laser_gaps;
    laser_heading_ = wrapPi(rawYawFit(s.t) + heading_offset_);
    if (!have_laser_) {
      heading_t_ = s.t;
      heading_init_t0_ = s.t;  // the laser heading's start is refined over heading_init_s
      heading_init_sum_ = 0.0;
      heading_init_n_ = 0;
    }
    have_laser_ = true;
    last_laser_ = s;
    laser_window_.assign(1, s);
    if (s.has_position) anchorLaser(s);
    if (cfg_.laser_flow_height) enableBaroOffset();  // the laser/flow height will observe it
    return InputStatus::kAccepted;
  }
  const double dt = s.dt > 0.0 ? s.dt : s.t - last_laser_.t;
  // This scan's own match covariance in the odometry frame: half its increment's (two matches).
  const Eigen::Matrix2d Ry = Eigen::Rotation2Dd(s.yaw_enu).toRotationMatrix();
  const Eigen::Matrix2d match_cov = 0.5 * (dt * dt) * Ry * s.covariance * Ry.transpose();
  // Heading: the laser's yaw change (ENU, counter-clockwise) is minus the NED one.
  laser_heading_ = wrapPi(laser_heading_ - wrapPi(s.yaw_enu - last_laser_.yaw_enu));
  heading_var_ += cfg_.heading_drift_sigma * cfg_.heading_drift_sigma * std::max(0.0, s.t - heading_t_);
  heading_t_ = s.t;
  const double nu = wrapPi(laser_heading_ - raw - heading_offset_);
  const double S = heading_var_ + cfg_.heading_meas_sigma * cfg_.heading_meas_sigma;
  if (heading_init_n_ >= 0) {
    // The first heading_init_s: the laser heading started from one noisy AHRS yaw; its error is
    // the mean of laser - AHRS over them (the AHRS drift is negligible that soon). Take it out
    // of the laser heading and the anchor's (a frame turned by the first sample's noise).
    heading_init_sum_ += nu;
    ++heading_init_n_;
    if (s.t - heading_init_t0_ >= cfg_.heading_init_s) {
      const double e0 = heading_init_sum_ / heading_init_n_;
      laser_heading_ = wrapPi(laser_heading_ - e0);
      anchor_heading_ = wrapPi(anchor_heading_ - e0);
      heading_init_n_ = -1;  // done
    }
  } else if (std::abs(nu) > cfg_.heading_gate_rad && nu * nu > 16.0 * S) {
    // Either the AHRS yaw is off for a moment (in a turn) or a match turned the laser heading:
    // skip; if it lasts 2 s, the laser heading restarts from the corrected one.
    ++counters_.heading_rejections;
    if (++heading_gated_ >= 80) {
      laser_heading_ = wrapPi(raw + heading_offset_);
      heading_gated_ = 0;
      reanchor_ = true;  // the laser's positions were turned with it
    }
  } else {
    heading_gated_ = 0;
    const double K = heading_var_ / S;
    heading_offset_ = wrapPi(heading_offset_ + K * nu);
    heading_var_ *= (1.0 - K);
  }
  const Eigen::Matrix2d flip = Eigen::Vector2d(1.0, -1.0).asDiagonal();
  const Eigen::Matrix2d floor_cov = Eigen::Matrix2d::Identity() * cfg_.laser_min_sigma_mps * cfg_.laser_min_sigma_mps;
  if (s.has_position && cfg_.laser_position) {
    // The chain's covariance since the anchor; an axis weaker than laser_weak_sigma_m (a
    // corridor the scans slid along) carries nothing: 40 such positions a second, each fused as
    // if independent, would pull the state along the chain's error (they share it).
    const Eigen::Matrix2d rel = relativeCovariance(anchor_laser_, anchor_match_cov_, s);
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(rel);
    const double weak2 = cfg_.laser_weak_sigma_m * cfg_.laser_weak_sigma_m;
    const bool weak = cfg_.laser_weak_sigma_m > 0.0 && es.eigenvalues()(1) > weak2;
    const bool match_weak = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(match_cov).eigenvalues()(1) > weak2;
    if (reanchor_ || (weak && !match_weak)) {
      // A persistent disagreement, or a good match after a weak stretch: start again from the
      // estimate (not forced), so that the positions from here measure the motion again.
      if (!reanchor_) ++counters_.laser_weak_reanchors;
      reanchor_ = false;
      anchorLaser(s);
      anchor_match_cov_ = scale_start_match_cov_ = match_cov;
    } else {
      Measurement m{Kind::kLaserPosition, s.t};
      const Eigen::Vector2d d = laserDisplacementNed(s);
      m.v = anchor_p_ + d;
      // A floor for what the match covariance does not see (mount, calibration). The anchor
      // heading's error is not in it: it turns the whole frame, as it turns the flow's
      // velocities (both use that heading).
      Eigen::Vector2d ev = es.eigenvalues();
      if (weak) {
        ev(1) = kNoInformationVar;
        ++counters_.laser_weak_positions;
      }
      const Eigen::Matrix2d T = laserToNed();
      const double f = cfg_.laser_position_min_sigma_m;
      m.cov = T * es.eigenvectors() * ev.asDiagonal() * es.eigenvectors().transpose() * T.transpose() +
              Eigen::Matrix2d::Identity() * f * f;
      m.step_cov = 2.0 * (T * match_cov * T.transpose() + Eigen::Matrix2d::Identity() * f * f);
      pending_.push_back(m);
    }
    if (cfg_.laser_flow_height && have_scale_start_ && s.t - scale_start_.t >= cfg_.scale_window_s) {
      const Eigen::Matrix2d T = laserToNed();
      scale_windows_.push_back({scale_start_.t, s.t, T * (s.position - scale_start_.position),
                                T * relativeCovariance(scale_start_, scale_start_match_cov_, s) * T.transpose()});
      scale_start_ = s;
      scale_start_match_cov_ = match_cov;
      scaleFromWindows();
    }
  } else if (!s.has_position) {
    // Per-scan velocity (FLU -> FRD), stamped at the middle of its interval.
    Measurement m{Kind::kLaser, s.t - 0.5 * dt};
    m.v = Eigen::Vector2d(s.velocity_flu.x(), -s.velocity_flu.y());
    m.cov = flip * s.covariance * flip + floor_cov;
    pending_.push_back(m);
  } else {
    laser_window_.push_back(s);
    const LaserSample& a = laser_window_.front();
    const double span = s.t - a.t;
    if (span >= cfg_.laser_window_s) {
      // Mean velocity over the window in the laser frame of the scan nearest its middle.
      const double tm = 0.5 * (a.t + s.t);
      const LaserSample* mid = &a;
      for (const LaserSample& w : laser_window_)
        if (std::abs(w.t - tm) < std::abs(mid->t - tm)) mid = &w;
      const double c = std::cos(mid->yaw_enu), sn = std::sin(mid->yaw_enu);
      const Eigen::Vector2d dp = s.position - a.position;
      const Eigen::Vector2d v_flu(( c * dp.x() + sn * dp.y()) / span, (-sn * dp.x() + c * dp.y()) / span);
      Measurement m{Kind::kLaser, mid->t};
      m.v = Eigen::Vector2d(v_flu.x(), -v_flu.y());
      // Two match errors over the span: the per-scan velocity covariance scaled by (dt / span)^2.
      m.cov = flip * s.covariance * flip * (dt * dt) / (span * span) + floor_cov;
      pending_.push_back(m);
      laser_window_.assign(1, s);
    }
  }
  last_laser_ = s;
  return InputStatus::kAccepted;
}

Eigen::Matrix2d StateEstimator::laserToNed() const {
  // Laser odometry frame -> the laser at the anchor (FLU) -> FRD -> NED by the corrected heading.
  const Eigen::Matrix2d to_anchor = Eigen::Rotation2Dd(-anchor_laser_.yaw_enu).toRotationMatrix();
  const Eigen::Matrix2d flip = Eigen::Vector2d(1.0, -1.0).asDiagonal();
  return Eigen::Rotation2Dd(anchor_heading_).toRotationMatrix() * flip * to_anchor;
}

Eigen::Matrix2d StateEstimator::relativeCovariance(const LaserSample& a, const Eigen::Matrix2d& a_match,
                                                   const LaserSample& b) {
  // Var(p_b - p_a), both chained over keyframes: the chain's growth from a to b and a's own
  // match twice (it is in a's covariance, not in b's chain), so that two scans matched to one
  // keyframe still carry their matches' errors (in a corridor the scans slide along: metres).
  // A chain turned between the two is not exactly monotone: negative eigenvalues are clipped.
  const Eigen::Matrix2d rel = b.position_covariance - a.position_covariance + 2.0 * a_match;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(0.5 * (rel + rel.transpose()));
  return es.eigenvectors() * es.eigenvalues().cwiseMax(0.0).asDiagonal() * es.eigenvectors().transpose();
}

Eigen::Vector2d StateEstimator::laserDisplacementNed(const LaserSample& s) const {
  return laserToNed() * (s.position - anchor_laser_.position);
}

void StateEstimator::anchorLaser(const LaserSample& s) {
  anchor_laser_ = s;
  anchor_heading_ = laser_heading_;  // smooth (the laser's yaw chain), not one AHRS sample
  // The estimate at the scan's stamp (a few ms before the last tick).
  anchor_p_ = out_.position_ned.head<2>() + out_.velocity_ned.head<2>() * (s.t - out_.t);
  scale_start_ = s;
  have_scale_start_ = true;
  anchor_match_cov_ = scale_start_match_cov_ = Eigen::Matrix2d::Zero();  // the first scan: not known
  now_.laser_nu_count = 0;  // innovations against the old anchor
  ++counters_.laser_anchors;
}

Eigen::Vector2d StateEstimator::flowDisplacementAt(double t) const {
  auto it = std::lower_bound(flow_path_.begin(), flow_path_.end(), t,
                             [](const std::pair<double, Eigen::Vector2d>& a, double v) { return a.first < v; });
  if (it == flow_path_.begin()) return it->second;
  if (it == flow_path_.end()) return flow_path_.back().second;
  const auto& a = *(it - 1);
  const double f = (t - a.first) / (it->first - a.first);
  return a.second + f * (it->second - a.second);
}

double StateEstimator::publishedHeightAt(double t) const {
  // The published height nearest to t (the flow reads our odom at its image stamps); 0: none near.
  double best = 0.0, gap = 0.1;
  for (const auto& h : heights_)
    if (std::abs(h.first - t) < gap) {
      gap = std::abs(h.first - t);
      best = h.second;
    }
  return best;
}

void StateEstimator::scaleFromWindows() {
  while (!scale_windows_.empty()) {
    const ScaleWindow w = scale_windows_.front();
    if (flow_path_.empty() || flow_path_.back().first < w.t1) return;  // wait for the flow to reach its end
    scale_windows_.pop_front();
    if (flow_path_.front().first > w.t0) continue;  // the flow restarted inside the window
    laser_gated_t_.erase(std::remove_if(laser_gated_t_.begin(), laser_gated_t_.end(), [&](double t) { return t < w.t0 - 10.0; }),
                         laser_gated_t_.end());
    if (std::any_of(laser_gated_t_.begin(), laser_gated_t_.end(), [&](double t) { return t >= w.t0 && t <= w.t1 + 0.1; })) {
      ++counters_.scale_skipped_laser_gated;  // the laser left the estimate in it (a wrong match?)
      continue;
    }
    if (cfg_.scale_skip_with_range_s > 0.0 && w.t1 - last_range_ok_t_ <= cfg_.scale_skip_with_range_s) {
      ++counters_.scale_skipped_range;  // the range measures the height itself
      continue;
    }
    const Eigen::Vector2d dF = flowDisplacementAt(w.t1) - flowDisplacementAt(w.t0);
    const double n2 = dF.squaredNorm();
    if (n2 < cfg_.scale_min_distance_m * cfg_.scale_min_distance_m) continue;
    // The height the flow scaled its angular rate by: our published height over the window.
    double h_sum = 0.0;
    int h_n = 0;
    for (const auto& h : heights_)
      if (h.first >= w.t0 && h.first <= w.t1) {
        h_sum += h.second;
        ++h_n;
      }
    if (h_n == 0 || w.t1 <= t_last_tick_ - cfg_.history_s) continue;
    const double h_used = h_sum / h_n;
    // d_laser = k d_flow, k = true height / used height (least squares over the two axes).
    const double k = w.d_laser.dot(dF) / n2;
    if (!(k > 1.0 / 3.0 && k < 3.0)) continue;
    // Errors: the laser displacement (its floor sigma) and the flow's integrated white noise.
    // The match covariance along the flow's displacement decides whether the window is used
    // (a corridor the scans slide along: metres); it is not the variance, which it overstates
    // where the matches hold (corridor_loop: 0.3-0.7 m reported over 1 s, 0.01 m off the truth).
    const double sl = cfg_.laser_position_min_sigma_m;
    const double sf = cfg_.flow_sigma_mps * std::sqrt((w.t1 - w.t0) / 30.0);
    const double var_k = (sl * sl + k * k * sf * sf) / n2;
    const double var_l = dF.dot(w.cov_laser * dF) / n2;
    if (cfg_.scale_max_rel_sigma > 0.0 && var_l / n2 > cfg_.scale_max_rel_sigma * cfg_.scale_max_rel_sigma * k * k) {
      ++counters_.scale_skipped_weak;  // the laser does not see this motion
      continue;
    }
    flow_scale_ = k;
    last_scale_height_t_ = std::max(last_scale_height_t_, w.t1);
    ++counters_.scale_heights;
    enableBaroOffset();
    Measurement m{Kind::kHeight, w.t1};
    m.z = -k * h_used;
    m.var = std::max(h_used * h_used * var_k, cfg_.scale_height_min_sigma_m * cfg_.scale_height_min_sigma_m) +
            std::pow(cfg_.scale_height_rel_sigma * k * h_used, 2) +
            cfg_.scale_laser_sigma_fraction * cfg_.scale_laser_sigma_fraction * h_used * h_used * var_l / n2;
    pending_.push_back(m);
  }
}

void StateEstimator::calibrateClimbLeak(const FlowSample& s, bool learn) {
  // The flow's body z velocity minus the estimate's (at its stamp's attitude, the estimate now):
  // a mount off by theta leaks theta times the speed along the tilted axis into it.
  if (learn && initialized_) {
    const Eigen::Vector3d v_ned = now_.bias.state().segment<3>(3);
    const double r = s.climb_frd - (attitudeAt(s.t).transpose() * v_ned).z();
    const double dt = leak_t_ >= 0.0 ? std::clamp(s.t - leak_t_, 0.0, 0.1) : 0.0;
    const double lambda = std::exp(-dt / cfg_.climb_leak_tau_s);
    leak_uu_ = lambda * leak_uu_ + dt * s.velocity_frd * s.velocity_frd.transpose();
    leak_ur_ = lambda * leak_ur_ + dt * r * s.velocity_frd;
    leak_t_ = s.t;
  } else {
    leak_t_ = -1.0;  // the next learning sample starts a new interval
  }
  // Along each principal axis of the speeds seen, the least-squares leak once there is enough.
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(leak_uu_);
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  for (int i = 0; i < 2; ++i) {
    const double ev = es.eigenvalues()(i);
    if (ev >= cfg_.climb_leak_min_excitation)
      c += es.eigenvectors().col(i) * (es.eigenvectors().col(i).dot(leak_ur_) / ev);
  }
  climb_leak_ = c;
}

InputStatus StateEstimator::addRange(const RangeSample& s) {
  if (!std::isfinite(s.t) || !std::isfinite(s.range_m) || !std::isfinite(s.sigma_m) || !std::isfinite(s.offset_m)) {
    ++counters_.non_finite;
    return InputStatus::kRejectedNonFinite;
  }
  ++counters_.range;
  if (!cfg_.use_range || cfg_.filter != FilterType::kBias || !initialized_) return InputStatus::kAccepted;
  if (!(s.range_m >= s.min_range_m && s.range_m <= s.max_range_m)) {
    ++counters_.range_out_of_limits;  // no return, or too close: not a height
    return InputStatus::kAccepted;
  }
  if (s.t <= t_last_tick_ - cfg_.history_s) {
    ++counters_.too_old;
    return InputStatus::kRejectedTooOld;
  }
  // Along the body's down axis from offset_m below the body origin to the floor (NED z = 0).
  const double c = attitudeAt(s.t)(2, 2);
  if (c < 0.7) return InputStatus::kAccepted;  // tilted beyond 45 deg: the beam leaves the floor below
  enableBaroOffset();
  if (!range_seen_) {
    // The range observes the offset all the time: a random walk, which follows the temperature
    // drift (a Gauss-Markov offset would pull the height to it under a table, 8 s: 0.068 m).
    range_seen_ = true;
    applyBiasNoise();
  }
  Measurement m{Kind::kRange, s.t};
  m.z = -(s.range_m + s.offset_m) * c;
  const double sig = std::max(s.sigma_m, cfg_.range_min_sigma_m);
  m.var = sig * sig * c * c;
  pending_.push_back(m);
  return InputStatus::kAccepted;
}

Eigen::Matrix3d StateEstimator::attitudeAt(double t) const {
  if (attitudes_.empty()) return last_imu_.q_ned_frd.toRotationMatrix();
  // Nearest AHRS sample, slerp between the two around t.
  auto it = std::lower_bound(attitudes_.begin(), attitudes_.end(), t,
                             [](const std::pair<double, Eigen::Quaterniond>& a, double v) { return a.first < v; });
  if (it == attitudes_.begin()) return it->second.toRotationMatrix();
  if (it == attitudes_.end()) return attitudes_.back().second.toRotationMatrix();
  const auto& b = *it;
  const auto& a = *(it - 1);
  const double f = (t - a.first) / (b.first - a.first);
  return a.second.slerp(f, b.second).toRotationMatrix();
}

bool StateEstimator::predict(double dt, const Eigen::Vector3d& a, const Eigen::Matrix3d& r) {
  if (cfg_.filter == FilterType::kPaper) return now_.paper.predict(dt, a, r);
  return now_.bias.predict(dt, a, r);
}

void StateEstimator::setDecision(Measurement& m, Decision d) {
  auto adjust = [&](Decision x, int sign) {
    std::uint64_t unused = 0;
    std::uint64_t* gated = m.kind == Kind::kBaro    ? &counters_.baro_gate_rejections
                           : m.kind == Kind::kFlow  ? &counters_.flow_gate_rejections
                           : m.kind == Kind::kLaser || m.kind == Kind::kLaserPosition ? &counters_.laser_gate_rejections
                           : m.kind == Kind::kRange ? &counters_.range_gate_rejections
                           : m.kind == Kind::kClimb ? &counters_.climb_gate_rejections
                                                    : &counters_.scale_gate_rejections;
    std::uint64_t* forced = m.kind == Kind::kBaro    ? &counters_.baro_forced
                            : m.kind == Kind::kFlow  ? &counters_.flow_forced
                            : m.kind == Kind::kLaser ? &counters_.laser_forced
                            : m.kind == Kind::kRange ? &counters_.range_forced
                            : m.kind == Kind::kHeight ? &counters_.scale_forced
                                                     : &unused;
    if (x == Decision::kGated) *gated += sign;
    if (x == Decision::kForced) *forced += sign;
  };
  adjust(m.decision, -1);  // a re-run after a late measurement replaces the earlier decision
  adjust(d, +1);
  m.decision = d;
}

void StateEstimator::fuse(Measurement& m) {
  const bool paper = cfg_.filter == FilterType::kPaper;
  if (m.kind == Kind::kAtRest) {  // not gated, not in the innovation likelihood
    const double var = cfg_.at_rest_sigma_mps * cfg_.at_rest_sigma_mps;
    const UpdateStatus st = paper ? now_.paper.updateAtRest(var) : now_.bias.updateAtRest(var);
    setDecision(m, st == UpdateStatus::kAccepted ? Decision::kAccepted : Decision::kInvalid);
    return;
  }
  const Eigen::Vector3d p_est = paper ? now_.paper.position() : now_.bias.position();
  const Eigen::Vector3d v_est = paper ? now_.paper.velocity() : now_.bias.velocity();
  UpdateStatus st;
  if (m.kind == Kind::kClimb) {
    // NED climb rate: the attitude's third row on the flow's body velocity (x, y measured, z the
    // floor's expansion), all scaled by the height the flow used. Gated, never forced: a climb
    // rate off the state is the flow's (its scale), the baro and the laser still hold the state.
    const Eigen::Matrix3d& R = m.r_ned_frd;
    const Eigen::RowVector2d r = R.block<1, 2>(2, 0);
    const double w = r.dot(m.v) + R(2, 2) * m.z;
    const double var = R(2, 2) * R(2, 2) * m.var + r * m.cov * r.transpose();
    const double gate = cfg_.climb_gate_chi2;
    st = now_.bias.updateClimb(w, m.h_used, var, gate, false);
    finishFuse(m, st, gate);
    return;
  }
  if (m.kind == Kind::kHeight || m.kind == Kind::kRange || m.kind == Kind::kLaserPosition) {
    // Laser/flow heights, ranges and laser positions: gated, forced only when several in a row
    // agree (ranges: and no table came under the beam).
    const double gate = m.kind == Kind::kHeight ? cfg_.scale_gate_chi2
                        : m.kind == Kind::kRange ? cfg_.range_gate_chi2
                                                 : cfg_.laser_gate_chi2;
    if (m.kind == Kind::kLaserPosition)
      st = now_.bias.updatePosition(m.v, m.cov, gate, false);
    else
      st = paper ? now_.paper.updateHeight(m.z, m.var, gate, false) : now_.bias.updateHeight(m.z, m.var, gate, false);
    if (m.kind == Kind::kRange) {
      // A step in the range itself (beyond the climb since the previous one): something came
      // under the beam; until a range is accepted again, gated ones are not forced.
      // The first range is taken as seeing the floor.
      const double climb = std::abs(v_est.z()) * std::max(0.0, m.t - now_.range_t);
      if (!now_.have_range) now_.range_chain = true;
      else if (std::abs(m.z - now_.range_z) > cfg_.range_step_m + climb) now_.range_chain = false;
      now_.have_range = true;
      now_.range_z = m.z;
      now_.range_t = m.t;
      if (st == UpdateStatus::kRejectedGate) {
        const double nu = m.z - p_est.z();
        // A range longer than the state's height can not be furniture under the beam: the state
        // is too low whether the range stepped or not; a shorter one only if it never stepped.
        const bool state_wrong = now_.range_chain || nu < 0.0;
        const int streak = now_.range.add(nu, m.var, gate, state_wrong);
        if (cfg_.range_force_after > 0 && state_wrong && streak >= cfg_.range_force_after) {
          // The range ran on without a step (or reads longer) while the state's height left it.
          st = now_.bias.updateHeight(m.z, m.var, gate, true);
          now_.range.reset();
        }
      } else if (st == UpdateStatus::kAccepted) {
        now_.range.reset();
        now_.range_chain = true;
      }
      if (st == UpdateStatus::kAccepted || st == UpdateStatus::kForced) last_range_ok_t_ = std::max(last_range_ok_t_, m.t);
    }
    if (m.kind == Kind::kHeight && st == UpdateStatus::kRejectedGate) {
      // scale_force_after laser/flow heights in a row that agree with each other: the state's
      // height is what is wrong (the baro alone held it); fuse, widened. Fewer: a stretch of
      // wrong matches (a corridor the scans slide along) gives a few such windows.
      const int streak = now_.height.add(m.z - p_est.z(), m.var, gate);
      if (cfg_.scale_force_after > 0 && streak >= cfg_.scale_force_after) {
        st = now_.bias.updateHeight(m.z, m.var, gate, true);
        now_.height.reset();
      }
    } else if (m.kind == Kind::kHeight) {
      now_.height.reset();
    }
    // Does this laser position's innovation differ from the previous one's (accepted or not)
    // beyond the gate on 2 R? A jump in the chain, not a steady offset from the flow's scale.
    bool laser_jump = false;
    Eigen::Vector2d nu = Eigen::Vector2d::Zero();
    if (m.kind == Kind::kLaserPosition) {
      nu = m.v - p_est.head<2>();
      const Eigen::Vector2d d = nu - now_.laser_position_nu;
      laser_jump = !now_.have_laser_position_nu || d.dot((2.0 * m.cov).ldlt().solve(d)) > gate;
      // A slide over a few scans: beyond the gate from any recent innovation, on two matches and
      // the floor (the flow's scale moves the state off the laser by centimetres per second).
      const auto step = m.step_cov.ldlt();
      auto& ring = now_.laser_nu_ring;
      for (int k = 1; k <= now_.laser_nu_count && !laser_jump; ++k) {
        const auto& e = ring[(now_.laser_nu_head - k + int(ring.size())) % int(ring.size())];
        if (m.t - e.first > cfg_.laser_jump_window_s) break;
        laser_jump = (nu - e.second).dot(step.solve(nu - e.second)) > gate;
      }
      ring[now_.laser_nu_head] = {m.t, nu};
      now_.laser_nu_head = (now_.laser_nu_head + 1) % int(ring.size());
      now_.laser_nu_count = std::min(now_.laser_nu_count + 1, int(ring.size()));
      now_.laser_position_nu = nu;
      now_.have_laser_position_nu = true;
    }
    if (m.kind == Kind::kLaserPosition && st == UpdateStatus::kRejectedGate) {
      // Gated innovations that agree with the one before (the previous position gated too, and
      // no jump from it): the state has drifted from the laser (the flow's scale; small, as the
      // laser holds it): fuse, widened. Large ones: a jump in the laser's chain (a wrong match);
      // after laser_reanchor_rejections of them, start again from the estimate.
      const bool agrees = now_.laser_position_rejections > 0 && !laser_jump;
      // A jump: the laser's displacement about here is suspect, no scale from it. A steady
      // offset is the flow's scale pulling the state off the laser: what the scale corrects.
      if (laser_jump || !cfg_.scale_steady_laser_offset) laser_gated_t_.push_back(m.t);
      if (now_.laser_position_rejections == 0) now_.laser_streak_jumped = false;
      if (laser_jump && cfg_.laser_jump_window_s > 0.0) now_.laser_streak_jumped = true;
      // A streak with a jump in it is the chain's step (a match that slid), not the state's
      // drift: not forced; the chain starts again from the estimate once it holds the step.
      if (agrees && !now_.laser_streak_jumped && nu.norm() <= cfg_.laser_force_max_m) {
        st = now_.bias.updatePosition(m.v, m.cov, gate, true);
        now_.laser_position_rejections = 0;
        ++counters_.laser_position_forced;
      } else if (++now_.laser_position_rejections >= cfg_.laser_reanchor_rejections && cfg_.laser_reanchor_rejections > 0) {
        reanchor_ = true;
        now_.laser_position_rejections = 0;
      } else if (now_.laser_streak_jumped && agrees && cfg_.laser_jump_reanchor_rejections > 0 &&
                 now_.laser_position_rejections >= cfg_.laser_jump_reanchor_rejections) {
        reanchor_ = true;
        now_.laser_position_rejections = 0;
        ++counters_.laser_jump_reanchors;
      }
    } else if (m.kind == Kind::kLaserPosition) {
      now_.laser_position_rejections = 0;
    }
    finishFuse(m, st, gate);
    return;
  }
  const bool baro = m.kind == Kind::kBaro;
  const bool laser = m.kind == Kind::kLaser;
  int& rejections = baro ? now_.baro_rejections : laser ? now_.laser_rejections : now_.flow_rejections;
  int& agreeing = baro ? now_.baro_agreeing : laser ? now_.laser_agreeing : now_.flow_agreeing;
  const double gate = baro ? cfg_.baro_gate_chi2 : laser ? cfg_.laser_gate_chi2 : cfg_.flow_gate_chi2;
  Eigen::Vector2d& last_nu = laser ? now_.laser_nu : now_.flow_nu;
  if (baro) {
    const double var = cfg_.baro_sigma_m * cfg_.baro_sigma_m;
    // Does this innovation agree with the last gated one (difference within the gate on 2 R)?
    const double nu = m.z - p_est.z() - (paper ? 0.0 : now_.bias.baroOffset());
    const bool agrees = rejections > 0 && (nu - now_.baro_nu) * (nu - now_.baro_nu) / (2.0 * var) <= gate;
    const bool force = (cfg_.max_consecutive_rejections > 0 && rejections >= cfg_.max_consecutive_rejections) ||
                       (cfg_.consistent_rejections > 1 && agrees && agreeing + 2 >= cfg_.consistent_rejections);
    st = paper ? now_.paper.updateBaro(m.z, var, gate, force) : now_.bias.updateBaro(m.z, var, gate, force);
    if (st == UpdateStatus::kRejectedGate) {
      agreeing = agrees ? agreeing + 1 : 0;
      now_.baro_nu = nu;
    }
  } else {
    // Body to NED with the attitude at the stamp; the body z velocity (not measured by the
    // flow) is taken from the filter's own estimate.
    const Eigen::Matrix3d& R = m.r_ned_frd;
    const double w_body = R.col(2).dot(v_est);
    Eigen::Vector2d uv = R.topLeftCorner<2, 2>() * m.v + R.block<2, 1>(0, 2) * w_body;
    Eigen::Matrix2d J = R.topLeftCorner<2, 2>();
    if (laser) {
      // The laser velocity is in the levelled frame: only the heading rotates it to NED.
      const double yaw = frames::matrixYaw(R), c = std::cos(yaw), sn = std::sin(yaw);
      J << c, -sn, sn, c;
      uv = J * m.v;
    }
    Eigen::Matrix2d cov = J * m.cov * J.transpose();
    if (!laser && !paper && offset_on_) {
      // The flow scales its angular rate by our height: its velocity error along the motion is
      // v * (height error / height). Only with a second height source (before it, and in the
      // paper's filter, R stays as the first rounds identified it).
      const double h = std::max(0.3, -p_est.z());
      cov += uv * uv.transpose() * (now_.bias.covariance()(2, 2) / (h * h));
    }
    const Eigen::Vector2d nu = uv - v_est.head<2>();
    const Eigen::Vector2d d = nu - last_nu;
    const bool agrees = rejections > 0 && d.dot((2.0 * cov).ldlt().solve(d)) <= gate;
    const bool force = (cfg_.max_consecutive_rejections > 0 && rejections >= cfg_.max_consecutive_rejections) ||
                       (cfg_.consistent_rejections > 1 && agrees && agreeing + 2 >= cfg_.consistent_rejections);
    st = paper ? now_.paper.updateVelocity(uv, cov, gate, force) : now_.bias.updateVelocity(uv, cov, gate, force);
    if (st == UpdateStatus::kRejectedGate) {
      agreeing = agrees ? agreeing + 1 : 0;
      last_nu = nu;
    }
  }
  if (st != UpdateStatus::kRejectedGate) agreeing = 0;
  switch (st) {
    case UpdateStatus::kAccepted:
    case UpdateStatus::kForced:
      rejections = 0;
      break;
    case UpdateStatus::kRejectedGate:
      ++rejections;
      break;
    case UpdateStatus::kRejectedInvalid:
      break;
  }
  finishFuse(m, st, gate);
}

void StateEstimator::finishFuse(Measurement& m, UpdateStatus st, double gate) {
  // Innovation likelihood of this measurement (replaced on a re-run).
  if (m.in_nll) {
    nll_ -= m.nll;
    --nll_count_;
    m.in_nll = false;
  }
  // Truncated at the gate (a gated outlier costs the gate value), so outliers do not steer Q.
  if (st == UpdateStatus::kAccepted || st == UpdateStatus::kRejectedGate) {
    const double d2 = cfg_.filter == FilterType::kPaper ? now_.paper.lastMahalanobis2() : now_.bias.lastMahalanobis2();
    const double ld = cfg_.filter == FilterType::kPaper ? now_.paper.lastLogDetS() : now_.bias.lastLogDetS();
    m.nll = (gate > 0.0 ? std::min(d2, gate) : d2) + ld;
    m.in_nll = true;
    nll_ += m.nll;
    ++nll_count_;
  }
  switch (st) {
    case UpdateStatus::kAccepted:
      setDecision(m, Decision::kAccepted);
      break;
    case UpdateStatus::kForced:
      setDecision(m, Decision::kForced);
      break;
    case UpdateStatus::kRejectedGate:
      setDecision(m, Decision::kGated);
      break;
    case UpdateStatus::kRejectedInvalid:
      setDecision(m, Decision::kInvalid);
      break;
  }
}

bool StateEstimator::runInterval(Interval& iv) {
  iv.start = now_;
  double t = iv.t0;
  for (Measurement& m : iv.meas) {
    if (m.t > t) predict(m.t - t, iv.accel_ned, iv.r_ned_frd);  // predict only up to the stamp
    t = std::max(t, m.t);
    fuse(m);
  }
  if (iv.t1 > t) predict(iv.t1 - t, iv.accel_ned, iv.r_ned_frd);
  // The floor: the body is never lower than its standing height (one-sided, bias filter), and
  // there the floor has stopped it: z = -floor_height and w = 0 (z alone would hand its
  // correction to w through their correlation: the estimate rose 0.37 m off the floor after a
  // touchdown, hall seed 1).
  // Not with the baro the one height source: a baro read too low would be hidden at the floor.
  if (cfg_.use_floor && offset_on_ && cfg_.filter == FilterType::kBias &&
      -now_.bias.position().z() < cfg_.floor_height_m) {
    now_.bias.updateHeight(-cfg_.floor_height_m, cfg_.floor_sigma_m * cfg_.floor_sigma_m, 0.0, false);
    now_.bias.updateClimb(0.0, 0.0, cfg_.floor_sigma_mps * cfg_.floor_sigma_mps, 0.0, false);
    return true;
  }
  return false;
}

void StateEstimator::tick(double t_tick) {
  Interval iv;
  iv.t0 = t_last_tick_;
  iv.t1 = t_tick;
  const double span = t_tick - t_last_tick_;
  iv.accel_ned = span > 0.0 ? Eigen::Vector3d(accel_integral_ / span) : last_accel_ned_;
  iv.r_ned_frd = last_imu_.q_ned_frd.toRotationMatrix();
  iv.start = now_;
  history_.push_back(iv);

  if (at_rest_ && cfg_.at_rest_sigma_mps > 0.0) {  // at the end of this interval
    pending_.push_back(Measurement{Kind::kAtRest, t_tick});
    ++counters_.at_rest_updates;
  }
  // File the buffered measurements that are due into their intervals (stamp order).
  std::size_t first = history_.size() - 1;
  std::vector<Measurement> keep;
  std::sort(pending_.begin(), pending_.end(), [](const Measurement& a, const Measurement& b) { return a.t < b.t; });
  for (Measurement& m : pending_) {
    if (m.t > t_tick + kEps) {
      keep.push_back(m);
      continue;
    }
    if (m.t < t_start_ - kEps || (m.t <= history_.front().t0 - kEps && history_.size() > 1)) {
      ++counters_.too_old;
      continue;
    }
    std::size_t i = history_.size() - 1;
    while (i > 0 && m.t <= history_[i].t0 + kEps) --i;
    if (m.kind == Kind::kFlow || m.kind == Kind::kLaser || m.kind == Kind::kClimb) m.r_ned_frd = attitudeAt(m.t);
    auto& v = history_[i].meas;
    v.insert(std::upper_bound(v.begin(), v.end(), m, [](const Measurement& a, const Measurement& b) { return a.t < b.t; }),
             m);
    first = std::min(first, i);
  }
  pending_.swap(keep);

  // Roll back to the earliest interval that changed and re-run to the present.
  now_ = history_[first].start;
  bool on_floor = false;
  for (std::size_t i = first; i < history_.size(); ++i) on_floor = runInterval(history_[i]);
  if (on_floor) ++counters_.floor_constraints;
  t_last_tick_ = t_tick;
  while (history_.size() > 1 && history_.front().t1 < t_tick - cfg_.history_s) history_.pop_front();
  makeOutput(t_tick);
  ++counters_.ticks;
}

void StateEstimator::makeOutput(double t) {
  out_.t = t;
  if (cfg_.filter == FilterType::kPaper) {
    const auto& f = now_.paper;
    out_.position_ned = f.position();
    out_.velocity_ned = f.velocity();
    out_.bias_frd.setZero();
    out_.position_covariance = f.covariance().block<3, 3>(0, 0);
    out_.velocity_covariance = f.covariance().block<3, 3>(3, 3);
  } else {
    const auto& f = now_.bias;
    out_.position_ned = f.position();
    out_.velocity_ned = f.velocity();
    out_.bias_frd = f.bias();
    out_.position_covariance = f.covariance().block<3, 3>(0, 0);
    out_.velocity_covariance = f.covariance().block<3, 3>(3, 3);
  }
  out_.q_ned_frd = last_imu_.q_ned_frd;
  out_.angular_velocity_frd = last_imu_.angular_velocity_frd;
  out_.heading_offset = heading_offset_;
  out_.heading_variance = heading_var_;
  out_.flow_scale = flow_scale_;
  out_.baro_offset = now_.bias.baroOffset();
  out_.baro_offset_variance = now_.bias.covariance()(9, 9);
  out_.climb_leak = climb_leak_;
  if (laserActive() || cfg_.use_flow_climb) {
    heights_.emplace_back(t, -out_.position_ned.z());
    while (heights_.size() > 2 && heights_.front().first < t - 1.0) heights_.pop_front();
  }
}

}  // namespace estimator
}  // namespace uav_indoor_nav
