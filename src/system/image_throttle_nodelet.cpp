// ImageThrottleNodelet: the offboard camera stream in the onboard manager (see ImageThrottleRos).
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include <memory>

#include "uav_indoor_nav/system/image_throttle_ros.h"

namespace uav_indoor_nav {

class ImageThrottleNodelet : public nodelet::Nodelet {
 private:
  void onInit() override { node_.reset(new system::ImageThrottleRos(getNodeHandle(), getPrivateNodeHandle())); }
  std::unique_ptr<system::ImageThrottleRos> node_;
};

}  // namespace uav_indoor_nav

PLUGINLIB_EXPORT_CLASS(uav_indoor_nav::ImageThrottleNodelet, nodelet::Nodelet)
