#include "mavlink_ros.h"

#include <nodelet/nodelet.h>
#include <sensor_msgs/FluidPressure.h>
#include <sensor_msgs/Imu.h>
#include <std_msgs/Bool.h>
#include <std_msgs/String.h>

#include <chrono>
#include <cmath>

namespace uav_indoor_nav {

MavlinkRos::MavlinkRos(ros::NodeHandle nh, ros::NodeHandle pnh)
    : nh_(nh), pnh_(pnh), name_(pnh.getNamespace()), updater_(nh, pnh) {
  std::string url, output;
  pnh_.param<std::string>("url", url, "udp://:14540");
  pnh_.param("system_id", cfg_.system_id, cfg_.system_id);
  pnh_.param("component_id", cfg_.component_id, cfg_.component_id);
  pnh_.param("target_system_id", cfg_.target_system_id, cfg_.target_system_id);
  pnh_.param("target_component_id", cfg_.target_component_id, cfg_.target_component_id);
  pnh_.param("heartbeat_timeout_s", cfg_.heartbeat_timeout_s, cfg_.heartbeat_timeout_s);
  pnh_.param("attitude_max_age_s", cfg_.attitude_max_age_s, cfg_.attitude_max_age_s);
  pnh_.param<std::string>("stick_output", output, "manual_control");
  std::vector<int> rc{cfg_.rc_channels.begin(), cfg_.rc_channels.end()};
  pnh_.param("rc_channels", rc, rc);
  pnh_.param("rc_pwm_min_us", cfg_.rc_pwm_min_us, cfg_.rc_pwm_min_us);
  pnh_.param("rc_pwm_max_us", cfg_.rc_pwm_max_us, cfg_.rc_pwm_max_us);
  pnh_.param("imu_rate_hz", cfg_.imu_rate_hz, cfg_.imu_rate_hz);
  pnh_.param("pressure_rate_hz", cfg_.pressure_rate_hz, cfg_.pressure_rate_hz);
  bool send_odometry = false;
  pnh_.param("send_odometry", send_odometry, false);
  double timesync_period_s = 0.5, orientation_sd = 0.01, yaw_sd = 0.05, gyro_sd = 0.005, accel_sd = 0.1, pressure_sd = 2.0;
  pnh_.param("timesync_period_s", timesync_period_s, timesync_period_s);
  pnh_.param("reconnect_period_s", reconnect_period_s_, reconnect_period_s_);
  pnh_.param("orientation_stddev_rad", orientation_sd, orientation_sd);
  pnh_.param("yaw_stddev_rad", yaw_sd, yaw_sd);
  pnh_.param("gyro_stddev_radps", gyro_sd, gyro_sd);
  pnh_.param("accel_stddev_mps2", accel_sd, accel_sd);
  pnh_.param("pressure_stddev_pa", pressure_sd, pressure_sd);
  pnh_.param<std::string>("frame_id", frame_id_, "base_link");

  std::string error;
  if (rc.size() != 4) error = "parameter rc_channels needs 4 channels (roll, pitch, throttle, yaw), has " + std::to_string(rc.size());
  else for (int i = 0; i < 4; ++i) cfg_.rc_channels[i] = rc[i];
  if (error.empty()) error = cfg_.check();
  if (error.empty() && output != "manual_control" && output != "rc_override")
    error = "parameter stick_output = '" + output + "' is neither manual_control nor rc_override";
  if (error.empty() && !(timesync_period_s > 0.0 && timesync_period_s <= 10.0))
    error = "parameter timesync_period_s = " + std::to_string(timesync_period_s) + " is outside (0, 10]";
  if (error.empty() && !(reconnect_period_s_ > 0.0 && reconnect_period_s_ <= 60.0))
    error = "parameter reconnect_period_s = " + std::to_string(reconnect_period_s_) + " is outside (0, 60]";
  for (double sd : {orientation_sd, yaw_sd, gyro_sd, accel_sd, pressure_sd})
    if (error.empty() && !(sd > 0.0 && std::isfinite(sd))) error = "the *_stddev_* parameters must be finite and > 0";
  if (error.empty()) mavlink::parseUrl(url, &endpoint_, &error);
  if (!error.empty()) {
    NODELET_FATAL("mavlink bridge not started: %s", error.c_str());
    return;
  }
  rc_override_ = output == "rc_override";
  orientation_var_ = orientation_sd * orientation_sd;
  yaw_var_ = yaw_sd * yaw_sd;
  gyro_var_ = gyro_sd * gyro_sd;
  accel_var_ = accel_sd * accel_sd;
  pressure_var_ = pressure_sd * pressure_sd;

  core_ = std::make_unique<mavlink::BridgeCore>(cfg_);
  transport_ = mavlink::makeTransport(endpoint_);

  imu_pub_ = nh_.advertise<sensor_msgs::Imu>("imu/data", 100);
  baro_pub_ = nh_.advertise<sensor_msgs::FluidPressure>("baro/pressure", 50);
  failsafe_pub_ = nh_.advertise<std_msgs::String>("failsafe/request", 10, true);
  link_pub_ = nh_.advertise<std_msgs::Bool>("mavlink/link_ok", 1, true);
  armed_pub_ = nh_.advertise<std_msgs::Bool>("mavlink/armed", 1, true);
  std_msgs::Bool down;
  down.data = false;
  link_pub_.publish(down);
  control_sub_ = nh_.subscribe("control/input", 10, &MavlinkRos::onControl, this, ros::TransportHints().tcpNoDelay());
  if (send_odometry) odom_sub_ = nh_.subscribe("odom", 10, &MavlinkRos::onOdom, this);

  updater_.setHardwareID(endpoint_.toString());
  updater_.add("MAVLink link", this, &MavlinkRos::diagnose);
  heartbeat_timer_ = nh_.createWallTimer(ros::WallDuration(1.0), &MavlinkRos::onHeartbeatTimer, this);
  timesync_timer_ = nh_.createWallTimer(ros::WallDuration(timesync_period_s), &MavlinkRos::onTimesyncTimer, this);
  link_timer_ = nh_.createWallTimer(ros::WallDuration(0.05), &MavlinkRos::onLinkTimer, this);
  reader_ = std::thread(&MavlinkRos::readLoop, this);
  NODELET_INFO("mavlink bridge on %s, sticks as %s, heartbeat limit %.2f s", endpoint_.toString().c_str(),
                     output.c_str(), cfg_.heartbeat_timeout_s);
}

MavlinkRos::~MavlinkRos() {
  stop_ = true;
  stop_cv_.notify_all();
  if (transport_) transport_->interrupt();
  if (reader_.joinable()) reader_.join();
}

void MavlinkRos::readLoop() {
  std::vector<uint8_t> buf(4096);
  bool was_open = false;
  while (!stop_) {
    std::string error;
    if (!transport_->isOpen()) {
      if (transport_->open(&error)) {
        if (was_open) ++reconnects_;
        was_open = true;
        link_open_ = true;
        NODELET_INFO("mavlink: %s open%s", endpoint_.toString().c_str(), reconnects_ ? " again" : "");
      } else {
        if (warn_.allow("open " + LogThrottle::kind(error), 5.0))
          NODELET_WARN("mavlink: cannot open %s (%s); retrying every %.1f s",
                       endpoint_.toString().c_str(), error.c_str(), reconnect_period_s_);
        std::unique_lock<std::mutex> lock(stop_mutex_);
        stop_cv_.wait_for(lock, std::chrono::duration<double>(reconnect_period_s_), [this] { return stop_.load(); });
        continue;
      }
    }
    const int n = transport_->read(buf.data(), static_cast<int>(buf.size()), 100, &error);
    if (n < 0) {
      ++link_failures_;
      link_open_ = false;
      NODELET_WARN("mavlink: %s failed (%s); reconnecting", endpoint_.toString().c_str(), error.c_str());
      continue;
    }
    if (n == 0) continue;
    std::vector<std::vector<uint8_t>> replies;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      core_->receive(buf.data(), static_cast<std::size_t>(n), nowNs());
      replies = core_->takeReplies();
    }
    for (const auto& r : replies) send(r);
    publishSamples();
  }
}

