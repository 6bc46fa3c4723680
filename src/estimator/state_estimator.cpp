#include "uav_indoor_nav/estimator/state_estimator.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace uav_indoor_nav {
namespace estimator {

namespace {
constexpr double kEps = 1e-6;  // [s] stamp tolerance on the tick grid
constexpr double kInf = std::numeric_limits<double>::infinity();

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
  now_.bias.setProcessNoise(cfg_.bias_noise);
  for (Interval& iv : history_) {
    iv.start.paper.setProcessNoise(cfg_.paper_noise);
    iv.start.bias.setProcessNoise(cfg_.bias_noise);
  }
  if (restart) reset();
}

void StateEstimator::reset() {
  baro_ref_ = BaroReference(static_cast<std::size_t>(std::max(1, cfg_.baro_init_samples)));
  if (cfg_.p0_pa > 0.0) baro_ref_.setP0(cfg_.p0_pa);
  history_.clear();
  pending_.clear();
  attitudes_.clear();
  initialized_ = false;
  accel_integral_.setZero();
  last_imu_t_ = last_baro_t_ = last_flow_t_ = -kInf;
  now_ = Snapshot{};
  initFilter(now_.paper, cfg_, cfg_.paper_noise, -cfg_.initial_height);
  initFilter(now_.bias, cfg_, cfg_.bias_noise, -cfg_.initial_height);
  out_ = EstimatorOutput{};
  nll_ = 0.0;
  nll_count_ = 0;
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
  if (!std::isfinite(s.t) || !s.q_ned_frd.coeffs().allFinite() || !s.specific_force_frd.allFinite() ||
      !s.angular_velocity_frd.allFinite() || s.q_ned_frd.norm() < 0.5) {
    ++counters_.non_finite;
    r.status = InputStatus::kRejectedNonFinite;
    return r;
  }
  if (initialized_) {
    const double dt = s.t - last_imu_t_;
    if (dt < -cfg_.time_jump_reset_s || dt > cfg_.max_gap_s) {
      // A bag played in a loop (or a long dropout): start again cleanly from this sample.
      reset();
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
    }
  }
  ImuSample imu = s;
  imu.q_ned_frd.normalize();
  ++counters_.imu;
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
      s.covariance(0, 0) < 0.0 || s.covariance(1, 1) < 0.0) {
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
    std::uint64_t* gated = m.kind == Kind::kBaro ? &counters_.baro_gate_rejections : &counters_.flow_gate_rejections;
    std::uint64_t* forced = m.kind == Kind::kBaro ? &counters_.baro_forced : &counters_.flow_forced;
    if (x == Decision::kGated) *gated += sign;
    if (x == Decision::kForced) *forced += sign;
  };
  adjust(m.decision, -1);  // a re-run after a late measurement replaces the earlier decision
  adjust(d, +1);
  m.decision = d;
}

void StateEstimator::fuse(Measurement& m) {
  const bool baro = m.kind == Kind::kBaro;
  int& rejections = baro ? now_.baro_rejections : now_.flow_rejections;
  int& agreeing = baro ? now_.baro_agreeing : now_.flow_agreeing;
  const double gate = baro ? cfg_.baro_gate_chi2 : cfg_.flow_gate_chi2;
  const bool paper = cfg_.filter == FilterType::kPaper;
  const Eigen::Vector3d p_est = paper ? now_.paper.position() : now_.bias.position();
  const Eigen::Vector3d v_est = paper ? now_.paper.velocity() : now_.bias.velocity();
  UpdateStatus st;
  if (baro) {
    const double var = cfg_.baro_sigma_m * cfg_.baro_sigma_m;
    // Does this innovation agree with the last gated one (difference within the gate on 2 R)?
    const double nu = m.z - p_est.z();
    const bool agrees = rejections > 0 && (nu - now_.baro_nu) * (nu - now_.baro_nu) / (2.0 * var) <= gate;
    const bool force = (cfg_.max_consecutive_rejections > 0 && rejections >= cfg_.max_consecutive_rejections) ||
                       (cfg_.consistent_rejections > 1 && agrees && agreeing + 2 >= cfg_.consistent_rejections);
    st = paper ? now_.paper.updateHeight(m.z, var, gate, force) : now_.bias.updateHeight(m.z, var, gate, force);
    if (st == UpdateStatus::kRejectedGate) {
      agreeing = agrees ? agreeing + 1 : 0;
      now_.baro_nu = nu;
    }
  } else {
    // Body to NED with the attitude at the stamp; the body z velocity (not measured by the
    // flow) is taken from the filter's own estimate.
    const Eigen::Matrix3d& R = m.r_ned_frd;
    const double w_body = R.col(2).dot(v_est);
    const Eigen::Vector2d uv = R.topLeftCorner<2, 2>() * m.v + R.block<2, 1>(0, 2) * w_body;
    const Eigen::Matrix2d J = R.topLeftCorner<2, 2>();
    const Eigen::Matrix2d cov = J * m.cov * J.transpose();
    const Eigen::Vector2d nu = uv - v_est.head<2>();
    const Eigen::Vector2d d = nu - now_.flow_nu;
    const bool agrees = rejections > 0 && d.dot((2.0 * cov).ldlt().solve(d)) <= gate;
    const bool force = (cfg_.max_consecutive_rejections > 0 && rejections >= cfg_.max_consecutive_rejections) ||
                       (cfg_.consistent_rejections > 1 && agrees && agreeing + 2 >= cfg_.consistent_rejections);
    st = paper ? now_.paper.updateVelocity(uv, cov, gate, force) : now_.bias.updateVelocity(uv, cov, gate, force);
    if (st == UpdateStatus::kRejectedGate) {
      agreeing = agrees ? agreeing + 1 : 0;
      now_.flow_nu = nu;
    }
  }
  if (st != UpdateStatus::kRejectedGate) agreeing = 0;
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
      rejections = 0;
      setDecision(m, Decision::kAccepted);
      break;
    case UpdateStatus::kForced:
      rejections = 0;
      setDecision(m, Decision::kForced);
      break;
    case UpdateStatus::kRejectedGate:
      ++rejections;
      setDecision(m, Decision::kGated);
      break;
    case UpdateStatus::kRejectedInvalid:
      setDecision(m, Decision::kInvalid);
      break;
  }
}

void StateEstimator::runInterval(Interval& iv) {
  iv.start = now_;
  double t = iv.t0;
  for (Measurement& m : iv.meas) {
    if (m.t > t) predict(m.t - t, iv.accel_ned, iv.r_ned_frd);  // predict only up to the stamp
    t = std::max(t, m.t);
    fuse(m);
  }
  if (iv.t1 > t) predict(iv.t1 - t, iv.accel_ned, iv.r_ned_frd);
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
    if (m.kind == Kind::kFlow) m.r_ned_frd = attitudeAt(m.t);
    auto& v = history_[i].meas;
    v.insert(std::upper_bound(v.begin(), v.end(), m, [](const Measurement& a, const Measurement& b) { return a.t < b.t; }),
             m);
    first = std::min(first, i);
  }
  pending_.swap(keep);

  // Roll back to the earliest interval that changed and re-run to the present.
  now_ = history_[first].start;
  for (std::size_t i = first; i < history_.size(); ++i) runInterval(history_[i]);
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
}

}  // namespace estimator
}  // namespace uav_indoor_nav
