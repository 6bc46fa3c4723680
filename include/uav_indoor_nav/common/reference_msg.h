// The Reference message from a reference state (planner::PlannerReference,
// controller::ReferenceState: Eigen position, velocity and acceleration, yaw, yaw_rate), so the
// planner and the flight manager fill it the same way.
#pragma once

#include "uav_indoor_nav/Reference.h"

namespace uav_indoor_nav {

template <class ReferenceState>
void fillReferenceMsg(const ReferenceState& r, uav_indoor_nav::Reference& msg) {
  msg.position.x = r.position.x();
  msg.position.y = r.position.y();
  msg.position.z = r.position.z();
  msg.velocity.x = r.velocity.x();
  msg.velocity.y = r.velocity.y();
  msg.velocity.z = r.velocity.z();
  msg.acceleration.x = r.acceleration.x();
  msg.acceleration.y = r.acceleration.y();
  msg.acceleration.z = r.acceleration.z();
  msg.yaw = r.yaw;
  msg.yaw_rate = r.yaw_rate;
}

}  // namespace uav_indoor_nav
