// ROS shell of the optical-flow velocity sensor: subscribes camera/image_raw,
// camera/camera_info, imu/data, odom (height) and baro/pressure (height until odom
// exists), reads the camera mounting from TF, publishes flow/twist, flow/status and
// diagnostics. Images wait (boundedly) in a FrameQueue until imu/data covers their stamps.
// Only translates; the work is in FlowVelocity. The callbacks run on the nodelet's own
// single-threaded queue (reconfigure and timers too); the mutex guards the state against the
// first reconfigure call, made from onInit.
#pragma once

#include <boost/thread/recursive_mutex.hpp>
#include <diagnostic_updater/diagnostic_updater.h>
#include <dynamic_reconfigure/server.h>
#include <geometry_msgs/TwistWithCovarianceStamped.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/FluidPressure.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/Imu.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <chrono>
#include <memory>
#include <mutex>
#include <string>

#include "uav_indoor_nav/FlowConfig.h"
#include "uav_indoor_nav/FlowStatus.h"
#include "uav_indoor_nav/common/log_throttle.h"
#include "uav_indoor_nav/estimator/baro_height.h"
#include "uav_indoor_nav/flow/flow_velocity.h"
#include "uav_indoor_nav/flow/frame_queue.h"
#include "uav_indoor_nav/flow/stamped_buffer.h"
#include "uav_indoor_nav/flow/time_offset.h"

#include <vector>

namespace uav_indoor_nav {
namespace flow {

class FlowRos {
 public:
  FlowRos(ros::NodeHandle nh, ros::NodeHandle pnh);

 private:
  void imageCb(const sensor_msgs::ImageConstPtr& msg);
  void cameraInfoCb(const sensor_msgs::CameraInfoConstPtr& msg);
  void imuCb(const sensor_msgs::ImuConstPtr& msg);
  void odomCb(const nav_msgs::OdometryConstPtr& msg);
  void baroCb(const sensor_msgs::FluidPressureConstPtr& msg);
  void reconfigureCb(uav_indoor_nav::FlowConfig& c, uint32_t level);
  void updateMounting();
  bool heightAt(double t, double* h, std::string* why);
  /// Processes the queued frames that may go now (in stamp order).
  void releaseFrames();
  struct Queued {
    sensor_msgs::ImageConstPtr msg;
    std::chrono::steady_clock::time_point wall0;
  };
  void processFrame(const FrameQueue<Queued>::Frame& f, Release why_released);
  void publishStatus(uav_indoor_nav::FlowStatusPtr status, const std::string& why,
                     std::chrono::steady_clock::time_point wall0);
  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat);
  void updateTimeOffset(const FlowResult& r);
  double wallNow() const;

  ros::NodeHandle nh_, pnh_;
  ros::Subscriber image_sub_, info_sub_, imu_sub_, odom_sub_, baro_sub_;
  ros::Publisher twist_pub_, status_pub_;
  ros::WallTimer wait_timer_, diag_timer_;
  diagnostic_updater::Updater updater_;
  std::unique_ptr<dynamic_reconfigure::Server<uav_indoor_nav::FlowConfig>> reconfigure_;
  boost::recursive_mutex reconfigure_mutex_;
  tf2_ros::Buffer tf_buffer_;
  tf2_ros::TransformListener tf_listener_;

  std::mutex mutex_;
  flow::FlowConfig cfg_;
  std::unique_ptr<FlowVelocity> flow_;
  AttitudeBuffer attitude_;
  ScalarBuffer odom_height_, baro_height_;
  FrameQueue<Queued> queue_;
  double time_offset_s_{0.0};  // t_imu = t_image + time_offset_s
  // Online estimate of the offset (time_offset.h): corrections applied to time_offset_s_.
  bool estimate_time_offset_{false};
  double time_offset_min_correction_s_{0.001};
  TimeOffsetEstimator offset_estimator_;
  int n_offset_corrections_{0};
  std::string offset_status_;  // the estimator's last message (diagnostics)
  // diagnostics: frame counts by outcome, and the wait (arrival to release) of recent frames
  std::size_t n_images_{0}, n_covered_{0}, n_at_stamp_{0}, n_timed_out_{0}, n_timed_out_lost_{0},
      n_refused_order_{0}, n_valid_{0};
  std::vector<double> wait_ms_;  // ring of the last 1000 waits
  std::size_t wait_next_{0};
  LogThrottle warn_{5.0};  // per topic and reason, on wall time (sim time may stand still)
  bool have_info_{false};
  CameraIntrinsics intrinsics_;
  bool have_mount_{false};
  double first_image_t_{-1.0}, latest_image_t_{-1.0};
  double mount_wait_s_{1.0};
  std::string base_frame_, camera_frame_;
  estimator::BaroReference baro_reference_;  // P0: the estimator's rule (mean at rest)
  double baro_initial_height_{1.5}, baro_tau_s_{0.5}, baro_filtered_{0.0}, baro_last_t_{-1.0};
};

}  // namespace flow
}  // namespace uav_indoor_nav
