#include "uav_indoor_nav/flow/flow_ros.h"

#include "uav_indoor_nav/common/zero_copy_ledger.h"

#include <cv_bridge/cv_bridge.h>
#include <sensor_msgs/image_encodings.h>
#include <tf2_eigen/tf2_eigen.h>

#include <chrono>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace uav_indoor_nav {
namespace flow {

namespace enc = sensor_msgs::image_encodings;

FlowRos::FlowRos(ros::NodeHandle nh, ros::NodeHandle pnh)
    : nh_(nh), pnh_(pnh), tf_listener_(tf_buffer_) {
  pnh_.param<std::string>("base_frame", base_frame_, "base_link");
  pnh_.param<std::string>("camera_frame", camera_frame_, "camera_optical");
  pnh_.param("mount_wait_s", mount_wait_s_, 1.0);
  pnh_.param("baro_initial_height_m", baro_initial_height_, 1.5);
  pnh_.param("baro_tau_s", baro_tau_s_, 0.5);
  double imu_max_gap = 0.05, imu_max_extrapolation = 0.02, height_max_hold = 0.2;
  pnh_.param("imu_max_gap_s", imu_max_gap, imu_max_gap);
  pnh_.param("imu_max_extrapolation_s", imu_max_extrapolation, imu_max_extrapolation);
  pnh_.param("height_max_hold_s", height_max_hold, height_max_hold);
  attitude_ = AttitudeBuffer(imu_max_gap, imu_max_extrapolation);
  odom_height_ = ScalarBuffer(0.2, height_max_hold);
  baro_height_ = ScalarBuffer(0.2, height_max_hold);
  flow_.reset(new FlowVelocity(cfg_, intrinsics_, CameraMounting::lookingDown()));

  twist_pub_ = nh_.advertise<geometry_msgs::TwistWithCovarianceStamped>("flow/twist", 100);
  status_pub_ = nh_.advertise<uav_indoor_nav::FlowStatus>("flow/status", 100);
  reconfigure_.reset(
      new dynamic_reconfigure::Server<uav_indoor_nav::FlowConfig>(reconfigure_mutex_, pnh_));
  reconfigure_->setCallback(
      [this](uav_indoor_nav::FlowConfig& c, uint32_t level) { reconfigureCb(c, level); });

  const auto nodelay = ros::TransportHints().tcpNoDelay();
  image_sub_ = nh_.subscribe("camera/image_raw", 5, &FlowRos::imageCb, this, nodelay);
  info_sub_ = nh_.subscribe("camera/camera_info", 5, &FlowRos::cameraInfoCb, this, nodelay);
  imu_sub_ = nh_.subscribe("imu/data", 200, &FlowRos::imuCb, this, nodelay);
  odom_sub_ = nh_.subscribe("odom", 50, &FlowRos::odomCb, this, nodelay);
  baro_sub_ = nh_.subscribe("baro/pressure", 50, &FlowRos::baroCb, this, nodelay);
}

void FlowRos::reconfigureCb(uav_indoor_nav::FlowConfig& c, uint32_t) {
  std::lock_guard<std::mutex> lock(mutex_);
  cfg_.max_features = c.max_features;
  cfg_.quality_level = c.quality_level;
  cfg_.min_distance_px = c.min_distance_px;
  cfg_.detect_level = c.detect_level;
  cfg_.topup_fraction = c.topup_fraction;
  cfg_.redetect_every_frame = c.redetect_every_frame;
  cfg_.lk_window_px = c.lk_window_px | 1;
  cfg_.lk_levels = c.lk_levels;
  cfg_.fb_max_px = c.fb_max_px;
  cfg_.ransac_px = c.ransac_px;
  cfg_.huber_px = c.huber_px;
  if (!methodFromName(c.method, &cfg_.method))
    ROS_WARN("flow: unknown method '%s' (paper, constrained, joint): keeping '%s'", c.method.c_str(),
             methodName(cfg_.method));
  cfg_.imu_rotation_sigma_rad = c.imu_rotation_sigma_rad;
  cfg_.gyro_rotation_sigma_rad = c.gyro_rotation_sigma_rad;
  if (!rotationSourceFromName(c.rotation_source, &cfg_.rotation_source))
    ROS_WARN("flow: unknown rotation_source '%s' (attitude, gyro): keeping '%s'",
             c.rotation_source.c_str(), rotationSourceName(cfg_.rotation_source));
  cfg_.min_inliers = c.min_inliers;
  cfg_.min_contrast = c.min_contrast;
  cfg_.max_residual_px = c.max_residual_px;
  flow_->setConfig(cfg_);
}

void FlowRos::cameraInfoCb(const sensor_msgs::CameraInfoConstPtr& msg) {
  std::lock_guard<std::mutex> lock(mutex_);
  CameraIntrinsics k;
  k.fx = msg->K[0];
  k.fy = msg->K[4];
  k.cx = msg->K[2];
  k.cy = msg->K[5];
  k.width = static_cast<int>(msg->width);
  k.height = static_cast<int>(msg->height);
  if (!(k.fx > 0.0) || !(k.fy > 0.0) || k.width <= 0 || k.height <= 0) {
    ROS_WARN_THROTTLE(5.0, "flow: camera_info with fx %.1f fy %.1f size %dx%d ignored", k.fx, k.fy,
                      k.width, k.height);
    return;
  }
  for (double d : msg->D)
    if (d != 0.0) {
      ROS_WARN_THROTTLE(30.0, "flow: camera_info has distortion; images are taken as rectified");
      break;
    }
  intrinsics_ = k;
  have_info_ = true;
  flow_->setIntrinsics(k);
}

void FlowRos::imuCb(const sensor_msgs::ImuConstPtr& msg) {
  const auto& o = msg->orientation;
  const auto& w = msg->angular_velocity;
  std::lock_guard<std::mutex> lock(mutex_);
  if (!attitude_.add(msg->header.stamp.toSec(), Eigen::Quaterniond(o.w, o.x, o.y, o.z),
                     Eigen::Vector3d(w.x, w.y, w.z)))
    ROS_WARN_THROTTLE(5.0, "flow: imu/data sample at %.3f ignored (stamp not increasing or not finite)",
                      msg->header.stamp.toSec());
}

void FlowRos::odomCb(const nav_msgs::OdometryConstPtr& msg) {
  std::lock_guard<std::mutex> lock(mutex_);
  odom_height_.add(msg->header.stamp.toSec(), msg->pose.pose.position.z);
}

void FlowRos::baroCb(const sensor_msgs::FluidPressureConstPtr& msg) {
  const double t = msg->header.stamp.toSec(), p = msg->fluid_pressure;
  if (!(p > 0.0)) return;
  std::lock_guard<std::mutex> lock(mutex_);
  if (!baro_p0_set_) {
    baro_p0_ = p;
    baro_p0_set_ = true;
  }
  // eq. 13 (up positive), relative to the first sample, which is taken at the initial height.
  const double h = baro_initial_height_ + 44307.0 * (1.0 - std::pow(p / baro_p0_, 0.1902));
  if (baro_last_t_ < 0.0 || t <= baro_last_t_) {
    baro_filtered_ = h;
  } else {
    const double a = std::min(1.0, (t - baro_last_t_) / baro_tau_s_);
    baro_filtered_ += a * (h - baro_filtered_);
  }
  baro_last_t_ = t;
  baro_height_.add(t, baro_filtered_);
}

bool FlowRos::heightAt(double t, double* h, std::string* why) {
  if (odom_height_.lookup(t, h) == LookupStatus::kOk) return true;
  const LookupStatus b = baro_height_.lookup(t, h);
  if (b == LookupStatus::kOk) {
    if (!odom_height_.empty())
      ROS_WARN_THROTTLE(5.0, "flow: odom height not available at %.3f: using barometer height", t);
    return true;
  }
  *why = std::string("no height from odom or baro/pressure (") + lookupStatusName(b) + ")";
  return false;
}

void FlowRos::updateMounting() {
  if (have_mount_) return;
  try {
    const geometry_msgs::TransformStamped tf =
        tf_buffer_.lookupTransform(base_frame_, camera_frame_, ros::Time(0));
    const Eigen::Isometry3d iso = tf2::transformToEigen(tf);
    CameraMounting m;
    m.R_bc = iso.rotation();
    m.t_bc = iso.translation();
    flow_->setMounting(m);
    have_mount_ = true;
    ROS_INFO("flow: camera mounting %s -> %s from TF, t = (%.3f, %.3f, %.3f)", base_frame_.c_str(),
             camera_frame_.c_str(), m.t_bc.x(), m.t_bc.y(), m.t_bc.z());
  } catch (const tf2::TransformException& e) {
    if (latest_image_t_ - first_image_t_ < mount_wait_s_) return;  // static TF may be on its way
    ROS_WARN_THROTTLE(10.0,
                      "flow: no TF %s -> %s (%s): using the default mounting, looking straight "
                      "down at the body origin",
                      base_frame_.c_str(), camera_frame_.c_str(), e.what());
  }
}

void FlowRos::imageCb(const sensor_msgs::ImageConstPtr& msg) {
  const auto wall0 = std::chrono::steady_clock::now();
  ZeroCopyLedger::instance().noteReceived(image_sub_.getTopic(), "flow", msg);
  uav_indoor_nav::FlowStatusPtr status(new uav_indoor_nav::FlowStatus);
  status->header = msg->header;
  std::lock_guard<std::mutex> lock(mutex_);
  auto finish = [&](const std::string& why) {
    status->quality = 0.0f;
    status->message = why;
    status->latency_ms = static_cast<float>(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - wall0).count());
    ZeroCopyLedger::instance().notePublished(status_pub_.getTopic(), status);
    status_pub_.publish(status);
  };
  const double t = msg->header.stamp.toSec();
  cv_bridge::CvImageConstPtr shared;
  cv::Mat gray;
  try {
    if (msg->encoding == enc::MONO8) {
      shared = cv_bridge::toCvShare(msg);  // zero-copy view of the message's buffer
      gray = shared->image;
    } else if (msg->encoding == enc::BGR8 || msg->encoding == enc::RGB8) {
      shared = cv_bridge::toCvShare(msg);
      cv::cvtColor(shared->image, gray,
                   msg->encoding == enc::BGR8 ? cv::COLOR_BGR2GRAY : cv::COLOR_RGB2GRAY);
    } else {
      ROS_WARN_THROTTLE(5.0, "flow: image encoding '%s' not supported (mono8, bgr8, rgb8)",
                        msg->encoding.c_str());
      finish("unsupported encoding " + msg->encoding);
      return;
    }
  } catch (const cv_bridge::Exception& e) {
    ROS_WARN_THROTTLE(5.0, "flow: cv_bridge: %s", e.what());
    finish(std::string("cv_bridge: ") + e.what());
    return;
  }
  if (!have_info_) {
    ROS_WARN_THROTTLE(5.0, "flow: no camera/camera_info yet: no velocity");
    finish("no camera_info");
    return;
  }
  if (first_image_t_ < 0.0) first_image_t_ = t;
  latest_image_t_ = t;
  updateMounting();
  FrameInfo info;
  info.stamp = t;
  const LookupStatus a = attitude_.lookup(t, &info.q_wb);
  info.has_attitude = a == LookupStatus::kOk;
  double t_prev = 0.0;
  LookupStatus g = LookupStatus::kEmpty;
  if (flow_->previousStamp(&t_prev) && t_prev < t) {
    g = attitude_.integrateRates(t_prev, t, &info.q_from_previous);
    info.has_gyro_rotation = g == LookupStatus::kOk;
  }
  std::string height_why;
  info.has_height = heightAt(t, &info.height_m, &height_why);
  const FlowResult r = flow_->process(gray, info);
  status->features = static_cast<uint32_t>(r.features);
  status->inliers = static_cast<uint32_t>(r.inliers);
  status->residual_px = static_cast<float>(r.residual_px);
  if (!r.valid) {
    std::string why = r.message;
    if (!info.has_attitude) why += std::string("; imu/data: ") + lookupStatusName(a);
    if (cfg_.rotation_source == RotationSource::kGyro && !info.has_gyro_rotation)
      why += std::string("; gyro: ") + lookupStatusName(g);
    if (!info.has_height) why += "; " + height_why;
    if (why.rfind("first frame", 0) != 0)
      ROS_WARN_THROTTLE(2.0, "flow: frame at %.3f gave no velocity: %s", t, why.c_str());
    finish(why);
    return;
  }
  geometry_msgs::TwistWithCovarianceStampedPtr tw(new geometry_msgs::TwistWithCovarianceStamped);
  tw->header.stamp = ros::Time(r.stamp);
  tw->header.frame_id = base_frame_;
  tw->twist.twist.linear.x = r.velocity_body.x();
  tw->twist.twist.linear.y = r.velocity_body.y();
  tw->twist.twist.linear.z = r.velocity_body.z();
  tw->twist.twist.angular.x = r.angular_velocity_body.x();
  tw->twist.twist.angular.y = r.angular_velocity_body.y();
  tw->twist.twist.angular.z = r.angular_velocity_body.z();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) tw->twist.covariance[6 * i + j] = r.velocity_cov(i, j);
  const double dt = 2.0 * (t - r.stamp);
  const double sw = std::sqrt(2.0) * cfg_.rotationSigma() / std::max(dt, 1e-3);
  for (int i = 3; i < 6; ++i) tw->twist.covariance[6 * i + i] = sw * sw;
  ZeroCopyLedger::instance().notePublished(twist_pub_.getTopic(), tw);
  twist_pub_.publish(tw);  // before the status, so a lock-stepped reader sees both
  status->quality = static_cast<float>(r.quality);
  status->latency_ms = static_cast<float>(
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - wall0).count());
  ZeroCopyLedger::instance().notePublished(status_pub_.getTopic(), status);
  status_pub_.publish(status);
}

}  // namespace flow
}  // namespace uav_indoor_nav
