// flow/twist (geometry_msgs/TwistWithCovarianceStamped: the flow's body FLU velocity, its
// covariance) as the estimator's FlowSample. Shared by the estimator nodelet and the offline
// bag replay.
#pragma once

#include <cmath>

#include <geometry_msgs/TwistWithCovarianceStamped.h>

#include "uav_indoor_nav/common/frames.h"
#include "uav_indoor_nav/estimator/state_estimator.h"

namespace uav_indoor_nav {
namespace estimator {

/// partial_covariance (optional): set when the covariance is given for one horizontal axis
/// only (then flow_sigma is used for both).
inline FlowSample flowSampleFromTwist(const geometry_msgs::TwistWithCovarianceStamped& msg,
                                      bool* partial_covariance = nullptr) {
  FlowSample f;
  f.t = msg.header.stamp.toSec();
  const auto& lin = msg.twist.twist.linear;
  const Eigen::Vector3d v_frd = frames::fluToFrd(Eigen::Vector3d(lin.x, lin.y, lin.z));
  f.velocity_frd = v_frd.head<2>();
  const auto& c = msg.twist.covariance;  // row-major 6x6, (x y z rx ry rz), FLU
  const bool finite = std::isfinite(c[0]) && std::isfinite(c[7]) && std::isfinite(c[1]) && std::isfinite(c[6]);
  if (partial_covariance) *partial_covariance = false;
  if (!finite || (c[0] > 0.0 && c[7] > 0.0)) {
    // FLU -> FRD flips y: the xy covariance changes sign (non-finite: the estimator refuses it).
    f.covariance << c[0], -c[1], -c[6], c[7];
  } else if ((c[0] > 0.0 || c[7] > 0.0) && partial_covariance) {
    *partial_covariance = true;
  }  // else (zeros or -1 "unknown"): none given, flow_sigma is used
  // The climb rate only with its own finite variance (the flow's z sigma); else not measured
  // (the horizontal velocity is still used).
  if (std::isfinite(v_frd.z()) && std::isfinite(c[14]) && c[14] > 0.0) {
    f.climb_frd = v_frd.z();
    f.climb_var = c[14];
  }
  return f;
}

}  // namespace estimator
}  // namespace uav_indoor_nav
