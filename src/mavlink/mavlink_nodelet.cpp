// MAVLink bridge to a PX4 / ArduPilot flight controller (docs/mavlink.md).
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include <memory>

#include "mavlink_ros.h"

namespace uav_indoor_nav {

class MavlinkNodelet : public nodelet::Nodelet {
 private:
  void onInit() override { bridge_ = std::make_unique<MavlinkRos>(getNodeHandle(), getPrivateNodeHandle()); }
  std::unique_ptr<MavlinkRos> bridge_;
};

}  // namespace uav_indoor_nav

PLUGINLIB_EXPORT_CLASS(uav_indoor_nav::MavlinkNodelet, nodelet::Nodelet)
