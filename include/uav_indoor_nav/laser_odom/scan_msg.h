// sensor_msgs/LaserScan and sensor_msgs/Imu as the scan matcher takes them. Shared by
// LaserOdomNodelet and bag_laser_odom (which replays a flight as the nodelet saw it).
#pragma once

#include <sensor_msgs/Imu.h>
#include <sensor_msgs/LaserScan.h>

#include <cmath>

#include "uav_indoor_nav/common/frames.h"
#include "uav_indoor_nav/laser_odom/scan_matcher.h"

namespace uav_indoor_nav {
namespace laser_odom {

/// The scan's geometry and ranges; motion and levelling are left at zero (see ImuLevelling).
inline Scan scanFromMsg(const sensor_msgs::LaserScan& m) {
  Scan s;
  s.stamp = m.header.stamp.toSec();
  s.angle_min = m.angle_min;
  s.angle_increment = m.angle_increment;
  s.time_increment = m.time_increment;
  s.range_min = m.range_min;
  s.range_max = m.range_max;
  s.ranges = m.ranges;
  return s;
}

/// What an IMU sample gives a scan: roll/pitch of the FLU body in ENU [rad] (the laser is
/// mounted level, yaw-aligned with base_link) and the yaw rate [rad/s].
struct ImuLevelling {
  double roll = 0.0, pitch = 0.0, yaw_rate = 0.0;
};

/// False (out untouched) for a non-finite rate or an unusable orientation.
inline bool imuLevelling(const sensor_msgs::Imu& m, ImuLevelling* out) {
  const auto& q = m.orientation;
  const Eigen::Quaterniond qe(q.w, q.x, q.y, q.z);
  if (!std::isfinite(m.angular_velocity.z) || !frames::usableQuaternion(qe)) return false;
  const frames::Euler e = frames::matrixToEuler(qe.normalized().toRotationMatrix());
  out->roll = e.roll;
  out->pitch = e.pitch;
  out->yaw_rate = m.angular_velocity.z;
  return true;
}

}  // namespace laser_odom
}  // namespace uav_indoor_nav
