// The laser's height mirror (laser_height:=mirror): a small mirror behind the scanner deflects
// a few beams of the scan down to the floor, as the indoor MAVs of Freiburg and MIT did. The
// same geometry is the simulator's truth and the onboard extraction's model. ROS-free.
#pragma once

#include <cmath>
#include <string>

#include <Eigen/Core>

namespace uav_indoor_nav {

struct LaserMirror {
  int first_beam = 0;               // index of the first deflected beam in the scan
  int beams = 12;                   // deflected beams (first_beam ... first_beam + beams - 1)
  double deflection_deg = 90.0;     // deflected beam below the scan plane [deg] (90: straight down)
  double mirror_distance_m = 0.05;  // laser centre to the mirror along the beam [m] (counted in the range)

  /// "" if usable for a scan of scan_beams beams, else one line naming the problem.
  std::string check(int scan_beams) const {
    if (beams < 1) return "mirror beams " + std::to_string(beams) + " < 1";
    if (first_beam < 0 || first_beam + beams > scan_beams)
      return "mirror beams " + std::to_string(first_beam) + ".." + std::to_string(first_beam + beams - 1) +
             " outside the scan's 0.." + std::to_string(scan_beams - 1);
    if (!(deflection_deg >= 30.0 && deflection_deg <= 150.0))
      return "mirror deflection " + std::to_string(deflection_deg) + " deg outside [30, 150]";
    if (!(mirror_distance_m >= 0.0 && mirror_distance_m <= 0.5))
      return "mirror distance " + std::to_string(mirror_distance_m) + " m outside [0, 0.5]";
    return "";
  }
  /// The keys of config/laser_mirror.yaml, one reader for the simulator and the onboard
  /// nodelet: nh is a ros::NodeHandle (any type with param(key, value, default)); the current
  /// values are the defaults.
  template <class NodeHandle>
  void readParams(NodeHandle& nh) {
    nh.param("mirror_first_beam", first_beam, first_beam);
    nh.param("mirror_beams", beams, beams);
    nh.param("mirror_deflection_deg", deflection_deg, deflection_deg);
    nh.param("mirror_distance_m", mirror_distance_m, mirror_distance_m);
  }
  bool covers(int beam) const { return beam >= first_beam && beam < first_beam + beams; }
  /// Where the beam of bearing b (laser frame, z up) leaves the mirror ...
  Eigen::Vector3d mirrorPoint(double bearing) const {
    return mirror_distance_m * Eigen::Vector3d(std::cos(bearing), std::sin(bearing), 0.0);
  }
  /// ... and its direction after the mirror: the beam's azimuth, deflection_deg below the plane.
  Eigen::Vector3d ray(double bearing) const {
    const double d = deflection_deg * M_PI / 180.0;
    return Eigen::Vector3d(std::cos(d) * std::cos(bearing), std::cos(d) * std::sin(bearing), -std::sin(d));
  }
};

}  // namespace uav_indoor_nav
