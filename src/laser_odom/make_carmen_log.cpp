// make_carmen_log: a small CARMEN log (FLASER, 181 beams over 180 deg, 10 Hz) of a synthetic
// flight around the furnished room, its true laser poses as the log's pose fields.
//   make_carmen_log --out room.log [--seconds 30] [--seed 1]
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <string>

#include "uav_indoor_nav/laser_odom/carmen_log.h"
#include "uav_indoor_nav/laser_odom/synthetic_scans.h"

using namespace uav_indoor_nav::laser_odom;

int main(int argc, char** argv) {
  std::string out;
  double seconds = 30.0;
  unsigned seed = 1;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--out") out = argv[i + 1];
    else if (a == "--seconds") seconds = std::atof(argv[i + 1]);
    else if (a == "--seed") seed = static_cast<unsigned>(std::atoi(argv[i + 1]));
  }
  if (out.empty() || !(seconds > 0.0)) {
    std::fprintf(stderr, "usage: make_carmen_log --out room.log [--seconds 30 (> 0)] [--seed 1]\n");
    return 2;
  }
  std::ofstream o(out);
  if (!o) {
    std::fprintf(stderr, "make_carmen_log: cannot write %s\n", out.c_str());
    return 1;
  }
  o << "# synthetic CARMEN log: furnished room, 181 beams over 180 deg, 10 Hz, range sigma 0.01 m\n";
  SyntheticLaser laser;
  laser.beams = 181;
  laser.angle_min = -0.5 * M_PI;
  laser.angle_increment = M_PI / 180.0;
  laser.range_max = 40.0;
  std::mt19937 rng(seed);
  const auto world = furnishedRoom();
  for (int k = 0; k * 0.1 <= seconds; ++k) {
    const double t = 1000.0 + 0.1 * k;
    const double th = 0.2 * (t - 1000.0);
    const Pose2 p{2.0 + 4.0 * std::cos(th), 1.0 + 2.2 * std::sin(th), wrapAngle(th + 1.5707963)};
    const Scan s = simulateScan(world, p, laser, &rng, t);
    CarmenLaser c;
    c.ranges = s.ranges;
    for (float& r : c.ranges)
      if (!std::isfinite(r)) r = 81.91f;  // the usual "no return" value of SICK logs
    c.pose = p;
    c.odom = p;
    c.timestamp = t;
    c.host = "sim";
    c.logger_timestamp = t;
    writeCarmenLaser(o, c);
  }
  return 0;
}
