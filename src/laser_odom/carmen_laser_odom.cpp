// carmen_laser_odom: runs the scan matcher alone on a CARMEN laser log and writes the matched
// poses as a TUM trajectory (and, with --reference, the log's own poses in the same format) so
// the drift can be scored with standard tools (e.g. evo_ape tum reference.tum matched.tum).
//   carmen_laser_odom --log in.log --out matched.tum [--reference ref.tum] [--fov-deg 180]
//                     [--max-range 40] [--anchor log|origin]
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <string>

#include "uav_indoor_nav/laser_odom/carmen_log.h"
#include "uav_indoor_nav/laser_odom/scan_matcher.h"

using namespace uav_indoor_nav::laser_odom;

int main(int argc, char** argv) {
  std::string log, out, ref, anchor = "log";
  double fov_deg = 180.0, max_range = 40.0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "carmen_laser_odom: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--log") log = next();
    else if (a == "--out") out = next();
    else if (a == "--reference") ref = next();
    else if (a == "--anchor") anchor = next();
    else if (a == "--fov-deg") fov_deg = std::atof(next().c_str());
    else if (a == "--max-range") max_range = std::atof(next().c_str());
    else {
      std::fprintf(stderr, "carmen_laser_odom: unknown argument %s\n"
                           "usage: carmen_laser_odom --log in.log --out matched.tum [--reference ref.tum] "
                           "[--fov-deg 180] [--max-range 40] [--anchor log|origin]\n", a.c_str());
      return 2;
    }
  }
  if (log.empty() || out.empty()) {
    std::fprintf(stderr, "carmen_laser_odom: --log and --out are required\n");
    return 2;
  }
  if (!(fov_deg > 0.0 && fov_deg <= 360.0)) {
    std::fprintf(stderr, "carmen_laser_odom: --fov-deg %g outside (0, 360]\n", fov_deg);
    return 2;
  }
  if (!(max_range > 0.0)) {
    std::fprintf(stderr, "carmen_laser_odom: --max-range %g must be > 0\n", max_range);
    return 2;
  }
  if (anchor != "log" && anchor != "origin") {
    std::fprintf(stderr, "carmen_laser_odom: --anchor must be log or origin, not %s\n", anchor.c_str());
    return 2;
  }
  std::ifstream in(log);
  if (!in) {
    std::fprintf(stderr, "carmen_laser_odom: cannot open %s\n", log.c_str());
    return 1;
  }
  const CarmenReadResult r = readCarmenLog(in);
  if (!r.error.empty()) {
    std::fprintf(stderr, "carmen_laser_odom: %s: %s\n", log.c_str(), r.error.c_str());
    return 1;
  }
  if (r.scans.empty()) {
    std::fprintf(stderr, "carmen_laser_odom: %s has no FLASER lines\n", log.c_str());
    return 1;
  }
  std::ofstream o(out), rf;
  if (!o) {
    std::fprintf(stderr, "carmen_laser_odom: cannot write %s\n", out.c_str());
    return 1;
  }
  if (!ref.empty()) {
    rf.open(ref);
    if (!rf) {
      std::fprintf(stderr, "carmen_laser_odom: cannot write %s\n", ref.c_str());
      return 1;
    }
  }
  MatcherConfig mc;
  mc.min_points = 40;
  mc.search_half_width = 3;
  LaserOdometry odo(mc);
  const Pose2 origin = anchor == "log" ? r.scans.front().pose : Pose2{};
  std::size_t failed = 0;
  for (const CarmenLaser& c : r.scans) {
    const OdometryStep s = odo.addScan(carmenToScan(c, fov_deg * M_PI / 180.0, max_range));
    if (!s.match.usable() && !s.new_keyframe) ++failed;
    writeTumPose(o, c.timestamp, origin * s.pose);
    if (rf) writeTumPose(rf, c.timestamp, c.pose);
  }
  std::printf("carmen_laser_odom: %zu scans, %zu without a match, %zu other lines skipped -> %s\n",
              r.scans.size(), failed, r.skipped_lines, out.c_str());
  return 0;
}
