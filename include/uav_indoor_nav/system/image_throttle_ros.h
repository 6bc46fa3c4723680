// ROS side of the offboard camera stream: camera/image_raw -> offboard/camera/image, at most
// ~max_rate_hz frames per second of stamps, each ~downscale times smaller in width and height.
// Lazy: it subscribes to the camera only while offboard/camera/image has a subscriber, so
// nothing is received, converted or sent while nobody watches. The publisher queue is one
// frame deep: a subscriber behind a stalled link holds at most one frame, never the camera.
#pragma once

#include <ros/ros.h>
#include <sensor_msgs/Image.h>

#include <mutex>

#include "uav_indoor_nav/common/log_throttle.h"
#include "uav_indoor_nav/system/image_throttle.h"

namespace uav_indoor_nav {
namespace system {

class ImageThrottleRos {
 public:
  ImageThrottleRos(ros::NodeHandle nh, ros::NodeHandle pnh);

 private:
  void connectionChanged();
  void imageCb(const sensor_msgs::ImageConstPtr& msg);

  ros::NodeHandle nh_;
  ImageThrottleConfig cfg_;
  std::mutex mutex_;  // the (un)subscribe made in connection callbacks against the image callback
  LogThrottle warn_{5.0};  // per reason, on wall time (sim time may stand still)
  RateGate gate_;
  ros::Publisher pub_;
  ros::Subscriber sub_;
};

}  // namespace system
}  // namespace uav_indoor_nav
