// MirrorHeightNodelet: the laser's height mirror (laser_odom/mirror_height.h) in the manager.
// In: scan (the raw scan, mirror beams included), imu/data (roll/pitch). Out: range/down
// (sensor_msgs/Range along base_link's down axis, so the estimator's (range) cos(tilt) is the
// height; only for scans whose mirror beams agree) and scan_planar (the scan with the mirror
// beams NaN, for the planner and the scan matcher). The laser's mount from TF (base_frame).
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <ros/ros.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/LaserScan.h>
#include <sensor_msgs/Range.h>
#include <tf2_eigen/tf2_eigen.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <algorithm>
#include <memory>
#include <mutex>

#include "uav_indoor_nav/common/log_throttle.h"
#include "uav_indoor_nav/common/frames.h"
#include "uav_indoor_nav/laser_odom/mirror_height.h"

namespace uav_indoor_nav {

class MirrorHeightNodelet : public nodelet::Nodelet {
 private:
  void onInit() override {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    mirror_.readParams(pnh);
    pnh.param("min_beams", params_.min_beams, params_.min_beams);
    pnh.param("max_spread_m", params_.max_spread_m, params_.max_spread_m);
    pnh.param("max_tilt_deg", params_.max_tilt_deg, params_.max_tilt_deg);
    pnh.param("imu_max_age_s", imu_max_age_s_, imu_max_age_s_);
    pnh.param<std::string>("base_frame", base_frame_, "base_link");
    double warn_period_s = 5.0;
    pnh.param("warn_period_s", warn_period_s, warn_period_s);
    throttle_ = std::make_unique<LogThrottle>(std::max(0.0, warn_period_s));
    const std::string e = mirror_.check(1 << 20);
    if (!e.empty() || params_.min_beams < 1 || params_.min_beams > mirror_.beams || !(params_.max_spread_m > 0.0) ||
        !(params_.max_tilt_deg > 0.0 && params_.max_tilt_deg < 90.0) || !(imu_max_age_s_ > 0.0)) {
      NODELET_FATAL("mirror_height: bad parameters (%s; min_beams in [1, mirror_beams], max_spread_m > 0, "
                    "max_tilt_deg in (0, 90), imu_max_age_s > 0)", e.empty() ? "geometry ok" : e.c_str());
      throw std::runtime_error("mirror_height: bad parameters");
    }
    tf_buffer_ = std::make_unique<tf2_ros::Buffer>();
    tf_listener_ = std::make_unique<tf2_ros::TransformListener>(*tf_buffer_, nh);
    range_pub_ = nh.advertise<sensor_msgs::Range>("range/down", 20);
    scan_pub_ = nh.advertise<sensor_msgs::LaserScan>("scan_planar", 5);
    const ros::TransportHints nodelay = ros::TransportHints().tcpNoDelay();
    imu_sub_ = nh.subscribe("imu/data", 50, &MirrorHeightNodelet::onImu, this, nodelay);
    scan_sub_ = nh.subscribe("scan", 5, &MirrorHeightNodelet::onScan, this, nodelay);
    NODELET_INFO("mirror_height: beams %d..%d deflected %.1f deg at %.3f m -> range/down, scan_planar",
                 mirror_.first_beam, mirror_.first_beam + mirror_.beams - 1, mirror_.deflection_deg,
                 mirror_.mirror_distance_m);
  }

  void onImu(const sensor_msgs::ImuConstPtr& m) {
    const auto& q = m->orientation;
    const Eigen::Quaterniond qe(q.w, q.x, q.y, q.z);
    if (!frames::usableQuaternion(qe)) {
      if (throttle_->allow("imu")) NODELET_WARN("mirror_height: imu/data with a non-finite or zero orientation ignored");
      return;
    }
    std::lock_guard<std::mutex> l(mutex_);
    R_ = qe.normalized().toRotationMatrix();  // FLU in ENU; the height needs its last row only (no yaw)
    imu_t_ = m->header.stamp.toSec();
    have_imu_ = true;
  }

