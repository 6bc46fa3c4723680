// Synthetic sensor logs for the estimator, ROS-free: the identified QuadrotorModel (src/model)
// flown by a simple tracking controller (hover, or a rectangular loop at wall-following speed),
// with the DESIGN.md sensor noise floors added to its AHRS, barometer and a flow velocity made
// from the true body velocity (the flow nodelet's own error is not modelled beyond white noise
// and outliers). Used to identify Q/R, to score the filters in gtests and in bench_estimator,
// and to write a bag for the replay rostest.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "uav_indoor_nav/estimator/state_estimator.h"

namespace uav_indoor_nav {
namespace estimator {

/// Sensor noise (defaults = DESIGN.md floors).
struct SyntheticNoise {
  double accel_white = 0.03;        // [m/s^2] per 100 Hz sample
  double accel_bias = 0.05;         // [m/s^2] bias per axis is +-(0.5..1) x this (seeded)
  double accel_bias_walk = 0.002;   // [m/s^2/sqrt(s)]
  double rp_white_deg = 0.1;        // roll/pitch white [deg]
  double rp_bias_deg = 0.2;         // roll/pitch bias: +-(0.5..1) x this [deg]
  double yaw_white_deg = 0.2;       // [deg]
  double yaw_drift_deg_min = 0.5;   // [deg/min]
  double gyro_white = 0.005;        // [rad/s]
  double baro_white_pa = 1.0;       // [Pa] per 50 Hz sample
  double baro_walk_pa = 0.05;       // [Pa/sqrt(s)]
  double p0_pa = 101325.0;          // pressure at the take-off floor
  double flow_white = 0.03;         // [m/s] per axis
  double flow_outlier_probability = 0.02;
  double flow_outlier = 0.5;        // [m/s] outlier magnitude per axis
  double flow_latency = 0.005;      // [s] after the frame end, on top of the half frame
  bool flow_covariance = true;      // attach flow_white^2 as the covariance
};

struct SyntheticPlan {
  bool loop = true;          // false: hover at the start point
  double duration = 80.0;    // [s]
  double height = 1.5;       // [m] start and flight height (the vehicle starts hovering)
  double length = 8.0;       // [m] loop: rectangle length (north), width (east)
  double width = 6.0;
  double speed = 0.5;        // [m/s]
  double start_delay = 2.0;  // [s] hover before moving
  double flow_cut_start = -1.0;  // [s] flow missing over [start, start + length) (< 0: never)
  double flow_cut_length = 0.0;
  double push_at = -1.0;     // [s] 1 m/s east velocity kick (< 0: none)
  std::uint32_t seed = 1;
};

/// One message as it would arrive, in arrival order.
struct SyntheticEvent {
  enum Type { kImu, kBaro, kFlow, kTruth } type;
  double arrival;  // [s]
  double stamp;    // [s]
  // kImu
  Eigen::Quaterniond q_ned_frd = Eigen::Quaterniond::Identity();
  Eigen::Vector3d specific_force_frd = Eigen::Vector3d::Zero();
  Eigen::Vector3d angular_velocity_frd = Eigen::Vector3d::Zero();
  // kBaro
  double pressure = 0.0;
  // kFlow: body FRD (x, y) velocity and covariance
  Eigen::Vector2d flow_frd = Eigen::Vector2d::Zero();
  Eigen::Matrix2d flow_covariance = Eigen::Matrix2d::Zero();
  // kTruth (50 Hz grid): NED position and velocity of the body, attitude
  Eigen::Vector3d position_ned = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_ned = Eigen::Vector3d::Zero();
  Eigen::Quaterniond truth_q_ned_frd = Eigen::Quaterniond::Identity();
};

/// Flies the plan (1 ms physics, IMU 100 Hz, baro and truth 50 Hz, flow 30 Hz) and returns the
/// messages in arrival order (IMU before baro/truth of the same instant, the less favourable
/// order for the estimator). The take-off point is the NED origin at floor level.
std::vector<SyntheticEvent> simulateFlight(const SyntheticPlan& plan, const SyntheticNoise& noise = {});

/// Accuracy against ground truth with the metrics.json definitions (DESIGN.md).
class EstimatorScore {
 public:
  /// One comparison at time t: estimate and truth, NED.
  void add(double t, const Eigen::Vector3d& est_position, const Eigen::Vector3d& est_velocity,
           const Eigen::Vector3d& true_position, const Eigen::Vector3d& true_velocity);
  double heightRmse() const;             // [m]
  double velocityRmse() const;           // horizontal [m/s]
  double verticalVelocityRmse() const;   // [m/s]
  double driftPercent() const;           // 100 x max(horizontal error / distance) once >= 10 m flown
  double positionDrift() const { return last_error_; }  // final horizontal error [m]
  double ateRmse() const;                // [m]
  double distance() const { return distance_; }  // [m]
  std::size_t samples() const { return n_; }
  /// Largest horizontal velocity error over [t0, t1] [m/s] (needs record = true).
  double maxVelocityError(double t0, double t1) const;
  void record(bool on) { record_ = on; }

 private:
  std::size_t n_ = 0;
  double sum_h2_ = 0.0, sum_v2_ = 0.0, sum_w2_ = 0.0, sum_p2_ = 0.0;
  double distance_ = 0.0, max_ratio_ = 0.0, last_error_ = 0.0;
  bool have_last_ = false;
  Eigen::Vector3d last_true_ = Eigen::Vector3d::Zero();
  bool record_ = false;
  std::vector<std::pair<double, double>> vel_err_;
};

/// Feeds the events to the estimator in arrival order and scores each tick's output against the
/// truth of the same stamp (the state published at the tick, before later measurements).
/// Optional per-tick trace of (t, output) for plots and checks.
EstimatorScore replayFlight(const std::vector<SyntheticEvent>& events, StateEstimator& estimator,
                            bool record = false, std::vector<EstimatorOutput>* trace = nullptr);

}  // namespace estimator
}  // namespace uav_indoor_nav
