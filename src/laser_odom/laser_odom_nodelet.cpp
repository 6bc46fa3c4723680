// LaserOdomNodelet: the laser scan-matching odometry in the nodelet manager (see LaserOdomRos).
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include <memory>

#include "uav_indoor_nav/laser_odom/laser_odom_ros.h"

namespace uav_indoor_nav {

class LaserOdomNodelet : public nodelet::Nodelet {
 private:
  void onInit() override { odom_.reset(new laser_odom::LaserOdomRos(getNodeHandle(), getPrivateNodeHandle())); }
  std::unique_ptr<laser_odom::LaserOdomRos> odom_;
};

}  // namespace uav_indoor_nav

PLUGINLIB_EXPORT_CLASS(uav_indoor_nav::LaserOdomNodelet, nodelet::Nodelet)
