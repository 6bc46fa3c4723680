// ROS wrapper of the identification flight (ident::IdentifySession, docs/identify.md): sits
// between the controller and the flight manager, adds the session's excitation to the
// controller's stick and publishes what was injected and the session's status.
//   subscribes  controller/input_raw  uav_indoor_nav/ControlInput  the controller's stick
//               odom                  nav_msgs/Odometry            the onboard estimate (box, tilt, speed)
//               flight/state          uav_indoor_nav/FlightState   ready while ~ready_state (mission)
//   publishes   controller/input      uav_indoor_nav/ControlInput  stick + excitation, one per input, same header
//               ident/excitation      uav_indoor_nav/ControlInput  the injected part (active channel, others 0), same header
//               ident/status          std_msgs/String (latched)    hold | settle <ch> | sweep <ch> | prbs <ch> | done | aborted: <reason>
// Parameters (private; config/identify.yaml): channels ("lat lon col ped"), start_settle_s,
// settle_s, settle_timeout_s, max_hover_speed_mps, max_amplitude, box_horizontal_m,
// box_vertical_m, max_tilt_deg, max_channel_s, <ch>/sweep/{f0_hz, f1_hz, amplitude, duration_s,
// fade_s}, <ch>/prbs/{bit_period_s, amplitude, duration_s, seed}; overrides for every channel
// sweep_s, prbs_s, amplitude (> 0 to apply); ready_state (mission; "" = always ready),
// max_state_age_s (0.2), warn_period_s (2). A bad parameter is one FATAL line naming it.
// Threading: callbacks serialised on the nodelet's queue; the mutex keeps that true on a
// multi-threaded queue.
#pragma once

#include <nav_msgs/Odometry.h>
#include <ros/ros.h>

#include <memory>
#include <mutex>
#include <string>

#include "uav_indoor_nav/ControlInput.h"
#include "uav_indoor_nav/FlightState.h"
#include "uav_indoor_nav/common/log_throttle.h"
#include "uav_indoor_nav/ident/identify_session.h"

namespace uav_indoor_nav {
namespace ident {

/// The session's configuration from the private parameters; throws std::invalid_argument with
/// one line naming the bad parameter.
SessionConfig readSessionConfig(const ros::NodeHandle& pnh);

class IdentifyRos {
 public:
  IdentifyRos(ros::NodeHandle nh, ros::NodeHandle pnh, const std::string& name);
  const std::string& getName() const { return name_; }

 private:
  void onStick(const uav_indoor_nav::ControlInput::ConstPtr& msg);
  void onState(const nav_msgs::Odometry::ConstPtr& msg);
  void onFlightState(const uav_indoor_nav::FlightState::ConstPtr& msg);
  void publishStatus();  // with mutex_ held

  ros::NodeHandle nh_, pnh_;
  std::string name_;
  ros::Subscriber stick_sub_, state_sub_, flight_sub_;
  ros::Publisher input_pub_, excitation_pub_, status_pub_;

  std::mutex mutex_;
  std::unique_ptr<IdentifySession> session_;
  SessionSample state_;  // the latest state (t = its stamp)
  bool have_state_ = false;
  std::string ready_state_ = "mission";
  std::string flight_state_;  // latest flight/state name, "" before the first
  double max_state_age_s_ = 0.2;
  LogThrottle warn_;  // per message kind, on wall time (~warn_period_s; sim time may stand still)
};

}  // namespace ident
}  // namespace uav_indoor_nav
