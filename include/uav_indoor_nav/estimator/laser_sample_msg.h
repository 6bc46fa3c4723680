// laser_odom/odom (nav_msgs/Odometry: pose in the laser odometry frame, twist = the motion since
// the previous scan, both with covariances) as the estimator's LaserSample. Shared by the
// estimator nodelet and the offline bag replay.
#pragma once

#include <nav_msgs/Odometry.h>

#include "uav_indoor_nav/common/frames.h"
#include "uav_indoor_nav/estimator/state_estimator.h"

namespace uav_indoor_nav {
namespace estimator {

inline LaserSample laserSampleFromOdometry(const nav_msgs::Odometry& o) {
  LaserSample l;
  l.t = o.header.stamp.toSec();
  l.velocity_flu = Eigen::Vector2d(o.twist.twist.linear.x, o.twist.twist.linear.y);
  const auto& c = o.twist.covariance;  // row-major 6x6, (x y z rx ry rz), laser frame (FLU)
  l.covariance << c[0], c[1], c[6], c[7];
  const auto& q = o.pose.pose.orientation;
  l.yaw_enu = frames::quaternionToYaw(Eigen::Quaterniond(q.w, q.x, q.y, q.z));
  l.position = Eigen::Vector2d(o.pose.pose.position.x, o.pose.pose.position.y);
  const auto& pc = o.pose.covariance;
  l.position_covariance << pc[0], pc[1], pc[6], pc[7];
  l.has_position = true;
  return l;
}

}  // namespace estimator
}  // namespace uav_indoor_nav
