#include "uav_indoor_nav/flow/flow_ros.h"

#include "uav_indoor_nav/common/checked_param.h"
#include "uav_indoor_nav/common/zero_copy_ledger.h"

#include <cv_bridge/cv_bridge.h>
#include <sensor_msgs/image_encodings.h>
#include <tf2_eigen/tf2_eigen.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <opencv2/imgproc.hpp>

namespace uav_indoor_nav {
namespace flow {

namespace enc = sensor_msgs::image_encodings;

FlowRos::FlowRos(ros::NodeHandle nh, ros::NodeHandle pnh)
    : nh_(nh), pnh_(pnh), updater_(nh, pnh), tf_listener_(tf_buffer_) {
  pnh_.param<std::string>("base_frame", base_frame_, "base_link");
  pnh_.param<std::string>("camera_frame", camera_frame_, "camera_optical");
  mount_wait_s_ = checkedParam(pnh_, "flow", "mount_wait_s", 1.0, 0.0, 60.0);
  baro_initial_height_ = checkedParam(pnh_, "flow", "baro_initial_height_m", 1.5, -100.0, 100.0);
  baro_tau_s_ = checkedParam(pnh_, "flow", "baro_tau_s", 0.5, 1e-3, 60.0);
  const int baro_samples = static_cast<int>(checkedParam(pnh_, "flow", "baro_init_samples", 25, 1, 10000));
  baro_reference_ = estimator::BaroReference(static_cast<std::size_t>(baro_samples));
  const double imu_max_gap = checkedParam(pnh_, "flow", "imu_max_gap_s", 0.05, 1e-3, 1.0);
  const double imu_max_extrapolation = checkedParam(pnh_, "flow", "imu_max_extrapolation_s", 0.02, 0.0, 0.5);
  const double height_max_hold = checkedParam(pnh_, "flow", "height_max_hold_s", 0.2, 1e-3, 10.0);
  FrameQueueConfig qc;
  qc.max_wait_s = checkedParam(pnh_, "flow", "imu_wait_s", 0.1, 0.0, 2.0);
  qc.max_wait_wall_s = checkedParam(pnh_, "flow", "imu_wait_wall_s", 0.5, 0.0, 10.0);
  qc.max_extrapolation_s = imu_max_extrapolation;
  qc.max_frames = static_cast<std::size_t>(checkedParam(pnh_, "flow", "max_queued_frames", 10, 1, 100));
  queue_.setConfig(qc);
  time_offset_s_ = checkedParam(pnh_, "flow", "time_offset_s", 0.0, -0.5, 0.5);
  pnh_.param("estimate_time_offset", estimate_time_offset_, false);
  TimeOffsetConfig oc;
  oc.span_s = checkedParam(pnh_, "flow", "time_offset_span_s", oc.span_s, 0.002, 0.2);
  oc.min_intervals = static_cast<int>(checkedParam(pnh_, "flow", "time_offset_min_intervals", oc.min_intervals, 10, 100000));
  oc.min_rise = checkedParam(pnh_, "flow", "time_offset_min_rise", oc.min_rise, 1e-3, 1e3);
  oc.max_offset_s = checkedParam(pnh_, "flow", "time_offset_max_s", oc.max_offset_s, 1e-3, 0.5);
  oc.min_height_m = checkedParam(pnh_, "flow", "time_offset_min_height_m", oc.min_height_m, 0.0, 100.0);
  oc.step_s = std::min(oc.step_s, oc.span_s / 2.0);
  time_offset_min_correction_s_ = checkedParam(pnh_, "flow", "time_offset_min_correction_s", 0.001, 0.0, 0.1);
  offset_estimator_ = TimeOffsetEstimator(oc, CameraMounting::lookingDown());
  attitude_ = AttitudeBuffer(imu_max_gap, imu_max_extrapolation);
  odom_height_ = ScalarBuffer(0.2, height_max_hold);
  baro_height_ = ScalarBuffer(0.2, height_max_hold);
  flow_.reset(new FlowVelocity(cfg_, intrinsics_, CameraMounting::lookingDown()));
  wait_ms_.reserve(1000);

  twist_pub_ = nh_.advertise<geometry_msgs::TwistWithCovarianceStamped>("flow/twist", 100);
  status_pub_ = nh_.advertise<uav_indoor_nav::FlowStatus>("flow/status", 100);
  reconfigure_.reset(
      new dynamic_reconfigure::Server<uav_indoor_nav::FlowConfig>(reconfigure_mutex_, pnh_));
  reconfigure_->setCallback(
      [this](uav_indoor_nav::FlowConfig& c, uint32_t level) { reconfigureCb(c, level); });
  updater_.setHardwareID("flow");
  updater_.add("flow", this, &FlowRos::diagnose);
  // Wall timers: the wait's safety net and diagnostics keep going when sim time stands still.
  wait_timer_ = nh_.createWallTimer(ros::WallDuration(0.01), [this](const ros::WallTimerEvent&) {
    std::lock_guard<std::mutex> lock(mutex_);
    releaseFrames();
  });
  const double diag_period = checkedParam(pnh_, "flow", "diagnostic_period", 1.0, 0.01, 3600.0);
  diag_timer_ = nh_.createWallTimer(ros::WallDuration(diag_period),
                                    [this](const ros::WallTimerEvent&) { updater_.force_update(); });

  const auto nodelay = ros::TransportHints().tcpNoDelay();
  image_sub_ = nh_.subscribe("camera/image_raw", 10, &FlowRos::imageCb, this, nodelay);
  info_sub_ = nh_.subscribe("camera/camera_info", 5, &FlowRos::cameraInfoCb, this, nodelay);
  imu_sub_ = nh_.subscribe("imu/data", 200, &FlowRos::imuCb, this, nodelay);
  odom_sub_ = nh_.subscribe("odom", 200, &FlowRos::odomCb, this, nodelay);
  baro_sub_ = nh_.subscribe("baro/pressure", 100, &FlowRos::baroCb, this, nodelay);
  ROS_INFO("flow: images wait up to %.0f ms (stamp time; %.0f ms wall) for imu/data covering "
           "them; attitude extrapolated at most %.0f ms; camera-IMU time offset %.1f ms%s",
           1e3 * qc.max_wait_s, 1e3 * qc.max_wait_wall_s, 1e3 * imu_max_extrapolation,
           1e3 * time_offset_s_, estimate_time_offset_ ? ", estimated online" : "");
}

double FlowRos::wallNow() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

void FlowRos::diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat) {
  std::lock_guard<std::mutex> lock(mutex_);
  stat.add("images", n_images_);
  stat.add("velocities", n_valid_);
  stat.add("released covered by imu/data", n_covered_);
  stat.add("released at stamp (imu not due yet)", n_at_stamp_);
  stat.add("imu wait timed out", n_timed_out_);
  stat.add("imu wait timed out, no attitude (lost)", n_timed_out_lost_);
  stat.add("refused: stamp not after a processed frame", n_refused_order_);
  stat.add("queued now", queue_.size());
  stat.add("camera-IMU time offset [ms]", 1e3 * time_offset_s_);
  stat.add("time offset corrections", n_offset_corrections_);
  if (estimate_time_offset_) stat.add("time offset estimate", offset_status_);
  std::vector<double> w = wait_ms_;
  if (!w.empty()) {
    std::sort(w.begin(), w.end());
    stat.add("wait median [ms, wall]", w[w.size() / 2]);
    stat.add("wait p99 [ms, wall]", w[std::min(w.size() - 1, w.size() * 99 / 100)]);
  }
  if (n_images_ == 0)
    stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "no images yet");
  else if (n_timed_out_lost_ > 0 || n_refused_order_ > 0)
    stat.summaryf(diagnostic_msgs::DiagnosticStatus::WARN,
                  "%zu frames lost to imu/data timeouts, %zu refused out of order",
                  n_timed_out_lost_, n_refused_order_);
  else
    stat.summary(diagnostic_msgs::DiagnosticStatus::OK, "running");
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
  cfg_.reject_identical_frames = c.reject_identical_frames;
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
  if (!(k.fx > 0.0) || !(k.fy > 0.0) || !std::isfinite(k.fx) || !std::isfinite(k.fy) ||
      !std::isfinite(k.cx) || !std::isfinite(k.cy) || k.width <= 0 || k.height <= 0) {
    if (warn_.allow("camera_info intrinsics", 5.0))
      ROS_WARN("flow: camera_info with fx %.1f fy %.1f size %dx%d ignored", k.fx, k.fy,
               k.width, k.height);
    return;
  }
  k.D.assign(msg->D.begin(), msg->D.end());
  bool finite = true;
  for (double d : k.D) finite = finite && std::isfinite(d);
  const bool known_model = msg->distortion_model == "plumb_bob" ||
                           msg->distortion_model == "rational_polynomial" ||
                           msg->distortion_model.empty();
  if (!finite || (k.distorted() && (!known_model || (k.D.size() != 4 && k.D.size() != 5 &&
                                                    k.D.size() != 8 && k.D.size() != 12 &&
                                                    k.D.size() != 14)))) {
    if (warn_.allow("camera_info distortion", 5.0))
      ROS_WARN("flow: camera_info distortion '%s' with %zu coefficients%s ignored",
               msg->distortion_model.c_str(), k.D.size(), finite ? "" : " (not finite)");
    return;
  }
  if (k.distorted() && (!have_info_ || !intrinsics_.distorted()))
    ROS_INFO("flow: camera_info has %s distortion (k1 %.3f): tracked points are undistorted",
             msg->distortion_model.c_str(), k.D[0]);
  intrinsics_ = k;
  have_info_ = true;
  flow_->setIntrinsics(k);
  releaseFrames();
}