void MavlinkRos::send(const std::vector<uint8_t>& frame) {
  if (!transport_->write(frame)) ++send_failed_;
}

void MavlinkRos::publishSamples() {
  std::vector<mavlink::ImuOut> imu;
  std::vector<mavlink::PressureOut> pressure;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    imu = core_->takeImu();
    pressure = core_->takePressure();
  }
  for (const auto& s : imu) {
    sensor_msgs::ImuPtr m(new sensor_msgs::Imu);
    m->header.stamp.fromNSec(static_cast<uint64_t>(std::max<int64_t>(s.stamp_ns, 0)));
    m->header.frame_id = frame_id_;
    if (s.has_orientation) {
      m->orientation.w = s.orientation_enu_flu.w();
      m->orientation.x = s.orientation_enu_flu.x();
      m->orientation.y = s.orientation_enu_flu.y();
      m->orientation.z = s.orientation_enu_flu.z();
      m->orientation_covariance = {orientation_var_, 0, 0, 0, orientation_var_, 0, 0, 0, yaw_var_};
    } else {
      m->orientation.w = 0.0;  // REP-145: no orientation
      m->orientation_covariance[0] = -1.0;
    }
    m->angular_velocity.x = s.angular_velocity_flu.x();
    m->angular_velocity.y = s.angular_velocity_flu.y();
    m->angular_velocity.z = s.angular_velocity_flu.z();
    m->angular_velocity_covariance = {gyro_var_, 0, 0, 0, gyro_var_, 0, 0, 0, gyro_var_};
    m->linear_acceleration.x = s.linear_acceleration_flu.x();
    m->linear_acceleration.y = s.linear_acceleration_flu.y();
    m->linear_acceleration.z = s.linear_acceleration_flu.z();
    m->linear_acceleration_covariance = {accel_var_, 0, 0, 0, accel_var_, 0, 0, 0, accel_var_};
    imu_pub_.publish(m);
  }
  for (const auto& s : pressure) {
    sensor_msgs::FluidPressurePtr m(new sensor_msgs::FluidPressure);
    m->header.stamp.fromNSec(static_cast<uint64_t>(std::max<int64_t>(s.stamp_ns, 0)));
    m->header.frame_id = frame_id_;
    m->fluid_pressure = s.pressure_pa;
    m->variance = pressure_var_;
    baro_pub_.publish(m);
  }
}