  // The height goes out before scan_planar: a lock-stepped simulator that waits for the answers
  // to scan_planar then knows range/down of the same scan is already queued for the estimator.
  void onScan(const sensor_msgs::LaserScanConstPtr& m) {
    sensor_msgs::LaserScanPtr planar(new sensor_msgs::LaserScan(*m));
    laser_odom::maskMirrorBeams(mirror_, planar->ranges);
    if (sensor_msgs::RangePtr r = height(m)) range_pub_.publish(r);
    scan_pub_.publish(planar);
  }

  sensor_msgs::RangePtr height(const sensor_msgs::LaserScanConstPtr& m) {
    const std::string e = mirror_.check(static_cast<int>(m->ranges.size()));
    if (!e.empty()) {
      if (throttle_->allow("geometry")) NODELET_ERROR("mirror_height: scan of %zu beams: %s; no height", m->ranges.size(), e.c_str());
      return nullptr;
    }
    if (!have_mount_) {
      try {
        T_base_laser_ = tf2::transformToEigen(tf_buffer_->lookupTransform(base_frame_, m->header.frame_id, ros::Time(0)));
        have_mount_ = true;
      } catch (const tf2::TransformException& ex) {
        if (throttle_->allow("tf"))
          NODELET_WARN("mirror_height: no transform %s <- %s yet (%s); no height", base_frame_.c_str(),
                       m->header.frame_id.c_str(), ex.what());
        return nullptr;
      }
    }
    Eigen::Matrix3d R;
    {
      std::lock_guard<std::mutex> l(mutex_);
      if (!have_imu_ || std::abs(m->header.stamp.toSec() - imu_t_) > imu_max_age_s_) {
        if (throttle_->allow("imu_age"))
          NODELET_WARN("mirror_height: no imu/data within %.2f s of the scan at %.3f; no height", imu_max_age_s_,
                       m->header.stamp.toSec());
        return nullptr;
      }
      R = R_;
    }
    const laser_odom::MirrorHeight h = laser_odom::mirrorHeight(m->ranges.data(), m->ranges.size(), m->angle_min,
                                                                m->angle_increment, mirror_, params_, R, T_base_laser_);
    if (h.status != laser_odom::MirrorStatus::kOk) {
      std::size_t held = 0;
      if (throttle_->allow(toString(h.status), &held))
        NODELET_WARN("mirror_height: %s (%d of %d returned, spread %.3f m); no height (%zu more since the last warning)",
                     toString(h.status), h.used, mirror_.beams, h.spread_m, held);
      return nullptr;
    }
    sensor_msgs::RangePtr r(new sensor_msgs::Range);
    r->header.stamp = m->header.stamp;
    r->header.frame_id = base_frame_;
    r->radiation_type = sensor_msgs::Range::INFRARED;
    r->field_of_view = static_cast<float>(mirror_.beams * m->angle_increment);
    r->min_range = 0.0f;
    r->max_range = m->range_max;
    r->range = static_cast<float>(h.height_m / R(2, 2));  // along the body's down axis
    return r;
  }

  LaserMirror mirror_;
  laser_odom::MirrorHeightParams params_;
  double imu_max_age_s_ = 0.1;
  std::string base_frame_;
  std::unique_ptr<tf2_ros::Buffer> tf_buffer_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  ros::Publisher range_pub_, scan_pub_;
  ros::Subscriber imu_sub_, scan_sub_;
  std::mutex mutex_;
  Eigen::Matrix3d R_ = Eigen::Matrix3d::Identity();
  double imu_t_ = 0.0;
  bool have_imu_ = false, have_mount_ = false;
  Eigen::Isometry3d T_base_laser_ = Eigen::Isometry3d::Identity();
  std::unique_ptr<LogThrottle> throttle_;  // ~warn_period_s per kind of warning (0: every one)
};

}  // namespace uav_indoor_nav

PLUGINLIB_EXPORT_CLASS(uav_indoor_nav::MirrorHeightNodelet, nodelet::Nodelet)