void FlowRos::imuCb(const sensor_msgs::ImuConstPtr& msg) {
  const auto& o = msg->orientation;
  const auto& w = msg->angular_velocity;
  std::lock_guard<std::mutex> lock(mutex_);
  if (!attitude_.add(msg->header.stamp.toSec(), Eigen::Quaterniond(o.w, o.x, o.y, o.z),
                     Eigen::Vector3d(w.x, w.y, w.z)))
    if (warn_.allow("imu/data stamp", 5.0))
      ROS_WARN("flow: imu/data sample at %.3f ignored (stamp not increasing or not finite)",
               msg->header.stamp.toSec());
  releaseFrames();
}

void FlowRos::odomCb(const nav_msgs::OdometryConstPtr& msg) {
  std::lock_guard<std::mutex> lock(mutex_);
  odom_height_.add(msg->header.stamp.toSec(), msg->pose.pose.position.z);
}

void FlowRos::baroCb(const sensor_msgs::FluidPressureConstPtr& msg) {
  const double t = msg->header.stamp.toSec(), p = msg->fluid_pressure;
  if (!(p > 0.0) || !std::isfinite(p)) {
    if (warn_.allow("baro/pressure value", 5.0))
      ROS_WARN("flow: baro/pressure %.1f Pa at %.3f ignored (not a positive number)",
               p, t);
    return;
  }
  std::lock_guard<std::mutex> lock(mutex_);
  // eq. 13 and P0 as the estimator has them (the mean of the first pressures, taken at the
  // initial height); up positive.
  baro_reference_.addSample(p);
  const double h = baro_initial_height_ - estimator::baroHeightNed(p, baro_reference_.p0());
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
  const LookupStatus o = odom_height_.lookup(t, h);
  if (o == LookupStatus::kOk) return true;
  const LookupStatus b = baro_height_.lookup(t, h);
  if (b == LookupStatus::kOk) {
    if (!odom_height_.empty())
      if (warn_.allow("odom height", 5.0))
        ROS_WARN("flow: odom height not available at %.3f: using barometer height", t);
    return true;
  }
  *why = std::string("no height: odom ") + lookupStatusName(o) + ", baro/pressure " +
         lookupStatusName(b);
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
    offset_estimator_.setMounting(m);
    have_mount_ = true;
    ROS_INFO("flow: camera mounting %s -> %s from TF, t = (%.3f, %.3f, %.3f)", base_frame_.c_str(),
             camera_frame_.c_str(), m.t_bc.x(), m.t_bc.y(), m.t_bc.z());
  } catch (const tf2::TransformException& e) {
    if (latest_image_t_ - first_image_t_ < mount_wait_s_) return;  // static TF may be on its way
    if (warn_.allow("tf mounting", 10.0))
      ROS_WARN("flow: no TF %s -> %s (%s): using the default mounting, looking straight down at "
               "the body origin",
               base_frame_.c_str(), camera_frame_.c_str(), e.what());
  }
}

