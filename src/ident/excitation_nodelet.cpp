// uav_indoor_nav/ExcitationNodelet: identification excitation (see excitation_ros.h).
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include <memory>

#include "uav_indoor_nav/ident/excitation_ros.h"

namespace uav_indoor_nav {

class ExcitationNodelet : public nodelet::Nodelet {
 private:
  void onInit() override {
    excitation_.reset(new ident::ExcitationRos(getNodeHandle(), getPrivateNodeHandle(), getName()));
  }
  std::unique_ptr<ident::ExcitationRos> excitation_;
};

}  // namespace uav_indoor_nav

PLUGINLIB_EXPORT_CLASS(uav_indoor_nav::ExcitationNodelet, nodelet::Nodelet)
