#include "uav_indoor_nav/laser_odom/laser_odom_ros.h"

#include <chrono>
#include <cmath>

#include <Eigen/Geometry>

#include "uav_indoor_nav/LaserOdomStatus.h"
#include "uav_indoor_nav/common/frames.h"

namespace uav_indoor_nav {
namespace laser_odom {

namespace {
// Reads a parameter and checks its range; a bad value stops the nodelet with one clear line.
double checkedParam(ros::NodeHandle& pnh, const std::string& name, double def, double lo, double hi) {
  double v = def;
  pnh.param(name, v, def);
  if (!(v >= lo && v <= hi)) {
    ROS_FATAL("laser_odom: parameter ~%s = %g outside [%g, %g]", name.c_str(), v, lo, hi);
    throw std::runtime_error("laser_odom: bad parameter ~" + name);
  }
  return v;
}
}  // namespace

LaserOdomRos::LaserOdomRos(ros::NodeHandle nh, ros::NodeHandle pnh) : nh_(nh), pnh_(pnh) {
  MatcherConfig m;
  KeyframeConfig k;
  m.range_sigma_m = checkedParam(pnh_, "range_sigma_m", m.range_sigma_m, 1e-4, 0.5);
  m.min_points = static_cast<int>(checkedParam(pnh_, "min_points", m.min_points, 10, 100000));
  m.max_match_distance_m = checkedParam(pnh_, "max_match_distance_m", m.max_match_distance_m, 0.01, 5.0);
  m.degenerate_sigma_m = checkedParam(pnh_, "degenerate_sigma_m", m.degenerate_sigma_m, 1e-3, 10.0);
  m.profile_step_m = checkedParam(pnh_, "profile_step_m", m.profile_step_m, 0.0, 0.5);
  m.max_normal_angle_rad =
      checkedParam(pnh_, "max_normal_angle_deg", m.max_normal_angle_rad * 180.0 / M_PI, 1.0, 180.0) * M_PI / 180.0;
  k.max_distance_m = checkedParam(pnh_, "keyframe_distance_m", k.max_distance_m, 0.01, 10.0);
  k.max_angle_rad = checkedParam(pnh_, "keyframe_angle_deg", k.max_angle_rad * 180.0 / M_PI, 0.1, 90.0) * M_PI / 180.0;
  k.min_overlap = checkedParam(pnh_, "keyframe_min_overlap", k.min_overlap, 0.0, 1.0);
  k.max_age_s = checkedParam(pnh_, "keyframe_max_age_s", k.max_age_s, 0.1, 3600.0);
  pnh_.param("keyframe_symmetric", k.symmetric, k.symmetric);
  imu_max_age_s_ = checkedParam(pnh_, "imu_max_age_s", imu_max_age_s_, 0.0, 10.0);
  m.floor_margin_m = checkedParam(pnh_, "floor_margin_m", m.floor_margin_m, 0.01, 2.0);
  height_max_age_s_ = checkedParam(pnh_, "height_max_age_s", height_max_age_s_, 0.0, 10.0);
  height_startup_grace_s_ = checkedParam(pnh_, "height_startup_grace_s", height_startup_grace_s_, 0.0, 60.0);
  pnh_.param("floor_reject", floor_reject_, true);
  pnh_.param<std::string>("frame_id", frame_id_, "laser_odom");
  pnh_.param<std::string>("base_frame", base_frame_, "base_link");
  pnh_.param("level_scan", level_scan_, true);
  pnh_.param("lever_arm_compensation", lever_arm_compensation_, true);
  pnh_.param("use_mount_rotation", use_mount_rotation_, false);
  odometry_ = LaserOdometry(m, k);
  odom_pub_ = nh_.advertise<nav_msgs::Odometry>("laser_odom/odom", 20);
  status_pub_ = nh_.advertise<uav_indoor_nav::LaserOdomStatus>("laser_odom/status", 20);
  const ros::TransportHints nodelay = ros::TransportHints().tcpNoDelay();
  imu_sub_ = nh_.subscribe("imu/data", 200, &LaserOdomRos::imuCb, this, nodelay);
  scan_sub_ = nh_.subscribe("scan", 10, &LaserOdomRos::scanCb, this, nodelay);
  if (floor_reject_) odom_sub_ = nh_.subscribe("odom", 50, &LaserOdomRos::odomCb, this, nodelay);
  if (floor_reject_ || lever_arm_compensation_ || use_mount_rotation_) {
    tf_buffer_ = std::make_unique<tf2_ros::Buffer>();
    tf_listener_ = std::make_unique<tf2_ros::TransformListener>(*tf_buffer_);
  }
}

void LaserOdomRos::odomCb(const nav_msgs::OdometryConstPtr& msg) {
  const double z = msg->pose.pose.position.z;
  if (!std::isfinite(z)) {
    if (warn_.allow("odom non-finite")) ROS_WARN("laser_odom: odom with a non-finite height ignored");
    return;
  }
  std::lock_guard<std::mutex> lock(mutex_);
  height_ = z;
  height_stamp_ = msg->header.stamp.toSec();
  have_height_ = true;
  const auto& v = msg->twist.twist.linear;  // base frame (REP-105 child frame)
  odom_velocity_ = std::isfinite(v.x) && std::isfinite(v.y) ? Eigen::Vector2d(v.x, v.y) : Eigen::Vector2d::Zero();
}

// The laser's height above base_frame_ and its lever arm from TF (once); 0 until it is there.
double LaserOdomRos::laserAboveBase(const std::string& laser_frame, bool may_warn) {
  if (have_mount_ || !tf_buffer_) return laser_above_base_m_;
  try {
    const auto T = tf_buffer_->lookupTransform(base_frame_, laser_frame, ros::Time(0));
    laser_above_base_m_ = T.transform.translation.z;
    const auto& q = T.transform.rotation;
    const Eigen::Quaterniond qm(q.w, q.x, q.y, q.z);
    laser_yaw_in_base_ = frames::quaternionToYaw(qm);
    const auto& t = T.transform.translation;
    lever_arm_ = qm.normalized().conjugate() * Eigen::Vector3d(t.x, t.y, t.z);
    mount_rotation_ = qm.normalized().toRotationMatrix();
    have_mount_ = true;
    const double angle_deg = Eigen::AngleAxisd(mount_rotation_).angle() * 180.0 / M_PI;
    if (!use_mount_rotation_ && angle_deg > 0.2)
      ROS_WARN("laser_odom: the laser's mount in TF (%s <- %s) is turned by %.2f deg; it is not applied "
               "(use_mount_rotation false): the points are taken as level and yaw-aligned with %s",
               base_frame_.c_str(), laser_frame.c_str(), angle_deg, base_frame_.c_str());
  } catch (const tf2::TransformException& e) {
    if (may_warn && warn_.allow("no mount"))
      ROS_WARN("laser_odom: no transform %s <- %s yet (%s); floor rejection and the reported motion take the "
               "laser at %s",
               base_frame_.c_str(), laser_frame.c_str(), e.what(), base_frame_.c_str());
  }
  return laser_above_base_m_;
}

void LaserOdomRos::imuCb(const sensor_msgs::ImuConstPtr& msg) {
  ImuLevelling l;
  if (!imuLevelling(*msg, &l)) {
    if (warn_.allow("imu non-finite")) ROS_WARN("laser_odom: imu/data sample with non-finite rate or orientation ignored");
    return;
  }
  std::lock_guard<std::mutex> lock(mutex_);
  imu_ = l;
  imu_stamp_ = msg->header.stamp.toSec();
  have_imu_ = true;
}

void LaserOdomRos::scanCb(const sensor_msgs::LaserScanConstPtr& msg) {
  const auto t0 = std::chrono::steady_clock::now();
  Scan s = scanFromMsg(*msg);
  std::lock_guard<std::mutex> lock(mutex_);
  if (have_imu_ && std::abs(s.stamp - imu_stamp_) <= imu_max_age_s_) {
    s.yaw_rate = imu_.yaw_rate;
    if (level_scan_) {
      s.roll = imu_.roll;
      s.pitch = imu_.pitch;
    }
  } else {
    if (warn_.allow("no imu"))
      ROS_WARN("laser_odom: no imu/data within %.2f s of the scan: not levelled, not de-skewed", imu_max_age_s_);
  }
  if (!have_first_scan_) {
    have_first_scan_ = true;
    first_scan_stamp_ = s.stamp;
  }
  const bool odom_fresh = have_height_ && std::abs(s.stamp - height_stamp_) <= height_max_age_s_;
  // Looks the mount up once (TF may come after the first scans: no warning in the grace).
  const double above =
      laserAboveBase(msg->header.frame_id, odom_fresh || s.stamp - first_scan_stamp_ > height_startup_grace_s_);
  if (lever_arm_compensation_) s.lever_arm = lever_arm_;
  if (use_mount_rotation_) s.mount_rotation = mount_rotation_;
  if (odom_fresh) {
    // The state's velocity, a guess where the previous match was degenerate (the frame the points
    // are matched in: the body's when the mount turns them, else the laser's).
    s.prior_velocity = use_mount_rotation_ ? odom_velocity_ : Eigen::Rotation2Dd(-laser_yaw_in_base_) * odom_velocity_;
    if (floor_reject_) s.floor_below_m = height_ + above;
  }
  if (floor_reject_ && !odom_fresh) {
    if ((have_height_ || s.stamp - first_scan_stamp_ > height_startup_grace_s_) && warn_.allow("no height")) {
      ROS_WARN("laser_odom: no odom height within %.2f s of the scan: the floor a tilted scan sees is not dropped",
               height_max_age_s_);
    }
  }
  const OdometryStep st = odometry_.addScan(s);
  const double latency_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();

  uav_indoor_nav::LaserOdomStatusPtr status(new uav_indoor_nav::LaserOdomStatus);
  status->header = msg->header;
  status->status = toString(st.status);
  status->points = static_cast<uint32_t>(st.match.matched > 0 ? st.match.matched / std::max(1e-9, st.match.overlap) : 0);
  status->matched = static_cast<uint32_t>(st.match.matched);
  status->overlap = static_cast<float>(st.match.overlap);
  status->residual_m = static_cast<float>(st.match.residual_m);
  status->weakest_sigma_m = static_cast<float>(st.match.weakest_sigma_m);
  status->degenerate = st.status == MatchStatus::kDegenerate;
  status->new_keyframe = st.new_keyframe;
  status->keyframes = static_cast<uint32_t>(st.keyframes);
  status->floor_points = static_cast<uint32_t>(st.floor_points);
  status->latency_ms = static_cast<float>(latency_ms);
  status->message = st.has_increment ? std::string() : st.message;
  if (!st.has_increment && st.status != MatchStatus::kOk)
    if (warn_.allow("no motion " + LogThrottle::kind(st.message)))
      ROS_WARN("laser_odom: scan at %.3f gave no motion: %s", s.stamp, st.message.c_str());

  if (st.has_increment) {
    nav_msgs::OdometryPtr o(new nav_msgs::Odometry);
    odometryMsg(st, msg->header.stamp, frame_id_, msg->header.frame_id, o.get());
    odom_pub_.publish(o);
  }
  status_pub_.publish(status);
}

}  // namespace laser_odom
}  // namespace uav_indoor_nav
