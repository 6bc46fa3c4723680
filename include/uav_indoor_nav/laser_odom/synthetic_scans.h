// Synthetic 2D laser scans of line-segment worlds (rooms, corridors), for tests, the benchmark
// and the small CARMEN log. ROS-free; ray casting against segments, seeded range noise.
#pragma once

#include <Eigen/Dense>
#include <cstdint>
#include <random>
#include <vector>

#include "uav_indoor_nav/laser_odom/scan_matcher.h"

namespace uav_indoor_nav {
namespace laser_odom {

struct Segment {
  Eigen::Vector2d a, b;
};

struct SyntheticLaser {
  int beams = 1081;
  double angle_min = -2.35619449;        // -135 deg [rad]
  double angle_increment = 0.00436332313;  // 0.25 deg [rad]
  double range_min = 0.1, range_max = 30.0;  // [m]; beyond range_max: +inf
  double range_sigma = 0.01;             // [m]
};

/// Rectangle [x0, x1] x [y0, y1] as four walls.
std::vector<Segment> rectangleRoom(double x0, double y0, double x1, double y1);
/// A room with a few obstacles (boxes, a pillar), 12 x 8 m.
std::vector<Segment> furnishedRoom();
/// A corridor along x: walls y = -w/2 and y = +w/2 from x0 to x1 (no end walls).
std::vector<Segment> corridor(double x0, double x1, double width);
/// The same corridor with its walls as a SLAM map draws them: every 0.6-2 m (seeded) a bump
/// `depth` deep and 5-15 cm long (a pipe, a door frame, a broken wall line), nothing else along x.
std::vector<Segment> bumpyCorridor(double x0, double x1, double width, double depth, std::uint32_t seed);

/// Scan seen from `pose` (laser in the world). rng == nullptr: no noise.
Scan simulateScan(const std::vector<Segment>& world, const Pose2& pose, const SyntheticLaser& laser,
                  std::mt19937* rng, double stamp = 0.0);

}  // namespace laser_odom
}  // namespace uav_indoor_nav
