// A numeric parameter read with its range: a value outside it is one clear ERROR line naming the
// parameter, its value and the range, and the default is used (a bad period or timeout would
// otherwise misbehave silently: a timer that never fires, a wait that always times out).
#pragma once

#include <ros/ros.h>

#include <string>

namespace uav_indoor_nav {

/// who: the node or nodelet, for the message ("flow", "estimator", ...).
inline double checkedParam(const ros::NodeHandle& pnh, const std::string& who, const std::string& name, double def,
                           double lo, double hi) {
  double v = def;
  pnh.param(name, v, def);
  if (!(v >= lo && v <= hi)) {
    ROS_ERROR("%s: parameter %s = %g outside [%g, %g]: using %g", who.c_str(), pnh.resolveName(name).c_str(), v, lo,
              hi, def);
    v = def;
  }
  return v;
}

}  // namespace uav_indoor_nav
