// The planner's ScanView of a sensor_msgs/LaserScan: the ranges borrowed from the message (not
// copied; the message must outlive the view), so the nodelet and planner_replay read a scan the
// same way.
#pragma once

#include <sensor_msgs/LaserScan.h>

#include "uav_indoor_nav/planner/wall_follow.h"

namespace uav_indoor_nav {
namespace planner {

inline ScanView scanView(const sensor_msgs::LaserScan& scan) {
  ScanView v;
  v.ranges = scan.ranges.data();
  v.count = scan.ranges.size();
  v.angle_min = scan.angle_min;
  v.angle_max = scan.angle_max;
  v.angle_increment = scan.angle_increment;
  v.range_min = scan.range_min;
  v.range_max = scan.range_max;
  return v;
}

}  // namespace planner
}  // namespace uav_indoor_nav
