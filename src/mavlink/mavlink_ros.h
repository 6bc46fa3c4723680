// ROS side of the MAVLink bridge: parameters, topics, timers, the link's reader thread.
// All MAVLink work is in BridgeCore (ROS-free); this class only translates.
#pragma once

#include <diagnostic_updater/diagnostic_updater.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>

#include <atomic>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <thread>

#include "uav_indoor_nav/ControlInput.h"
#include "uav_indoor_nav/common/log_throttle.h"
#include "uav_indoor_nav/mavlink/bridge_core.h"
#include "uav_indoor_nav/mavlink/transport.h"

namespace uav_indoor_nav {

class MavlinkRos {
 public:
  MavlinkRos(ros::NodeHandle nh, ros::NodeHandle pnh);
  ~MavlinkRos();

 private:
  void readLoop();
  void send(const std::vector<uint8_t>& frame);
  void publishSamples();
  void onControl(const ControlInput::ConstPtr& msg);
  void onOdom(const nav_msgs::Odometry::ConstPtr& msg);
  void onHeartbeatTimer(const ros::WallTimerEvent&);
  void onTimesyncTimer(const ros::WallTimerEvent&);
  void onLinkTimer(const ros::WallTimerEvent&);
  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat);
  const std::string& getName() const { return name_; }  // for NODELET_* logging
  int64_t nowNs() const { return static_cast<int64_t>(ros::Time::now().toNSec()); }

  ros::NodeHandle nh_, pnh_;
  std::string name_;
  mavlink::Endpoint endpoint_;
  mavlink::BridgeConfig cfg_;
  std::unique_ptr<mavlink::BridgeCore> core_;
  std::unique_ptr<mavlink::Transport> transport_;
  std::mutex mutex_;  // guards core_
  LogThrottle warn_{5.0};  // per reason, on wall time (thread-safe)
  std::thread reader_;
  std::atomic<bool> stop_{false};
  std::mutex stop_mutex_;
  std::condition_variable stop_cv_;

  bool rc_override_{false};
  std::string frame_id_;
  double reconnect_period_s_{1.0};
  double orientation_var_{0}, yaw_var_{0}, gyro_var_{0}, accel_var_{0}, pressure_var_{0};

  ros::Publisher imu_pub_, baro_pub_, failsafe_pub_, link_pub_, armed_pub_;
  ros::Subscriber control_sub_, odom_sub_;
  ros::WallTimer heartbeat_timer_, timesync_timer_, link_timer_;
  diagnostic_updater::Updater updater_;

  // Counters (reader thread and callbacks).
  std::atomic<uint64_t> reconnects_{0}, link_failures_{0}, control_sent_{0}, control_rejected_{0}, send_failed_{0};
  std::atomic<bool> link_open_{false};
  uint64_t warned_bad_{0};
  int armed_published_{-1};
  std::string last_link_error_;
};

}  // namespace uav_indoor_nav
