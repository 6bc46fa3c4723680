// Health checks of the flight manager, ROS-free: each input's age or validity against limits,
// and the failsafe action each failure calls for (PX4's estimator checks and COM_POS_FS_DELAY,
// ArduPilot's EKF failsafe, in this system's terms). Times in seconds on one clock.
#pragma once

#include <Eigen/Core>

#include <array>
#include <deque>
#include <string>

#include "uav_indoor_nav/flight/flight_state_machine.h"

namespace uav_indoor_nav {
namespace flight {

enum class Check {
  kImu = 0, kEstimateStale, kEstimateDiverged, kFlow, kLaser, kBaro, kSaturation, kFlowInnovation, kHeightJump, kCount
};
const char* toString(Check c);

struct HealthConfig {
  double imu_timeout_s = 0.2;             // no IMU for longer: land at once, open loop
  double odom_timeout_s = 0.3;            // no estimate for longer: land at once, open loop
  double max_position_sigma_m = 5.0;      // horizontal position sigma above this: diverged
  double max_velocity_sigma_mps = 0.8;    // horizontal velocity sigma above this: diverged
  double diverged_time_s = 1.0;           // ... for this long: land open loop
  double flow_invalid_hover_s = 1.0;      // no valid flow frame for longer: hover (level, hold height)
  double flow_invalid_land_s = 6.0;       // ... for longer still: land
  double laser_timeout_s = 0.5;           // no scan, or no beam in range, for longer: hover
  double laser_lost_land_s = 6.0;         // ... for longer still: land
  double baro_timeout_s = 0.5;            // no barometer for longer: land, open-loop descent (no other height)
  double saturation_time_s = 3.0;         // a stick at its limit for longer: land
  // Innovation tests, in flight: the flow's velocity against the estimate's (chi^2 on both
  // covariances plus a model sigma), and the estimated height against its own climb rate.
  double flow_innovation_sigma_mps = 0.1;  // added to both covariances (flow delay, attitude)
  double flow_innovation_gate_chi2 = 13.82;  // 2 dof, 99.9 %
  // The flow's velocity is its angular rate times the estimated height: a height error scales
  // it, which neither covariance carries. The estimate is first scaled by the factor in
  // [1 / (1 + s), 1 + s] that fits the flow best (s = this; the barometer alone can be 0.5 m off
  // at 1.5 m after a 6 Pa door event); a frozen camera's wild flow, or a still one while the
  // estimate moves, stays far outside [-].
  double flow_innovation_scale = 0.5;
  // After valid flow returns from an outage longer than flow_innovation_gap_s, the estimate has
  // run on the IMU alone: its first flows disagree with it, and the estimator takes them in.
  // The test judges only from flow_innovation_grace_s after the return [s].
  double flow_innovation_gap_s = 0.5;
  double flow_innovation_grace_s = 1.0;
  int flow_innovation_window = 6;          // of the last this many flow frames ...
  int flow_innovation_failures = 4;        // ... this many failed: land level (velocity untrusted)
  double height_jump_m = 0.7;              // estimated height this far from its integrated climb rate ...
  double height_jump_time_s = 0.5;         // ... for longer: land (a height source jumped)
  double height_jump_decay_s = 5.0;        // the integrated climb rate is pulled to the estimate with this
  std::string validate() const;
};

struct CheckStatus {
  bool ok = true;
  FailsafeAction action = FailsafeAction::kNone;
  std::string message = "ok";
};

struct HealthVerdict {
  std::array<CheckStatus, static_cast<size_t>(Check::kCount)> checks;
  FailsafeAction action = FailsafeAction::kNone;  // the most severe of the checks
  std::string reason;                             // that check's name and message
  bool hover_clear = true;                        // no check asks for hover or more
  bool all_ok() const;
};

class HealthMonitor {
 public:
  explicit HealthMonitor(const HealthConfig& cfg = {});
  /// The clock reading the monitor starts from (inputs not yet seen count from here).
  void start(double now);

  void imu(double t) { last_imu_ = t; }
  void baro(double t) { last_baro_ = t; }
  /// Estimate with its horizontal position and velocity sigmas (from the covariance).
  void estimate(double t, double position_sigma_m, double velocity_sigma_mps);
  void flow(double t, bool valid);
  void scan(double t, bool any_beam_in_range);
  void control(double t, bool saturated);
  /// One flow frame's innovation test against the estimate (true: failed the gate).
  void flowInnovation(double t, bool failed);
  /// The test itself: the flow's body velocity and its variances (x, y) against the estimate's
  /// at the frame's stamp [m/s, (m/s)^2]; d^2 as documented in docs/flight.md.
  void flowInnovation(double t, const Eigen::Vector2d& flow, const Eigen::Vector2d& flow_var, const Eigen::Vector2d& est,
                      const Eigen::Vector2d& est_var);
  double flowInnovationD2(const Eigen::Vector2d& flow, const Eigen::Vector2d& flow_var, const Eigen::Vector2d& est,
                          const Eigen::Vector2d& est_var) const;
  /// Estimated height and climb rate (world, up) for the height-consistency test.
  void height(double t, double z_m, double climb_rate_mps);
  /// Stamp of the first failed flow frame in the current window (NaN if none failed).
  double flowInnovationSince() const;

  /// flying: judge the in-flight checks (flow, laser, saturation) too.
  HealthVerdict evaluate(double now, bool flying) const;
  const HealthConfig& config() const { return cfg_; }
  /// Seconds since the last valid flow frame.
  double flowInvalidFor(double now) const { return now - last_flow_valid_; }

 private:
  HealthConfig cfg_;
  double last_imu_ = 0.0, last_baro_ = 0.0, last_odom_ = 0.0, last_flow_valid_ = 0.0, last_scan_ok_ = 0.0;
  double last_flow_test_ = -1e300, flow_back_since_ = -1e300;  // innovation tests: last one, return from an outage
  double diverged_since_ = -1.0, saturated_since_ = -1.0;
  double position_sigma_ = 0.0, velocity_sigma_ = 0.0;
  std::deque<std::pair<double, bool>> flow_tests_;  // (stamp, failed), the last window
  double last_height_t_ = -1.0, z_pred_ = 0.0, height_gap_ = 0.0, height_jump_since_ = -1.0;
  bool started_ = false;
};

}  // namespace flight
}  // namespace uav_indoor_nav
