// ROS I/O of the state estimator: translates imu/data, baro/pressure, flow/twist (ENU/FLU, see
// docs/CONTRACT.md) into StateEstimator calls (NED/FRD, via common/frames.h) and publishes odom
// (frame odom, child base_link, twist in base_link) and TF odom -> base_link at each 20 ms tick,
// plus diagnostics. Callbacks run on the nodelet's single-threaded queue; the mutex guards the
// estimator against the reconfigure and diagnostics callbacks all the same.
#pragma once

#include <diagnostic_updater/diagnostic_updater.h>
#include <dynamic_reconfigure/server.h>
#include <geometry_msgs/TwistWithCovarianceStamped.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <sensor_msgs/FluidPressure.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/Range.h>
#include <std_srvs/Trigger.h>
#include <tf2_ros/transform_broadcaster.h>

#include <memory>
#include <mutex>
#include <string>

#include "uav_indoor_nav/EstimatorConfig.h"
#include "uav_indoor_nav/FlightState.h"
#include "uav_indoor_nav/common/log_throttle.h"
#include "uav_indoor_nav/estimator/state_estimator.h"

namespace uav_indoor_nav {
namespace estimator {

class EstimatorRos {
 public:
  /// name: the nodelet's name, for NODELET_* logging.
  EstimatorRos(ros::NodeHandle nh, ros::NodeHandle pnh, const std::string& name);
  const std::string& getName() const { return name_; }

 private:
  void imuCallback(const sensor_msgs::ImuConstPtr& msg);
  void baroCallback(const sensor_msgs::FluidPressureConstPtr& msg);
  void flowCallback(const geometry_msgs::TwistWithCovarianceStampedConstPtr& msg);
  void laserCallback(const nav_msgs::OdometryConstPtr& msg);
  void rangeCallback(const sensor_msgs::RangeConstPtr& msg);
  void flightStateCallback(const uav_indoor_nav::FlightStateConstPtr& msg);
  void reconfigure(uav_indoor_nav::EstimatorConfig& c, uint32_t level);
  bool recalibrate(std_srvs::Trigger::Request& req, std_srvs::Trigger::Response& res);
  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat);
  void publish(const sensor_msgs::Imu& imu);
  void warnRejected(const char* topic, InputStatus s, double stamp);

  ros::NodeHandle nh_, pnh_;
  std::string name_;
  std::mutex mutex_;
  LogThrottle warn_{2.0};  // per topic and reason, on wall time (sim time may stand still)
  StateEstimator estimator_;
  EstimatorConfig base_config_;
  std::string odom_frame_, base_frame_;
  bool publish_tf_ = true;
  double attitude_sigma_rp_, attitude_sigma_yaw_, rate_sigma_;  // when the IMU gives no covariance
  ros::Subscriber imu_sub_, baro_sub_, flow_sub_, laser_sub_, range_sub_, flight_state_sub_;
  double range_offset_m_ = 0.0;  // range/down origin below base_link along the body's down axis [m]
  ros::Publisher odom_pub_;
  ros::ServiceServer recalibrate_srv_;
  tf2_ros::TransformBroadcaster tf_;
  std::unique_ptr<dynamic_reconfigure::Server<uav_indoor_nav::EstimatorConfig>> reconfigure_;
  diagnostic_updater::Updater updater_;
  ros::WallTimer diag_timer_;
  // Rates over the diagnostics period, in stamp time.
  EstimatorCounters last_counters_;
  double last_diag_stamp_ = 0.0;
};

}  // namespace estimator
}  // namespace uav_indoor_nav