void FlowRos::publishStatus(uav_indoor_nav::FlowStatusPtr status, const std::string& why,
                            std::chrono::steady_clock::time_point wall0) {
  status->quality = 0.0f;
  status->message = why;
  status->latency_ms = static_cast<float>(
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - wall0).count());
  ZeroCopyLedger::instance().notePublished(status_pub_.getTopic(), status);
  status_pub_.publish(status);
}

void FlowRos::imageCb(const sensor_msgs::ImageConstPtr& msg) {
  const auto wall0 = std::chrono::steady_clock::now();
  ZeroCopyLedger::instance().noteReceived(image_sub_.getTopic(), "flow", msg);
  std::lock_guard<std::mutex> lock(mutex_);
  ++n_images_;
  FrameQueue<Queued>::Frame f;
  f.stamp = msg->header.stamp.toSec() + time_offset_s_;
  f.arrival_clock = ros::Time::now().toSec();
  f.arrival_wall = wallNow();
  f.data = Queued{msg, wall0};
  const auto pushed = queue_.push(f);
  if (pushed != FrameQueue<Queued>::Push::kQueued) {
    double last = 0.0;
    queue_.lastReleased(&last);
    char buf[160];
    if (pushed == FrameQueue<Queued>::Push::kDuplicate)
      std::snprintf(buf, sizeof(buf), "stamp %.6f already waiting: refused",
                    msg->header.stamp.toSec());
    else
      std::snprintf(buf, sizeof(buf),
                    "stamp %.6f not after the last processed frame %.6f: refused (out of order)",
                    msg->header.stamp.toSec(), last - time_offset_s_);
    ++n_refused_order_;
    if (warn_.allow("order", 2.0)) ROS_WARN("flow: %s", buf);
    uav_indoor_nav::FlowStatusPtr status(new uav_indoor_nav::FlowStatus);
    status->header = msg->header;
    publishStatus(status, buf, wall0);
    return;
  }
  releaseFrames();
}

