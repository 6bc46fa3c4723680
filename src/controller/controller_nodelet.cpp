// uav_indoor_nav/ControllerNodelet: the outer-loop controller (see controller_ros.h).
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include <memory>

#include "uav_indoor_nav/controller/controller_ros.h"

namespace uav_indoor_nav {

class ControllerNodelet : public nodelet::Nodelet {
 private:
  void onInit() override {
    controller_.reset(new controller::ControllerRos(getNodeHandle(), getPrivateNodeHandle(), getName()));
  }
  std::unique_ptr<controller::ControllerRos> controller_;
};

}  // namespace uav_indoor_nav

PLUGINLIB_EXPORT_CLASS(uav_indoor_nav::ControllerNodelet, nodelet::Nodelet)