void MavlinkRos::onControl(const ControlInput::ConstPtr& msg) {
  std::vector<uint8_t> frame;
  std::string error;
  bool ok;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ok = rc_override_ ? core_->rcOverrideFrame(msg->lat, msg->lon, msg->col, msg->ped, &frame, &error)
                      : core_->manualControlFrame(msg->lat, msg->lon, msg->col, msg->ped, &frame, &error);
  }
  if (!ok) {
    ++control_rejected_;
    if (warn_.allow("not sent " + LogThrottle::kind(error), 2.0))
      NODELET_WARN("mavlink: %s: not sent (%lu rejected so far)", error.c_str(),
                   static_cast<unsigned long>(control_rejected_.load()));
    return;
  }
  send(frame);
  ++control_sent_;
}

void MavlinkRos::onOdom(const nav_msgs::Odometry::ConstPtr& msg) {
  const auto& p = msg->pose.pose.position;
  const auto& q = msg->pose.pose.orientation;
  const auto& v = msg->twist.twist.linear;
  const auto& w = msg->twist.twist.angular;
  std::array<double, 36> pc, tc;
  std::copy(msg->pose.covariance.begin(), msg->pose.covariance.end(), pc.begin());
  std::copy(msg->twist.covariance.begin(), msg->twist.covariance.end(), tc.begin());
  std::vector<uint8_t> frame;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    frame = core_->odometryFrame(static_cast<int64_t>(msg->header.stamp.toNSec()), {p.x, p.y, p.z},
                                 Eigen::Quaterniond(q.w, q.x, q.y, q.z).normalized(), {v.x, v.y, v.z}, {w.x, w.y, w.z},
                                 pc, tc);
  }
  send(frame);
}

void MavlinkRos::onHeartbeatTimer(const ros::WallTimerEvent&) {
  std::vector<uint8_t> frame;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    frame = core_->heartbeatFrame();
  }
  send(frame);
}

void MavlinkRos::onTimesyncTimer(const ros::WallTimerEvent&) {
  std::vector<uint8_t> frame;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    frame = core_->timesyncRequest(nowNs());
  }
  send(frame);
}

