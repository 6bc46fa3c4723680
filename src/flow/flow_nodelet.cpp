// FlowNodelet: the optical-flow velocity sensor in the nodelet manager (see FlowRos).
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include <memory>

#include "uav_indoor_nav/flow/flow_ros.h"

namespace uav_indoor_nav {

class FlowNodelet : public nodelet::Nodelet {
 private:
  void onInit() override { flow_.reset(new flow::FlowRos(getNodeHandle(), getPrivateNodeHandle())); }
  std::unique_ptr<flow::FlowRos> flow_;
};

}  // namespace uav_indoor_nav

PLUGINLIB_EXPORT_CLASS(uav_indoor_nav::FlowNodelet, nodelet::Nodelet)
