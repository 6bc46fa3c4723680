// The identified quadrotor (paper III), per channel and decoupled, in NED/FRD:
//   stick -> angle   H1 = 9688 / (s^4 + 27.68 s^3 + 485.9 s^2 + 5691 s + 15750)
//   angle -> velocity H2 = 8.661 / (s + 0.09508)   (full 5th-order H1*H2 per horizontal axis)
//   yaw stick -> yaw H4 = 3.372 / s;  collective -> down velocity H5 = -13.35 / (s + 2.32)
// ROS-free. The horizontal forcing acts along the heading axes and the velocity lives in the
// world frame (isotropic drag), so yawing while moving keeps the world velocity.
#pragma once

#include <Eigen/Dense>

#include "uav_indoor_nav/model/state_space.h"

namespace uav_indoor_nav {
namespace model {

struct ModelParams {
  TransferFunction h1{{9688.0}, {1.0, 27.68, 485.9, 5691.0, 15750.0}};  // stick -> angle [rad]
  double h2_gain = 8.661;    // angle -> velocity [m/s^2 per rad]
  double h2_pole = 0.09508;  // [1/s]
  double h4_gain = 3.372;    // yaw stick -> yaw rate [rad/s]
  double h5_gain = -13.35;   // collective -> down velocity [m/s^2]
  double h5_pole = 2.32;     // [1/s]
  double gravity = 9.80665;  // [m/s^2]
};

/// Stick inputs in the paper's sense (see msg/ControlInput.msg), each in [-1, 1].
struct StickInput {
  double lat = 0.0, lon = 0.0, col = 0.0, ped = 0.0;
  /// True if every value is finite and within [-1, 1].
  bool valid() const;
};

/// Design models (paper): H3 = 5.3275/(s+0.09508) (stick -> velocity), H4, H5.
TransferFunction designH3(const ModelParams& p = {});

class QuadrotorModel {
 public:
  /// dt: integration step [s] (> 0); the model is discretized exactly (ZOH) at this step.
  QuadrotorModel(const ModelParams& params, double dt);

  /// Places the vehicle at rest, level, at position_ned [m] with yaw_ned [rad].
  void reset(const Eigen::Vector3d& position_ned, double yaw_ned);
  /// Advances one step dt with the stick input held (values saturated to [-1, 1]).
  void step(const StickInput& u);
  /// The paper's push disturbance: a change dv_ned [m/s] of the world velocity, spread as a
  /// constant extra acceleration over `duration` [s] (so the accelerometer feels it, as it
  /// would feel a real shove); duration <= 0: an instantaneous jump no sensor feels.
  void applyVelocityKick(const Eigen::Vector3d& dv_ned, double duration = 0.0);
  /// An extra world acceleration [m/s^2] (draft, quadratic drag), held constant over the
  /// following steps until set again; felt by the accelerometer. Zero by default.
  void setExternalAccelerationNed(const Eigen::Vector3d& a_ned) { external_accel_ = a_ned; }

  double dt() const { return dt_; }
  double time() const { return time_; }
  const Eigen::Vector3d& positionNed() const { return position_; }
  const Eigen::Vector3d& velocityNed() const { return velocity_; }
  double yaw() const { return yaw_; }
  /// Roll phi = lateral H1 output; pitch theta = -(longitudinal H1 output) (nose-down flies forward).
  double roll() const;
  double pitch() const;
  /// World-to-body attitude R_n/b of the FRD body in NED (Z-Y-X Euler).
  Eigen::Matrix3d rotationNedFrd() const;
  /// World acceleration at the current state and last input [m/s^2].
  Eigen::Vector3d accelerationNed() const;
  /// What an accelerometer reads: R^T (a - g), FRD [m/s^2] (about (0, 0, -g) at hover).
  Eigen::Vector3d specificForceFrd() const;
  /// Body angular rates (p, q, r) in FRD [rad/s], from the Euler-angle rates.
  Eigen::Vector3d angularVelocityFrd() const;

  /// The continuous stick -> angle model (H1).
  const StateSpace& h1Continuous() const { return h1c_; }

 private:
  double angle(const Eigen::VectorXd& x) const { return (h1c_.C * x)(0, 0); }
  double angleRate(const Eigen::VectorXd& x, double u) const;

  ModelParams p_;
  double dt_;
  StateSpace h1c_;
  StateSpace chain_d_;  // [h1 states, v, dp] per axis, exact ZOH for constant heading
  Eigen::VectorXd x_lon_, x_lat_;
  Eigen::Vector3d position_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_ = Eigen::Vector3d::Zero();
  double yaw_ = 0.0, time_ = 0.0;
  StickInput last_u_;
  Eigen::Vector3d kick_accel_ = Eigen::Vector3d::Zero();  // [m/s^2], while kick_left_ > 0
  double kick_left_ = 0.0;                                 // [s]
  Eigen::Vector3d external_accel_ = Eigen::Vector3d::Zero();  // [m/s^2]
  double heave_a_ = 0.0, heave_b_ = 0.0;
};

}  // namespace model
}  // namespace uav_indoor_nav
