#include "uav_indoor_nav/laser_odom/synthetic_scans.h"

#include <algorithm>

#include <cmath>
#include <limits>

namespace uav_indoor_nav {
namespace laser_odom {

std::vector<Segment> rectangleRoom(double x0, double y0, double x1, double y1) {
  const Eigen::Vector2d a(x0, y0), b(x1, y0), c(x1, y1), d(x0, y1);
  return {{a, b}, {b, c}, {c, d}, {d, a}};
}

std::vector<Segment> furnishedRoom() {
  std::vector<Segment> w = rectangleRoom(-4.0, -3.0, 8.0, 5.0);
  auto box = [&w](double x0, double y0, double x1, double y1) {
    for (const Segment& s : rectangleRoom(x0, y0, x1, y1)) w.push_back(s);
  };
  box(2.0, 2.0, 3.0, 2.6);
  box(-3.0, -2.5, -2.2, -1.5);
  box(5.5, -1.0, 5.9, -0.6);
  w.push_back({{6.0, 5.0}, {8.0, 3.0}});  // a cut corner
  return w;
}

std::vector<Segment> corridor(double x0, double x1, double width) {
  return {{{x0, -0.5 * width}, {x1, -0.5 * width}}, {{x0, 0.5 * width}, {x1, 0.5 * width}}};
}

std::vector<Segment> bumpyCorridor(double x0, double x1, double width, double depth, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> gap(0.6, 2.0), length(0.05, 0.15);
  std::vector<Segment> w;
  for (const double side : {-1.0, 1.0}) {
    const double y = side * 0.5 * width, yb = y - side * depth;  // bumps stand into the corridor
    double x = x0;
    while (x < x1) {
      const double b0 = std::min(x1, x + gap(rng)), b1 = std::min(x1, b0 + length(rng));
      w.push_back({{x, y}, {b0, y}});
      if (b1 > b0) {
        w.push_back({{b0, y}, {b0, yb}});
        w.push_back({{b0, yb}, {b1, yb}});
        w.push_back({{b1, yb}, {b1, y}});
      }
      x = b1;
    }
  }
  return w;
}

Scan simulateScan(const std::vector<Segment>& world, const Pose2& pose, const SyntheticLaser& laser,
                  std::mt19937* rng, double stamp) {
  Scan s;
  s.stamp = stamp;
  s.angle_min = laser.angle_min;
  s.angle_increment = laser.angle_increment;
  s.range_min = laser.range_min;
  s.range_max = laser.range_max;
  s.ranges.resize(laser.beams);
  std::normal_distribution<double> noise(0.0, laser.range_sigma);
  const Eigen::Vector2d o = pose.t();
  for (int i = 0; i < laser.beams; ++i) {
    const double a = pose.yaw + laser.angle_min + i * laser.angle_increment;
    const Eigen::Vector2d d(std::cos(a), std::sin(a));
    double best = std::numeric_limits<double>::infinity();
    for (const Segment& w : world) {
      // o + r d = a + u (b - a)
      const Eigen::Vector2d e = w.b - w.a;
      const double den = d.x() * (-e.y()) - d.y() * (-e.x());
      if (std::abs(den) < 1e-12) continue;
      const Eigen::Vector2d f = w.a - o;
      const double r = (f.x() * (-e.y()) - f.y() * (-e.x())) / den;
      const double u = (d.x() * f.y() - d.y() * f.x()) / den;
      if (r > 0.0 && u >= 0.0 && u <= 1.0 && r < best) best = r;
    }
    if (std::isfinite(best) && rng) best += noise(*rng);
    s.ranges[i] = (std::isfinite(best) && best <= laser.range_max) ? static_cast<float>(best)
                                                                     : std::numeric_limits<float>::infinity();
  }
  return s;
}

}  // namespace laser_odom
}  // namespace uav_indoor_nav