void FlowRos::updateTimeOffset(const FlowResult& r) {
  offset_estimator_.add(intervalOf(r));
  offset_estimator_.update(attitude_.newestStamp(),
                           attitudeAtFrom(attitude_, cfg_.rotation_source == RotationSource::kGyro));
  const TimeOffsetEstimate e = offset_estimator_.estimate();
  offset_status_ = e.message;
  if (!e.ready) return;
  offset_estimator_.reset();
  if (std::abs(e.correction_s) < time_offset_min_correction_s_) return;
  const double limit = offset_estimator_.config().max_offset_s;
  const double next = std::clamp(time_offset_s_ + e.correction_s, -limit, limit);
  ROS_INFO("flow: camera-IMU time offset %+.1f ms -> %+.1f ms (%s)", 1e3 * time_offset_s_, 1e3 * next,
           e.message.c_str());
  if (next == limit || next == -limit)
    ROS_WARN("flow: the estimated camera-IMU time offset reached its limit %.0f ms: check the clocks", 1e3 * limit);
  time_offset_s_ = next;
  ++n_offset_corrections_;
  flow_->reset();  // the next interval would mix the two offsets
}

void FlowRos::releaseFrames() {
  FrameQueue<Queued>::Frame f;
  Release why;
  const double clock_now = ros::Time::now().toSec();
  // Without camera_info yet, frames wait for it as for the IMU (it comes with the images; a
  // replay may deliver the first images before it); a timeout reports "no camera_info".
  const double imu_newest =
      have_info_ ? attitude_.newestStamp() : -std::numeric_limits<double>::infinity();
  while (queue_.pop(imu_newest, clock_now, wallNow(), &f, &why)) processFrame(f, why);
}

