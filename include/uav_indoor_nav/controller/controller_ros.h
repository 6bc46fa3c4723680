// ROS wrapper of the outer-loop controller: owns the subscribers, publisher and the
// dynamic_reconfigure server, translates messages to controller::OuterLoopController calls.
// Data-driven (docs/CONTRACT.md): one control/input per state message, stamped with it.
// Threading: the callbacks (messages, reconfigure, timers) are serialised on the nodelet's own
// queue; the mutex guards the state against onInit's first reconfigure call and keeps it correct
// if the nodelet is moved to a multi-threaded queue.
#pragma once

#include <dynamic_reconfigure/server.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>

#include <memory>
#include <mutex>
#include <string>

#include "uav_indoor_nav/ControllerConfig.h"
#include "uav_indoor_nav/Reference.h"
#include "uav_indoor_nav/common/log_throttle.h"
#include "uav_indoor_nav/controller/outer_loop_controller.h"

namespace uav_indoor_nav {
namespace controller {

/// Library state from an Odometry message (pose in its frame_id, twist in child_frame_id).
VehicleState toVehicleState(const nav_msgs::Odometry& msg);
ReferenceState toReferenceState(const uav_indoor_nav::Reference& msg);

class ControllerRos {
 public:
  /// nh: topics (odom, reference -> control/input); pnh: parameters, dynamic_reconfigure.
  /// name: the nodelet's name, for NODELET_* logging.
  ControllerRos(ros::NodeHandle nh, ros::NodeHandle pnh, const std::string& name);
  const std::string& getName() const { return name_; }

 private:
  void stateCallback(const nav_msgs::Odometry::ConstPtr& msg);
  void referenceCallback(const uav_indoor_nav::Reference::ConstPtr& msg);
  void reconfigure(uav_indoor_nav::ControllerConfig& config, uint32_t level);

  ros::NodeHandle nh_, pnh_;
  std::string name_;
  ros::Subscriber state_sub_, reference_sub_;
  ros::Publisher input_pub_;
  std::unique_ptr<dynamic_reconfigure::Server<uav_indoor_nav::ControllerConfig>> reconfigure_server_;
  boost::recursive_mutex reconfigure_mutex_;

  std::mutex mutex_;
  OuterLoopController controller_;
  double stale_reference_s_ = 0.5;
  bool have_reference_ = false;  // a planner reference arrived
  bool holding_ = false;         // hover at the first state until then
  bool mismatch_hold_ = false;   // the reference is in another frame: hover at hold_reference_
  ReferenceState hold_reference_;
  ReferenceState reference_;
  ros::Time reference_stamp_;
  LogThrottle warn_throttle_{2.0};  // per message kind, on wall time (sim time may stand still)
  std::string reference_frame_;
};

}  // namespace controller
}  // namespace uav_indoor_nav
