// sensor_msgs/LaserScan and sensor_msgs/Imu as the scan matcher takes them, and its step as
// nav_msgs/Odometry. Shared by LaserOdomNodelet and bag_laser_odom (which replays a flight as
// the nodelet saw it).
#pragma once

#include <nav_msgs/Odometry.h>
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

/// laser_odom/odom of a step with an increment (OdometryStep::has_increment): the pose in the
/// odometry frame, the twist the mean velocity since the previous scan in the laser frame, the
/// covariances of (x, y, yaw), the unobserved axes 1e6.
inline void odometryMsg(const OdometryStep& st, const ros::Time& stamp, const std::string& frame_id,
                        const std::string& child_frame_id, nav_msgs::Odometry* o) {
  o->header.stamp = stamp;
  o->header.frame_id = frame_id;
  o->child_frame_id = child_frame_id;
  o->pose.pose.position.x = st.pose.x;
  o->pose.pose.position.y = st.pose.y;
  o->pose.pose.orientation.z = std::sin(0.5 * st.pose.yaw);
  o->pose.pose.orientation.w = std::cos(0.5 * st.pose.yaw);
  const int idx[3] = {0, 1, 5};  // x, y, yaw of (x, y, z, roll, pitch, yaw)
  for (int i = 0; i < 6; ++i) o->pose.covariance[i * 7] = o->twist.covariance[i * 7] = 1e6;
  const double dt = st.dt;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) {
      o->pose.covariance[idx[a] * 6 + idx[b]] = st.pose_covariance(a, b);
      o->twist.covariance[idx[a] * 6 + idx[b]] = st.increment_covariance(a, b) / (dt * dt);
    }
  o->twist.twist.linear.x = st.increment.x / dt;
  o->twist.twist.linear.y = st.increment.y / dt;
  o->twist.twist.angular.z = st.increment.yaw / dt;
}

}  // namespace laser_odom
}  // namespace uav_indoor_nav
