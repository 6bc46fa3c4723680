// FlightManagerRos: the ROS shell of the flight manager (FlightStateMachine + HealthMonitor).
//   in   state (nav_msgs/Odometry: what the controller flies on), odom (the estimate, judged),
//        imu/data, baro/pressure, flow/status, scan (health), planner/reference (planner output),
//        controller/input (controller output), manual/input (override; wins while fresh)
//   out  reference (to the controller), control/input (to the vehicle), flight/state (latched),
//        /diagnostics
//   srv  flight/command (uav_indoor_nav/FlightCommand, with stamp), flight/{arm, takeoff,
//        mission_start, mission_stop, land, disarm} (std_srvs/Trigger)
// Ticks every 20 ms of /clock in simulation (or a 50 Hz timer): health, take-off/landing
// progress, and the sticks when the controller is silent (open-loop descent, idle).
#pragma once

#include <deque>
#include <mutex>
#include <string>

#include <diagnostic_msgs/DiagnosticArray.h>
#include <geometry_msgs/TwistWithCovarianceStamped.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <sensor_msgs/FluidPressure.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/LaserScan.h>
#include <std_msgs/String.h>
#include <std_srvs/Trigger.h>
#include <visualization_msgs/Marker.h>

#include "uav_indoor_nav/ControlInput.h"
#include "uav_indoor_nav/FlightCommand.h"
#include "uav_indoor_nav/FlowStatus.h"
#include "uav_indoor_nav/Reference.h"
#include "uav_indoor_nav/common/log_throttle.h"
#include "uav_indoor_nav/flight/flight_state_machine.h"
#include "uav_indoor_nav/flight/health_monitor.h"

namespace uav_indoor_nav {
namespace flight {

class FlightManagerRos {
 public:
  /// Throws std::invalid_argument (after one NODELET_FATAL line) on a bad parameter.
  FlightManagerRos(ros::NodeHandle nh, ros::NodeHandle pnh, const std::string& name);

 private:
  const std::string& getName() const { return name_; }  // for the NODELET_* macros
  void onState(const nav_msgs::Odometry::ConstPtr& m);
  void onEstimate(const nav_msgs::Odometry::ConstPtr& m);
  void onImu(const sensor_msgs::Imu::ConstPtr& m);
  void onBaro(const sensor_msgs::FluidPressure::ConstPtr& m);
  void onFlow(const FlowStatus::ConstPtr& m);
  void onScan(const sensor_msgs::LaserScan::ConstPtr& m);
  void onPlannerReference(const Reference::ConstPtr& m);
  void onController(const ControlInput::ConstPtr& m);
  void onManual(const ControlInput::ConstPtr& m);
  /// failsafe/request (std_msgs/String, e.g. from the MAVLink bridge on a lost autopilot link): land.
  void onFailsafeRequest(const std_msgs::String::ConstPtr& m);
  void onClock(const rosgraph_msgs::Clock::ConstPtr& m);
  void onTimer(const ros::TimerEvent&);
  bool onCommand(FlightCommand::Request& req, FlightCommand::Response& res);
  bool onTrigger(Command c, std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res);

  // Everything below runs with mutex_ held.
  void tick(double now);
  Decision handle(Command c, double now, double stamp, double height);
  void publishSticks(const model::StickInput& controller, const ros::Time& stamp, const std::string& frame);
  void publishStateIfChanged(double now, bool force);
  void publishDiagnostics(double now, const HealthVerdict& v);
  void autoSequence(double now);
  bool manualActive(double now) const;

  ros::NodeHandle nh_, pnh_;
  std::string name_;
  std::mutex mutex_;
  LogThrottle warn_{1.0};  // per reason, on wall time (sim time may stand still)
  FlightStateMachine machine_;
  HealthMonitor health_;
  bool started_ = false;

  // Auto sequence (simulation, demo): arm + take off at auto_takeoff_at_s, mission once
  // hovering, land at auto_land_at_s; start_airborne: begin hovering at the first state.
  double auto_takeoff_at_s_ = -1.0, auto_land_at_s_ = -1.0;
  bool auto_mission_ = false, start_airborne_ = false, auto_takeoff_done_ = false, auto_land_done_ = false;
  bool auto_mission_done_ = false;

  double manual_timeout_s_ = 0.5, manual_stamp_ = -1.0;
  model::StickInput manual_;
  bool have_planner_ = false;
  controller::ReferenceState planner_;
  std::string state_frame_ = "odom";
  double last_controller_ = -1.0, last_tick_ = -1.0, last_diag_ = -1.0, last_state_pub_ = -1.0;
  double saturation_level_ = 0.999, tick_period_s_ = 0.02;
  FlightMode published_mode_ = FlightMode::kDisarmed;
  std::string published_reason_;
  double flow_level_after_s_ = 3.0;  // flow invalid this long: level attitude instead of closed loop
  double open_loop_recover_s_ = 1.0;  // IMU, estimate, flow and baro good this long: an open-loop landing closes the loop again
  double recover_since_ = -1.0;
  bool level_attitude_ = false;  // flow hover failsafe: lat/lon neutral (hold attitude, height)
  HealthVerdict last_verdict_;

  ros::Publisher reference_pub_, control_pub_, state_pub_, diag_pub_, marker_pub_;
  ros::Subscriber state_sub_, estimate_sub_, imu_sub_, baro_sub_, flow_sub_, scan_sub_, planner_sub_,
      controller_sub_, manual_sub_, clock_sub_, failsafe_sub_, flow_twist_sub_;
  // Recent estimates (stamp order) for the flow innovation test and the last trusted velocity.
  struct Recent {
    double t;
    double vx_body, vy_body, var_x, var_y;
    controller::VehicleState s;
  };
  std::deque<Recent> recent_;
  void onFlowTwist(const geometry_msgs::TwistWithCovarianceStamped::ConstPtr& m);
  ros::ServiceServer command_srv_;
  std::vector<ros::ServiceServer> trigger_srvs_;
  ros::Timer timer_;
};

}  // namespace flight
}  // namespace uav_indoor_nav
