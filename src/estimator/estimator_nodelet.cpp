// EstimatorNodelet: the state estimator (paper eq. 13, 14) in the nodelet manager.
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include <memory>

#include "uav_indoor_nav/estimator/estimator_ros.h"

namespace uav_indoor_nav {

class EstimatorNodelet : public nodelet::Nodelet {
  void onInit() override {
    node_.reset(new estimator::EstimatorRos(getNodeHandle(), getPrivateNodeHandle(), getName()));
  }
  std::unique_ptr<estimator::EstimatorRos> node_;
};

}  // namespace uav_indoor_nav

PLUGINLIB_EXPORT_CLASS(uav_indoor_nav::EstimatorNodelet, nodelet::Nodelet)
