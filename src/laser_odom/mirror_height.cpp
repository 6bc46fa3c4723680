#include "uav_indoor_nav/laser_odom/mirror_height.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace uav_indoor_nav {
namespace laser_odom {

const char* toString(MirrorStatus s) {
  switch (s) {
    case MirrorStatus::kOk: return "ok";
    case MirrorStatus::kTooFewReturns: return "too few mirror beams returned";
    case MirrorStatus::kSpread: return "mirror beams disagree (a step, sill or table edge under them)";
    case MirrorStatus::kTilted: return "tilted beyond max_tilt_deg";
  }
  return "?";
}

MirrorHeight mirrorHeight(const float* ranges, std::size_t count, double angle_min, double angle_increment,
                          const LaserMirror& mirror, const MirrorHeightParams& p,
                          const Eigen::Matrix3d& R_level_body, const Eigen::Isometry3d& T_base_laser) {
  MirrorHeight out;
  if (R_level_body(2, 2) < std::cos(p.max_tilt_deg * M_PI / 180.0)) {
    out.status = MirrorStatus::kTilted;
    return out;
  }
  // Floor point in base_link: T_base_laser (mirror point + s ray), s = range - mirror distance;
  // its level-frame z is minus the height.
  const Eigen::Isometry3d T = Eigen::Isometry3d(R_level_body) * T_base_laser;
  std::vector<double> h;
  h.reserve(static_cast<std::size_t>(std::max(0, mirror.beams)));
  for (int i = std::max(0, mirror.first_beam); i < mirror.first_beam + mirror.beams && i < static_cast<int>(count); ++i) {
    const double r = ranges[i];
    if (!std::isfinite(r) || r <= mirror.mirror_distance_m) continue;
    const double b = angle_min + i * angle_increment;
    const Eigen::Vector3d f = T * (mirror.mirrorPoint(b) + (r - mirror.mirror_distance_m) * mirror.ray(b));
    h.push_back(-f.z());
  }
  const int n = static_cast<int>(h.size());
  out.used = n;
  if (n < std::max(1, p.min_beams)) return out;
  std::sort(h.begin(), h.end());
  // With 6 or more, the extremes are left out (one beam's 6-sigma noise is no step).
  const int trim = n >= 6 ? 1 : 0;
  out.spread_m = h[n - 1 - trim] - h[trim];
  out.height_m = n % 2 ? h[n / 2] : 0.5 * (h[n / 2 - 1] + h[n / 2]);
  out.status = out.spread_m > p.max_spread_m ? MirrorStatus::kSpread : MirrorStatus::kOk;
  return out;
}

void maskMirrorBeams(const LaserMirror& mirror, std::vector<float>& ranges) {
  for (int i = std::max(0, mirror.first_beam); i < mirror.first_beam + mirror.beams && i < static_cast<int>(ranges.size()); ++i)
    ranges[i] = std::numeric_limits<float>::quiet_NaN();
}

}  // namespace laser_odom
}  // namespace uav_indoor_nav