void FlowRos::processFrame(const FrameQueue<Queued>::Frame& f, Release why_released) {
  const sensor_msgs::ImageConstPtr& msg = f.data.msg;
  const auto wall0 = f.data.wall0;
  const double waited_ms = 1e3 * (wallNow() - f.arrival_wall);
  if (wait_ms_.size() < 1000) wait_ms_.push_back(waited_ms);
  else wait_ms_[wait_next_++ % 1000] = waited_ms;
  switch (why_released) {
    case Release::kCovered: ++n_covered_; break;
    case Release::kAtStamp: ++n_at_stamp_; break;
    case Release::kTimedOut: ++n_timed_out_; break;
  }
  uav_indoor_nav::FlowStatusPtr status(new uav_indoor_nav::FlowStatus);
  status->header = msg->header;
  auto finish = [&](const std::string& reason) { publishStatus(status, reason, wall0); };
  const double t = f.stamp;  // on the IMU's clock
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
      if (warn_.allow("encoding", 5.0))
        ROS_WARN("flow: image encoding '%s' not supported (mono8, bgr8, rgb8)",
                 msg->encoding.c_str());
      finish("unsupported encoding " + msg->encoding);
      return;
    }
  } catch (const cv_bridge::Exception& e) {
    if (warn_.allow("cv_bridge", 5.0)) ROS_WARN("flow: cv_bridge: %s", e.what());
    finish(std::string("cv_bridge: ") + e.what());
    return;
  }
  if (!have_info_) {
    if (warn_.allow("no camera_info", 5.0)) ROS_WARN("flow: no camera/camera_info yet: no velocity");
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
    if (why_released == Release::kTimedOut) {
      ++n_timed_out_lost_;
      char buf[200];
      std::snprintf(buf, sizeof(buf),
                    "imu/data wait timed out after %.0f ms (wall): newest sample %.1f ms before "
                    "the stamp (extrapolation limit %.0f ms); ",
                    waited_ms, 1e3 * (t - attitude_.newestStamp()),
                    1e3 * attitude_.maxExtrapolation());
      why = buf + why;
    }
    if (!info.has_attitude) why += std::string("; imu/data: ") + lookupStatusName(a);
    if (cfg_.rotation_source == RotationSource::kGyro && !info.has_gyro_rotation)
      why += std::string("; gyro: ") + lookupStatusName(g);
    if (!info.has_height) why += "; " + height_why;
    if (why.rfind("first frame", 0) != 0)
      if (warn_.allow(LogThrottle::kind(why), 2.0))
        ROS_WARN("flow: frame at %.3f gave no velocity: %s", t, why.c_str());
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
  ++n_valid_;
  if (estimate_time_offset_) updateTimeOffset(r);
  status->quality = static_cast<float>(r.quality);
  if (why_released == Release::kTimedOut) {  // reported even though it gave a velocity
    char buf[200];
    std::snprintf(buf, sizeof(buf),
                  "imu/data wait timed out after %.0f ms (wall): attitude extrapolated %.1f ms "
                  "(limit %.0f ms)",
                  waited_ms, 1e3 * std::max(0.0, t - attitude_.newestStamp()),
                  1e3 * attitude_.maxExtrapolation());
    status->message = buf;
  }
  status->latency_ms = static_cast<float>(
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - wall0).count());
  ZeroCopyLedger::instance().notePublished(status_pub_.getTopic(), status);
  status_pub_.publish(status);
}

}  // namespace flow
}  // namespace uav_indoor_nav