void MavlinkRos::onLinkTimer(const ros::WallTimerEvent&) {
  mavlink::LinkEvent ev;
  double age;
  mavlink::Heartbeat hb;
  uint64_t bad;
  mavlink::CodecCounters c;
  std::vector<std::string> mismatches;
  std::vector<std::vector<uint8_t>> requests;
  bool heard;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const int64_t now = nowNs();
    ev = core_->updateLink(now);
    if (ev == mavlink::LinkEvent::Up) requests = core_->streamRequests();
    age = core_->heartbeatAgeS(now);
    hb = core_->autopilotHeartbeat();
    c = core_->counters();
    mismatches = core_->mismatches();
    heard = core_->heardAutopilot();
  }
  for (const auto& r : requests) send(r);  // (again) at every link-up: an autopilot reboot forgets them
  if (ev == mavlink::LinkEvent::Lost) {
    char text[160];
    std::snprintf(text, sizeof(text), "mavlink: autopilot heartbeat lost (%.2f s, limit %.2f s)", age,
                  cfg_.heartbeat_timeout_s);
    NODELET_ERROR("%s: failsafe requested on failsafe/request", text);
    std_msgs::String req;
    req.data = text;
    failsafe_pub_.publish(req);
  }
  if (ev != mavlink::LinkEvent::None) {
    std_msgs::Bool m;
    m.data = ev == mavlink::LinkEvent::Up;
    link_pub_.publish(m);
    if (m.data)
      NODELET_INFO("mavlink: autopilot system %d (autopilot type %d) heard, mode %s, %s", hb.sysid,
                         hb.autopilot, mavlink::flightModeName(hb).c_str(), hb.armed() ? "armed" : "disarmed");
  }
  if (heard && armed_published_ != static_cast<int>(hb.armed())) {
    armed_published_ = hb.armed();
    std_msgs::Bool m;
    m.data = hb.armed();
    armed_pub_.publish(m);
  }
  bad = c.bad_crc + c.unknown + c.parse_errors;
  if (bad != warned_bad_) {
    warned_bad_ = bad;
    if (warn_.allow("bad frames", 5.0))
      NODELET_WARN("mavlink: %lu corrupt frames (bad CRC), %lu unknown message ids (last %u), %lu framing errors so far",
                   static_cast<unsigned long>(c.bad_crc), static_cast<unsigned long>(c.unknown),
                   c.last_unknown_id, static_cast<unsigned long>(c.parse_errors));
  }
  for (const auto& m : mismatches)  // each mismatch its own throttle (one site, several messages)
    if (warn_.allow("mismatch " + LogThrottle::kind(m), 10.0)) NODELET_WARN("mavlink: %s", m.c_str());
  updater_.update();
}

void MavlinkRos::diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat) {
  std::lock_guard<std::mutex> lock(mutex_);
  const int64_t now = nowNs();
  const mavlink::CodecCounters& c = core_->counters();
  const std::vector<std::string> mismatches = core_->mismatches();
  if (!link_open_) stat.summaryf(diagnostic_msgs::DiagnosticStatus::ERROR, "%s not open", endpoint_.toString().c_str());
  else if (!core_->heardAutopilot()) stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "no autopilot heartbeat yet");
  else if (!core_->linkOk()) stat.summary(diagnostic_msgs::DiagnosticStatus::ERROR, "autopilot heartbeat lost");
  else if (!mismatches.empty()) stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, mismatches.front());
  else stat.summary(diagnostic_msgs::DiagnosticStatus::OK, "autopilot heard");
  const mavlink::Heartbeat& hb = core_->autopilotHeartbeat();
  stat.add("url", endpoint_.toString());
  stat.add("target system", core_->targetSystem());
  stat.add("autopilot type", static_cast<int>(hb.autopilot));
  stat.add("mode", mavlink::flightModeName(hb));
  stat.add("armed", hb.armed());
  stat.addf("heartbeat age [s]", "%.3f", core_->heartbeatAgeS(now));
  const char* src[] = {"none", "SYSTEM_TIME", "TIMESYNC"};
  stat.add("clock source", src[static_cast<int>(core_->clock().source())]);
  stat.addf("clock offset [s]", "%.6f", core_->clock().offsetNs() * 1e-9);
  stat.addf("timesync round trip [ms]", "%.3f", core_->clock().roundTripNs() * 1e-6);
  stat.add("messages", c.messages);
  stat.add("bad CRC", c.bad_crc);
  stat.add("unknown ids", c.unknown);
  stat.add("framing errors", c.parse_errors);
  stat.add("MAVLink 1 frames", c.mavlink1);
  stat.add("samples stamped on arrival (no clock offset)", core_->unsyncedSamples());
  stat.add("IMU samples without a recent attitude", core_->staleAttitude());
  stat.add("stick commands sent", control_sent_.load());
  stat.add("stick commands rejected", control_rejected_.load());
  stat.add("frames not sent", send_failed_.load());
  stat.add("link failures", link_failures_.load());
  stat.add("reconnects", reconnects_.load());
  for (std::size_t i = 0; i < mismatches.size(); ++i) stat.add("mismatch " + std::to_string(i + 1), mismatches[i]);
}

}  // namespace uav_indoor_nav
