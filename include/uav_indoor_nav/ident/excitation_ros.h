// ROS wrapper of the identification excitation (mode:=identify, docs/identification.md): sits
// between the controller and the flight manager. It adds ident::Excitation's stick to the
// controller's hold input on one channel while the flight manager is in mission, and passes the
// hold input through untouched otherwise. Data-driven: one controller/input per
// controller/hold_input, same stamp.
//   in:  controller/hold_input (ControlInput), state (nav_msgs/Odometry, for the box),
//        flight/state (FlightState)
//   out: controller/input (ControlInput), identify/excitation (ControlInput: the added stick on
//        its channel; header.frame_id "<channel>/<phase>"), identify/status (std_msgs/String, latched)
// Threading: callbacks may run concurrently; one mutex guards the state.
#pragma once

#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <std_msgs/String.h>

#include <memory>
#include <mutex>
#include <string>

#include "uav_indoor_nav/ControlInput.h"
#include "uav_indoor_nav/FlightState.h"
#include "uav_indoor_nav/ident/excitation.h"

namespace uav_indoor_nav {
namespace ident {

/// Reads the excitation's parameters from pnh (names as in ExcitationConfig, plus `channel`);
/// throws std::invalid_argument with one line naming a bad one.
ExcitationConfig readExcitationConfig(const ros::NodeHandle& pnh);

class ExcitationRos {
 public:
  ExcitationRos(ros::NodeHandle nh, ros::NodeHandle pnh, const std::string& name);
  const std::string& getName() const { return name_; }

 private:
  void onHoldInput(const uav_indoor_nav::ControlInput::ConstPtr& m);
  void onState(const nav_msgs::Odometry::ConstPtr& m);
  void onFlightState(const uav_indoor_nav::FlightState::ConstPtr& m);
  void status(const std::string& text);

  ros::NodeHandle nh_, pnh_;
  std::string name_;
  ros::Subscriber hold_sub_, state_sub_, flight_sub_;
  ros::Publisher input_pub_, excitation_pub_, status_pub_;
  std::mutex mutex_;
  std::unique_ptr<Excitation> excitation_;
  bool have_state_ = false, in_mission_ = false;
  Eigen::Vector3d position_ = Eigen::Vector3d::Zero();
  double yaw_ = 0.0;
  Phase last_phase_ = Phase::kWaiting;
};

}  // namespace ident
}  // namespace uav_indoor_nav
