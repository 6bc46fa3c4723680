// One AHRS sample, one type for the simulator's AHRS (which makes it) and the estimator (which
// takes it). Held in the paper's frames; the ROS view (sensor_msgs/Imu: ENU/FLU) through
// frames.h. ROS-free.
#pragma once

#include <Eigen/Geometry>

#include "uav_indoor_nav/common/frames.h"

namespace uav_indoor_nav {

/// Attitude of the FRD body in NED, specific force and rates in FRD. t: the stamp [s] (the
/// simulator's AHRS leaves it 0: its caller stamps the message).
struct ImuSample {
  double t = 0.0;
  Eigen::Quaterniond q_ned_frd = Eigen::Quaterniond::Identity();
  Eigen::Vector3d specific_force_frd = Eigen::Vector3d::Zero();    // [m/s^2] (~(0, 0, -g) at rest)
  Eigen::Vector3d angular_velocity_frd = Eigen::Vector3d::Zero();  // [rad/s]

  /// The sensor_msgs/Imu view: orientation of base_link (FLU) in the ENU world, vectors in FLU.
  Eigen::Quaterniond orientationEnuFlu() const { return frames::nedFrdToEnuFlu(q_ned_frd); }
  Eigen::Vector3d linearAccelerationFlu() const { return frames::frdToFlu(specific_force_frd); }
  Eigen::Vector3d angularVelocityFlu() const { return frames::frdToFlu(angular_velocity_frd); }
};

}  // namespace uav_indoor_nav
