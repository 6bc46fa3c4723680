#include "uav_indoor_nav/flow/time_offset.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace uav_indoor_nav {
namespace flow {

std::string TimeOffsetConfig::check() const {
  char b[160];
  if (!(span_s > 0.0 && span_s <= 0.2)) {
    std::snprintf(b, sizeof b, "time_offset span_s = %g outside (0, 0.2] s", span_s);
    return b;
  }
  if (!(step_s > 0.0 && step_s <= span_s / 2.0)) {
    std::snprintf(b, sizeof b, "time_offset step_s = %g outside (0, span_s / 2] s", step_s);
    return b;
  }
  if (min_intervals < 10) {
    std::snprintf(b, sizeof b, "time_offset min_intervals = %d below 10", min_intervals);
    return b;
  }
  if (!(min_rise > 0.0)) {
    std::snprintf(b, sizeof b, "time_offset min_rise = %g must be > 0", min_rise);
    return b;
  }
  if (!(min_height_m >= 0.0)) {
    std::snprintf(b, sizeof b, "time_offset min_height_m = %g must be >= 0", min_height_m);
    return b;
  }
  if (!(max_offset_s > 0.0 && max_offset_s <= 0.5)) {
    std::snprintf(b, sizeof b, "time_offset max_offset_s = %g outside (0, 0.5] s", max_offset_s);
    return b;
  }
  return "";
}

FlowInterval intervalOf(const FlowResult& r) {
  FlowInterval in;
  in.t1 = r.t1;
  in.t2 = r.t2;
  in.T = r.T;
  in.R = r.R_used;
  in.N = r.N;
  in.d = r.d;
  in.height1_m = r.height1_m;
  return in;
}

AttitudeAt attitudeAtFrom(const AttitudeBuffer& imu, bool gyro) {
  return [&imu, gyro](double t1, double t2, Eigen::Quaterniond* q1, Eigen::Quaterniond* q2) {
    if (imu.lookup(t1, q1) != LookupStatus::kOk) return false;
    if (!gyro) return imu.lookup(t2, q2) == LookupStatus::kOk;
    Eigen::Quaterniond q12;
    if (imu.integrateRates(t1, t2, &q12) != LookupStatus::kOk) return false;
    *q2 = *q1 * q12;
    return true;
  };
}

TimeOffsetEstimator::TimeOffsetEstimator(const TimeOffsetConfig& cfg, const CameraMounting& mount)
    : cfg_(cfg), mount_(mount) {
  const int n = static_cast<int>(std::round(cfg_.span_s / cfg_.step_s));
  for (int k = -n; k <= n; ++k) deltas_.push_back(k * cfg_.step_s);
  reset();
}

void TimeOffsetEstimator::reset() {
  roughness_.assign(deltas_.size(), 0.0);
  pending_.clear();
  have_last_ = false;
  last_v_.clear();
  pairs_ = 0;
}

void TimeOffsetEstimator::add(const FlowInterval& in) {
  if (!(in.t2 > in.t1) || !(in.d > 0.0) || !in.T.allFinite()) return;
  if (!(in.height1_m >= cfg_.min_height_m)) {
    have_last_ = false;  // the series restarts above the height
    return;
  }
  pending_.push_back(in);
  if (pending_.size() > 100) pending_.pop_front();  // the IMU stopped: keep the newest
}

bool TimeOffsetEstimator::velocities(const FlowInterval& in, const AttitudeAt& attitude_at,
                                     std::vector<Eigen::Vector2d>* v) const {
  v->resize(deltas_.size());
  const double dt = in.t2 - in.t1;
  const Eigen::Vector3d dHN = in.T + in.d * in.R * in.N;  // d H N, the image's part (eq. 12)
  for (size_t k = 0; k < deltas_.size(); ++k) {
    Eigen::Quaterniond q1, q2;
    if (!attitude_at(in.t1 + deltas_[k], in.t2 + deltas_[k], &q1, &q2)) return false;
    const FrameGeometry g = frameGeometry(q1, q2, in.height1_m, mount_);
    const Eigen::Vector3d T = dHN - in.d * g.R * in.N;
    const Eigen::Vector3d vb = bodyVelocity(T, g.R, dt, q1, q2, mount_);
    if (!vb.allFinite()) return false;
    (*v)[k] = vb.head<2>();
  }
  return true;
}

void TimeOffsetEstimator::update(double newest_imu_s, const AttitudeAt& attitude_at) {
  while (!pending_.empty() && pending_.front().t2 + cfg_.span_s <= newest_imu_s) {
    const FlowInterval in = pending_.front();
    pending_.pop_front();
    std::vector<Eigen::Vector2d> v;
    if (!velocities(in, attitude_at, &v)) {
      have_last_ = false;
      continue;
    }
    // Consecutive intervals only (the next one starts where this one ended).
    if (have_last_ && std::abs(in.t1 - last_t2_) < 1e-6) {
      for (size_t k = 0; k < v.size(); ++k) roughness_[k] += (v[k] - last_v_[k]).squaredNorm();
      ++pairs_;
    }
    have_last_ = true;
    last_t2_ = in.t2;
    last_v_ = std::move(v);
  }
}

TimeOffsetEstimate TimeOffsetEstimator::estimate() const {
  TimeOffsetEstimate e;
  e.intervals = pairs_;
  char b[200];
  if (pairs_ < cfg_.min_intervals) {
    std::snprintf(b, sizeof b, "%d of %d consecutive intervals", pairs_, cfg_.min_intervals);
    e.message = b;
    return e;
  }
  const size_t n = roughness_.size();
  const size_t k = std::min_element(roughness_.begin(), roughness_.end()) - roughness_.begin();
  const double c0 = roughness_[k];
  e.rise = c0 > 0.0 ? std::min(roughness_.front(), roughness_.back()) / c0 - 1.0 : 0.0;
  if (!(e.rise >= cfg_.min_rise)) {
    std::snprintf(b, sizeof b, "too little rotation: roughness rises %.0f %% at +-%.0f ms (need %.0f %%)",
                  100.0 * e.rise, 1e3 * cfg_.span_s, 100.0 * cfg_.min_rise);
    e.message = b;
    return e;
  }
  if (k == 0 || k + 1 == n) {
    std::snprintf(b, sizeof b, "roughness lowest at the edge (%+.0f ms): offset beyond +-%.0f ms",
                  1e3 * deltas_[k], 1e3 * cfg_.span_s);
    e.message = b;
    return e;
  }
  // Vertex of the parabola through the lowest three.
  const double cm = roughness_[k - 1], cp = roughness_[k + 1];
  const double den = cm - 2.0 * c0 + cp;
  const double frac = den > 0.0 ? 0.5 * (cm - cp) / den : 0.0;
  e.correction_s = deltas_[k] + std::clamp(frac, -0.5, 0.5) * cfg_.step_s;
  // Curvature A from the second difference, C at the vertex.
  const double A = den / (2.0 * cfg_.step_s * cfg_.step_s);
  const double C = den > 0.0 ? std::max(0.0, c0 - (cm - cp) * (cm - cp) / (8.0 * den)) : c0;
  e.sigma_s = A > 0.0 ? std::sqrt(C / (A * pairs_)) : cfg_.span_s;
  e.ready = true;
  std::snprintf(b, sizeof b, "correction %+.1f +- %.1f ms (roughness rises %.0f %% at +-%.0f ms, %d intervals)",
                1e3 * e.correction_s, 1e3 * e.sigma_s, 100.0 * e.rise, 1e3 * cfg_.span_s, pairs_);
  e.message = b;
  return e;
}

}  // namespace flow
}  // namespace uav_indoor_nav
