// CARMEN text laser logs (the format of the classic public indoor 2D-laser data sets):
//   FLASER n r1 .. rn x y theta odom_x odom_y odom_theta ipc_timestamp ipc_hostname logger_timestamp
// n ranges [m] over a 180 deg fan, right to left; (x, y, theta) the laser pose of the log (its
// reference, corrected or simulated), odom_* the wheel odometry. Other line types are skipped.
// Also a TUM trajectory writer (time x y z qx qy qz qw). ROS-free.
#pragma once

#include <istream>
#include <ostream>
#include <string>
#include <vector>

#include "uav_indoor_nav/laser_odom/scan_matcher.h"

namespace uav_indoor_nav {
namespace laser_odom {

struct CarmenLaser {
  std::vector<float> ranges;
  Pose2 pose, odom;
  double timestamp = 0.0;  // ipc_timestamp [s]
  std::string host;
  double logger_timestamp = 0.0;
};

struct CarmenReadResult {
  std::vector<CarmenLaser> scans;
  std::string error;  // "line N: what" for the first malformed FLASER line (reading stops there)
  std::size_t skipped_lines = 0;  // lines of other types
};

CarmenReadResult readCarmenLog(std::istream& in);
/// One FLASER line as the format says (timestamps with 6 decimals).
void writeCarmenLaser(std::ostream& out, const CarmenLaser& s);

/// The CARMEN scan as a Scan: fov [rad] centred on the laser's x axis, beam spacing
/// fov / (n - 1); ranges at or above max_range_m are no returns.
Scan carmenToScan(const CarmenLaser& c, double fov_rad, double max_range_m);

/// "time x y 0 0 0 sin(yaw/2) cos(yaw/2)".
void writeTumPose(std::ostream& out, double t, const Pose2& p);

}  // namespace laser_odom
}  // namespace uav_indoor_nav
