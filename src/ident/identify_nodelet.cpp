// uav_indoor_nav/IdentifyNodelet: the identification flight's excitation (see identify_ros.h).
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include <memory>

#include "uav_indoor_nav/ident/identify_ros.h"

namespace uav_indoor_nav {

class IdentifyNodelet : public nodelet::Nodelet {
 private:
  void onInit() override { identify_.reset(new ident::IdentifyRos(getNodeHandle(), getPrivateNodeHandle(), getName())); }
  std::unique_ptr<ident::IdentifyRos> identify_;
};

}  // namespace uav_indoor_nav

PLUGINLIB_EXPORT_CLASS(uav_indoor_nav::IdentifyNodelet, nodelet::Nodelet)
