#include "uav_indoor_nav/laser_odom/carmen_log.h"

#include <cmath>
#include <cstdio>
#include <iomanip>
#include <sstream>

namespace uav_indoor_nav {
namespace laser_odom {

CarmenReadResult readCarmenLog(std::istream& in) {
  CarmenReadResult res;
  std::string line;
  std::size_t no = 0;
  while (std::getline(in, line)) {
    ++no;
    std::istringstream ls(line);
    std::string tag;
    if (!(ls >> tag) || tag[0] == '#') continue;
    if (tag != "FLASER") {
      ++res.skipped_lines;
      continue;
    }
    auto fail = [&](const std::string& what) { res.error = "line " + std::to_string(no) + ": " + what; };
    long n = 0;
    if (!(ls >> n) || n <= 0 || n > 100000) {
      fail("FLASER without a valid reading count");
      return res;
    }
    CarmenLaser c;
    c.ranges.resize(static_cast<std::size_t>(n));
    for (long i = 0; i < n; ++i) {
      double r;
      if (!(ls >> r)) {
        fail("FLASER has fewer than the " + std::to_string(n) + " ranges it announces");
        return res;
      }
      if (!std::isfinite(r) || r < 0.0) {
        fail("FLASER range " + std::to_string(i + 1) + " is negative or not a number");
        return res;
      }
      c.ranges[i] = static_cast<float>(r);
    }
    double v[7];
    for (double& x : v)
      if (!(ls >> x) || !std::isfinite(x)) {
        fail("FLASER pose, odometry or ipc_timestamp missing or not a number");
        return res;
      }
    c.pose = Pose2{v[0], v[1], v[2]};
    c.odom = Pose2{v[3], v[4], v[5]};
    c.timestamp = v[6];
    ls >> c.host >> c.logger_timestamp;
    if (!res.scans.empty() && c.timestamp <= res.scans.back().timestamp) {
      fail("FLASER ipc_timestamp " + std::to_string(c.timestamp) + " is not after the previous one");
      return res;
    }
    res.scans.push_back(std::move(c));
  }
  return res;
}

void writeCarmenLaser(std::ostream& out, const CarmenLaser& s) {
  out << "FLASER " << s.ranges.size();
  out << std::fixed << std::setprecision(3);
  for (float r : s.ranges) out << ' ' << r;
  out << std::setprecision(6) << ' ' << s.pose.x << ' ' << s.pose.y << ' ' << s.pose.yaw << ' ' << s.odom.x << ' '
      << s.odom.y << ' ' << s.odom.yaw << ' ' << s.timestamp << ' ' << (s.host.empty() ? "sim" : s.host) << ' '
      << s.logger_timestamp << '\n';
}

Scan carmenToScan(const CarmenLaser& c, double fov_rad, double max_range_m) {
  Scan s;
  s.stamp = c.timestamp;
  const std::size_t n = c.ranges.size();
  s.angle_increment = n > 1 ? fov_rad / static_cast<double>(n - 1) : fov_rad;
  s.angle_min = -0.5 * fov_rad;
  s.range_min = 0.05;
  s.range_max = max_range_m;
  s.ranges = c.ranges;
  for (float& r : s.ranges)
    if (r >= max_range_m) r = std::numeric_limits<float>::infinity();
  return s;
}

void writeTumPose(std::ostream& out, double t, const Pose2& p) {
  char buf[200];
  std::snprintf(buf, sizeof(buf), "%.6f %.6f %.6f 0 0 0 %.9f %.9f\n", t, p.x, p.y, std::sin(0.5 * p.yaw),
                std::cos(0.5 * p.yaw));
  out << buf;
}

}  // namespace laser_odom
}  // namespace uav_indoor_nav
