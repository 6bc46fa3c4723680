#include "uav_indoor_nav/flight/health_monitor.h"

#include <cmath>
#include <sstream>

namespace uav_indoor_nav {
namespace flight {

const char* toString(Check c) {
  switch (c) {
    case Check::kImu: return "imu";
    case Check::kEstimateStale: return "estimate_stale";
    case Check::kEstimateDiverged: return "estimate_diverged";
    case Check::kFlow: return "flow";
    case Check::kLaser: return "laser";
    case Check::kBaro: return "baro";
    case Check::kSaturation: return "control_saturation";
    case Check::kFlowInnovation: return "flow_innovation";
    case Check::kHeightJump: return "height_jump";
    case Check::kCount: break;
  }
  return "?";
}

std::string HealthConfig::validate() const {
  const std::pair<const char*, double> all[] = {
      {"imu_timeout_s", imu_timeout_s}, {"odom_timeout_s", odom_timeout_s},
      {"max_position_sigma_m", max_position_sigma_m}, {"max_velocity_sigma_mps", max_velocity_sigma_mps},
      {"diverged_time_s", diverged_time_s}, {"flow_invalid_hover_s", flow_invalid_hover_s},
      {"flow_invalid_land_s", flow_invalid_land_s}, {"laser_timeout_s", laser_timeout_s},
      {"laser_lost_land_s", laser_lost_land_s}, {"baro_timeout_s", baro_timeout_s},
      {"saturation_time_s", saturation_time_s}, {"flow_innovation_sigma_mps", flow_innovation_sigma_mps},
      {"flow_innovation_gate_chi2", flow_innovation_gate_chi2},
      {"flow_innovation_gap_s", flow_innovation_gap_s}, {"flow_innovation_grace_s", flow_innovation_grace_s}, {"height_jump_m", height_jump_m},
      {"height_jump_time_s", height_jump_time_s}, {"height_jump_decay_s", height_jump_decay_s}};
  for (const auto& p : all)
    if (!(std::isfinite(p.second) && p.second > 0.0 && p.second <= 100.0)) {
      std::ostringstream s;
      s << "flight: parameter " << p.first << " = " << p.second << " is out of range (0, 100]";
      return s.str();
    }
  if (flow_invalid_land_s <= flow_invalid_hover_s) return "flight: parameter flow_invalid_land_s must be > flow_invalid_hover_s";
  if (laser_lost_land_s <= laser_timeout_s) return "flight: parameter laser_lost_land_s must be > laser_timeout_s";
  if (!(flow_innovation_window >= 1 && flow_innovation_window <= 100))
    return "flight: parameter flow_innovation_window = " + std::to_string(flow_innovation_window) + " is out of range [1, 100]";
  if (!(flow_innovation_failures >= 1 && flow_innovation_failures <= flow_innovation_window))
    return "flight: parameter flow_innovation_failures = " + std::to_string(flow_innovation_failures) +
           " is out of range [1, flow_innovation_window]";
  if (!(std::isfinite(flow_innovation_scale) && flow_innovation_scale >= 0.0 && flow_innovation_scale <= 1.0)) {
    std::ostringstream s;
    s << "flight: parameter flow_innovation_scale = " << flow_innovation_scale << " is out of range [0, 1]";
    return s.str();
  }
  return "";
}

bool HealthVerdict::all_ok() const {
  for (const auto& c : checks)
    if (!c.ok) return false;
  return true;
}

HealthMonitor::HealthMonitor(const HealthConfig& cfg) : cfg_(cfg) {
  const std::string err = cfg_.validate();
  if (!err.empty()) throw std::invalid_argument(err);
}

void HealthMonitor::start(double now) {
  last_imu_ = last_baro_ = last_odom_ = last_flow_valid_ = last_scan_ok_ = now;
  started_ = true;
}

void HealthMonitor::estimate(double t, double position_sigma_m, double velocity_sigma_mps) {
  last_odom_ = t;
  position_sigma_ = position_sigma_m;
  velocity_sigma_ = velocity_sigma_mps;
  const bool diverged = !(position_sigma_m <= cfg_.max_position_sigma_m) || !(velocity_sigma_mps <= cfg_.max_velocity_sigma_mps);
  if (!diverged) diverged_since_ = -1.0;
  else if (diverged_since_ < 0.0) diverged_since_ = t;
}

void HealthMonitor::flow(double t, bool valid) {
  if (valid) last_flow_valid_ = t;
}

void HealthMonitor::scan(double t, bool any_beam_in_range) {
  if (any_beam_in_range) last_scan_ok_ = t;
}

void HealthMonitor::control(double t, bool saturated) {
  if (!saturated) saturated_since_ = -1.0;
  else if (saturated_since_ < 0.0) saturated_since_ = t;
}

double HealthMonitor::flowInnovationD2(const Eigen::Vector2d& flow, const Eigen::Vector2d& flow_var,
                                       const Eigen::Vector2d& est, const Eigen::Vector2d& est_var) const {
  // The height scale that fits the flow best, within its bound (eq. in docs/flight.md).
  const double e2 = est.squaredNorm();
  const double k = e2 > 1e-6 ? std::min(std::max(flow.dot(est) / e2, 1.0 / (1.0 + cfg_.flow_innovation_scale)),
                                        1.0 + cfg_.flow_innovation_scale)
                             : 1.0;
  const double s2 = std::pow(cfg_.flow_innovation_sigma_mps, 2);
  double d2 = 0.0;
  for (int i = 0; i < 2; ++i)
    d2 += std::pow(flow(i) - k * est(i), 2) / (std::max(0.0, flow_var(i)) + k * k * std::max(0.0, est_var(i)) + s2);
  return d2;
}

void HealthMonitor::flowInnovation(double t, const Eigen::Vector2d& flow, const Eigen::Vector2d& flow_var,
                                   const Eigen::Vector2d& est, const Eigen::Vector2d& est_var) {
  flowInnovation(t, flowInnovationD2(flow, flow_var, est, est_var) > cfg_.flow_innovation_gate_chi2);
}

void HealthMonitor::flowInnovation(double t, bool failed) {
  if (!(t - last_flow_test_ <= cfg_.flow_innovation_gap_s)) flow_back_since_ = t;  // after an outage (or time went back)
  last_flow_test_ = t;
  if (t - flow_back_since_ < cfg_.flow_innovation_grace_s) return;
  flow_tests_.emplace_back(t, failed);
  while (static_cast<int>(flow_tests_.size()) > cfg_.flow_innovation_window) flow_tests_.pop_front();
}

double HealthMonitor::flowInnovationSince() const {
  for (const auto& f : flow_tests_)
    if (f.second) return f.first;
  return std::nan("");
}

void HealthMonitor::height(double t, double z_m, double climb_rate_mps) {
  if (!(std::isfinite(z_m) && std::isfinite(climb_rate_mps))) return;
  const double dt = t - last_height_t_;
  if (last_height_t_ < 0.0 || !(dt > 0.0) || dt > 1.0) {
    z_pred_ = z_m;  // (re)start: nothing to compare yet
  } else {
    // The height the climb rate says, pulled slowly to the estimate (a steady offset fades):
    // a height source that jumps shows as a gap the climb rate never made.
    z_pred_ += climb_rate_mps * dt + (z_m - z_pred_) * std::min(1.0, dt / cfg_.height_jump_decay_s);
  }
  last_height_t_ = t;
  height_gap_ = z_m - z_pred_;
  if (std::fabs(height_gap_) <= cfg_.height_jump_m) height_jump_since_ = -1.0;
  else if (height_jump_since_ < 0.0) height_jump_since_ = t;
}

HealthVerdict HealthMonitor::evaluate(double now, bool flying) const {
  HealthVerdict v;
  auto set = [&](Check c, FailsafeAction a, const std::string& msg) {
    CheckStatus& s = v.checks[static_cast<size_t>(c)];
    s.ok = false;
    s.action = a;
    s.message = msg;
    if (a > v.action) {
      v.action = a;
      v.reason = std::string(toString(c)) + ": " + msg;
    }
    if (a >= FailsafeAction::kHover) v.hover_clear = false;
  };
  auto age = [&](double last) {
    std::ostringstream s;
    s.precision(2);
    s << std::fixed << (now - last);
    return s.str();
  };
  if (now - last_imu_ > cfg_.imu_timeout_s)
    set(Check::kImu, FailsafeAction::kLandOpenLoop, "no IMU for " + age(last_imu_) + " s");
  if (now - last_odom_ > cfg_.odom_timeout_s)
    set(Check::kEstimateStale, FailsafeAction::kLandOpenLoop, "no estimate for " + age(last_odom_) + " s");
  if (diverged_since_ >= 0.0) {
    std::ostringstream s;
    s.precision(2);
    s << std::fixed << "position sigma " << position_sigma_ << " m, velocity sigma " << velocity_sigma_ << " m/s for "
      << (now - diverged_since_) << " s";
    set(Check::kEstimateDiverged,
        now - diverged_since_ > cfg_.diverged_time_s ? FailsafeAction::kLandOpenLoop : FailsafeAction::kNone, s.str());
  }
  if (now - last_baro_ > cfg_.baro_timeout_s)
    set(Check::kBaro, FailsafeAction::kLandNoHeight, "no barometer for " + age(last_baro_) + " s");
  if (flying) {
    const double flow_age = now - last_flow_valid_;
    if (flow_age > cfg_.flow_invalid_hover_s)
      set(Check::kFlow, flow_age > cfg_.flow_invalid_land_s ? FailsafeAction::kLand : FailsafeAction::kHover,
          "no valid flow for " + age(last_flow_valid_) + " s");
    const double scan_age = now - last_scan_ok_;
    if (scan_age > cfg_.laser_timeout_s)
      set(Check::kLaser, scan_age > cfg_.laser_lost_land_s ? FailsafeAction::kLand : FailsafeAction::kHover,
          "no scan with a beam in range for " + age(last_scan_ok_) + " s");
    if (saturated_since_ >= 0.0 && now - saturated_since_ > cfg_.saturation_time_s)
      set(Check::kSaturation, FailsafeAction::kLand, "a stick at its limit for " + age(saturated_since_) + " s");
    int failed = 0;
    for (const auto& f : flow_tests_) failed += f.second ? 1 : 0;
    if (failed >= cfg_.flow_innovation_failures)
      set(Check::kFlowInnovation, FailsafeAction::kLandLevel,
          std::to_string(failed) + " of the last " + std::to_string(flow_tests_.size()) +
              " flow frames fail the innovation test against the estimate");
    if (height_jump_since_ >= 0.0 && now - height_jump_since_ > cfg_.height_jump_time_s) {
      std::ostringstream s;
      s.precision(2);
      s << std::fixed << "estimated height " << height_gap_ << " m off its own climb rate for " << (now - height_jump_since_)
        << " s";
      set(Check::kHeightJump, FailsafeAction::kLand, s.str());
    }
  }
  (void)started_;
  return v;
}

}  // namespace flight
}  // namespace uav_indoor_nav
