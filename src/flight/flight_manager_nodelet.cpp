// uav_indoor_nav/FlightManagerNodelet: arming, take-off, landing, failsafes (flight_manager_ros.h).
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include <memory>

#include "uav_indoor_nav/flight/flight_manager_ros.h"

namespace uav_indoor_nav {

class FlightManagerNodelet : public nodelet::Nodelet {
 private:
  void onInit() override {
    manager_.reset(new flight::FlightManagerRos(getNodeHandle(), getPrivateNodeHandle(), getName()));
  }
  std::unique_ptr<flight::FlightManagerRos> manager_;
};

}  // namespace uav_indoor_nav

PLUGINLIB_EXPORT_CLASS(uav_indoor_nav::FlightManagerNodelet, nodelet::Nodelet)
