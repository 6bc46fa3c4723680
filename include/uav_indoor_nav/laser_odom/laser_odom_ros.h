// ROS shell of the laser scan-matching odometry: subscribes scan (the shared ConstPtr of the
// manager), imu/data (gyro yaw rate for the de-skew, roll/pitch to level the scan) and odom (the
// estimate's height, to drop the floor a tilted scanner sees; ~floor_reject), publishes
// laser_odom/odom (nav_msgs/Odometry: pose of the laser in the laser_odom frame, twist = the
// relative motion since the previous scan, both with covariance; only for scans that gave one)
// and laser_odom/status for every scan. Only translates; the work is in LaserOdometry.
// The callbacks are serialised on the nodelet's own queue; the mutex guards the state against
// onInit and keeps it correct on a multi-threaded queue.
#pragma once

#include <Eigen/Dense>

#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/LaserScan.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <memory>
#include <mutex>
#include <string>

#include "uav_indoor_nav/common/log_throttle.h"
#include "uav_indoor_nav/laser_odom/scan_matcher.h"
#include "uav_indoor_nav/laser_odom/scan_msg.h"

namespace uav_indoor_nav {
namespace laser_odom {

class LaserOdomRos {
 public:
  LaserOdomRos(ros::NodeHandle nh, ros::NodeHandle pnh);

 private:
  void scanCb(const sensor_msgs::LaserScanConstPtr& msg);
  void imuCb(const sensor_msgs::ImuConstPtr& msg);
  void odomCb(const nav_msgs::OdometryConstPtr& msg);
  double laserAboveBase(const std::string& laser_frame, bool may_warn);  // and lever_arm_ with it

  ros::NodeHandle nh_, pnh_;
  ros::Subscriber scan_sub_, imu_sub_, odom_sub_;
  ros::Publisher odom_pub_, status_pub_;
  std::mutex mutex_;
  LogThrottle warn_{5.0};  // per reason, on wall time (sim time may stand still)
  LaserOdometry odometry_;
  std::string frame_id_;
  bool have_imu_ = false;
  double imu_stamp_ = 0.0;
  ImuLevelling imu_;
  double imu_max_age_s_ = 0.1;
  bool level_scan_ = true;  // level the points with the IMU roll/pitch (false: the scan is already planar)
  bool floor_reject_ = true;  // drop the floor hits of a tilted scan (needs odom's height)
  bool have_height_ = false;
  double height_ = 0.0, height_stamp_ = 0.0;  // base_link above the floor (odom z) [m], its stamp
  Eigen::Vector2d odom_velocity_ = Eigen::Vector2d::Zero();  // odom twist, horizontal, base frame [m/s]
  double height_max_age_s_ = 0.5;
  // No height at all yet within this long of the first scan is the estimator starting, not a
  // fault: not warned about [s].
  double height_startup_grace_s_ = 2.0;
  bool have_first_scan_ = false;
  double first_scan_stamp_ = 0.0;
  std::string base_frame_;
  bool have_mount_ = false;
  double laser_above_base_m_ = 0.0;  // from TF base_frame_ <- the scan's frame
  double laser_yaw_in_base_ = 0.0;   // [rad], from the same transform
  Eigen::Vector3d lever_arm_ = Eigen::Vector3d::Zero();  // the laser in base_frame_, laser axes [m]
  Eigen::Matrix3d mount_rotation_ = Eigen::Matrix3d::Identity();  // R_base_laser from the same transform
  bool use_mount_rotation_ = false;  // turn the points by it (else: the laser taken as level, yaw-aligned)
  bool lever_arm_compensation_ = true;
  std::unique_ptr<tf2_ros::Buffer> tf_buffer_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
};

}  // namespace laser_odom
}  // namespace uav_indoor_nav
