// Outer-loop controller on the identified models (paper IV-C, Table I), ROS-free.
//
// Per channel, decoupled, u = F (x - x_ref) + u_ff, saturated to the stick limits:
//   lon/lat: x = (position, velocity) along the heading's forward / right axes, (F1, F2);
//            u_ff = H3^-1 applied to the reference velocity: (a_ref + p2 v_ref) / k3.
//   col:     x = (height, climb rate), UP positive, (F3, F4); the model H5 = -13.35/(s + 2.32)
//            is collective -> DOWN velocity, i.e. +13.35/(s + 2.32) collective -> climb rate;
//            u_ff = (climb_acc_ref + p5 climb_ref) / 13.35.
//   ped:     x = NED yaw (clockwise), F5; H4 = 3.372/s; u_ff = yaw_rate_ned_ref / 3.372.
// With these sign conventions the closed loops on the design models are the designed ones
// (x/y: -1.280, -1.273; z: -0.660 +- 0.494i; yaw: -1.667).
// Inputs are ENU/REP-103 (what the ROS side has); the NED/FRD conversion goes through
// common/frames.h. Outputs are in RC stick sense (model::StickInput).
#pragma once

#include <Eigen/Dense>

#include "uav_indoor_nav/model/quadrotor_model.h"

namespace uav_indoor_nav {
namespace controller {

/// Table I (paper): F = (F1, ..., F5), G = -F.
struct Gains {
  double f1 = -0.3059;  // horizontal position [stick / m]
  double f2 = -0.4614;  // horizontal velocity [stick / (m/s)]
  double f3 = -0.0509;  // height, up positive [stick / m]
  double f4 = 0.0749;   // climb rate, up positive [stick / (m/s)]
  double f5 = -0.4943;  // NED yaw [stick / rad]
};

struct ControllerParams {
  Gains gains;
  /// Design-model constants (H3 = k3/(s + p2), H4, H5) come from the identified model.
  model::ModelParams model;
  /// Feed-forward from the reference's velocity and acceleration through H3^-1, H4^-1, H5^-1.
  bool feed_forward = true;
  /// Saturation of each stick, (0, 1].
  double limit_lat = 1.0, limit_lon = 1.0, limit_col = 1.0, limit_ped = 1.0;
};

/// Vehicle state, ENU world (the state's frame), velocity in the world frame.
struct VehicleState {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // [m]
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  // [m/s]
  double yaw = 0.0;                                    // ENU [rad], counter-clockwise from +x
};

/// Reference (as in msg/Reference.msg), ENU world.
struct ReferenceState {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();      // [m]
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();      // [m/s]
  Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();  // [m/s^2]
  double yaw = 0.0;                                        // ENU [rad]
  double yaw_rate = 0.0;                                   // ENU [rad/s]
  /// Hover at a state: its position and yaw, zero rates.
  static ReferenceState holdAt(const VehicleState& s);
};

struct ControlOutput {
  model::StickInput u;
  /// Stick values before saturation (NaN for a channel whose inputs were not finite).
  model::StickInput unsaturated;
  bool state_finite = true;      // every state value finite
  bool reference_finite = true;  // every reference value finite
  bool saturated = false;        // at least one channel hit its limit
};

/// The design-model quantities of one channel, for analysis and tests.
struct DesignLoop {
  Eigen::MatrixXd A, B;  // open loop x' = A x + B u, x as used by the gains
  Eigen::RowVectorXd F;  // u = F x (regulation)
  Eigen::MatrixXd closedLoop() const { return A + B * F; }
};

class OuterLoopController {
 public:
  explicit OuterLoopController(const ControllerParams& params = {});

  void setParams(const ControllerParams& params);
  const ControllerParams& params() const { return p_; }

  /// One control update. Channels whose inputs are not finite output 0 (neutral stick: the
  /// inner loop levels the vehicle) and the flags say so; the output is always finite.
  ControlOutput compute(const VehicleState& state, const ReferenceState& ref) const;

  /// H3's gain k3 = H1(0) * 8.661 (5.3275, paper), its pole p2, H4's gain, H5's gain/pole.
  double k3() const { return k3_; }

  /// Design loops (states as the gains see them): x/y (position, velocity) on H3,
  /// z (height, climb rate; up positive) on H5, yaw (NED yaw) on H4.
  DesignLoop horizontalDesignLoop() const;
  DesignLoop heaveDesignLoop() const;
  DesignLoop yawDesignLoop() const;
  /// The x/y loop on the full 5th-order H1*H2 model plus the position integrator
  /// (states [H1 states, velocity, position]).
  DesignLoop horizontalFullModelLoop() const;

 private:
  ControllerParams p_;
  double k3_ = 0.0;
};

}  // namespace controller
}  // namespace uav_indoor_nav
