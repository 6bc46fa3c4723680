// Shared by the flow rostests: waiting on connections and the camera_info of the synthetic
// camera.
#pragma once

#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>

#include <functional>
#include <vector>

#include "uav_indoor_nav/flow/flow_config.h"

namespace flow_test {

/// Polls (a condition, not a guess at timing) until connected() or the wall timeout.
inline bool waitFor(const std::function<bool()>& connected, double timeout_s) {
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(timeout_s);
  while (ros::ok() && ros::WallTime::now() < end) {
    if (connected()) return true;
    ros::WallDuration(0.01).sleep();
  }
  return false;
}

/// camera_info of intrinsics K with plumb_bob distortion D.
inline sensor_msgs::CameraInfoPtr cameraInfo(const uav_indoor_nav::flow::CameraIntrinsics& K,
                                             const std::vector<double>& D = {0, 0, 0, 0, 0}) {
  sensor_msgs::CameraInfoPtr ci(new sensor_msgs::CameraInfo);
  ci->width = K.width;
  ci->height = K.height;
  ci->K = {K.fx, 0, K.cx, 0, K.fy, K.cy, 0, 0, 1};
  ci->P = {K.fx, 0, K.cx, 0, 0, K.fy, K.cy, 0, 0, 0, 1, 0};
  ci->distortion_model = "plumb_bob";
  ci->D = D;
  return ci;
}

}  // namespace flow_test
