// Height from the laser's height mirror (laser_height:=mirror, common/laser_mirror.h): the
// deflected beams' floor points, levelled with the AHRS roll/pitch, give the height of
// base_link above the floor; beams that disagree (a sill, a table edge, a step under part of
// them) give none. ROS-free.
#pragma once

#include <cstddef>
#include <vector>

#include <Eigen/Geometry>

#include "uav_indoor_nav/common/laser_mirror.h"

namespace uav_indoor_nav {
namespace laser_odom {

struct MirrorHeightParams {
  int min_beams = 3;           // returns needed for a height
  double max_spread_m = 0.06;  // heights of the beams further apart than this: a step under them, none
  double max_tilt_deg = 45.0;  // no height beyond this tilt
};

enum class MirrorStatus { kOk, kTooFewReturns, kSpread, kTilted };
const char* toString(MirrorStatus s);

struct MirrorHeight {
  MirrorStatus status = MirrorStatus::kTooFewReturns;
  double height_m = 0.0;  // base_link above the floor, vertical (median of the beams) [m]
  double spread_m = 0.0;  // max - min of the beams' heights, the two extremes left out from 6 beams on [m]
  int used = 0;           // beams with a return
};

/// ranges: the whole scan (beam i at angle_min + i angle_increment, laser frame); R_level_body:
/// the body's attitude (only its roll and pitch matter: the height is the vertical part);
/// T_base_laser: the laser in base_link. Beams
/// with NaN, +-inf or a range at or below the mirror distance are no return.
MirrorHeight mirrorHeight(const float* ranges, std::size_t count, double angle_min, double angle_increment,
                          const LaserMirror& mirror, const MirrorHeightParams& p,
                          const Eigen::Matrix3d& R_level_body, const Eigen::Isometry3d& T_base_laser);

/// The scan without the mirror's beams (NaN: not a measurement of the scan plane), for the
/// planner and the scan matcher.
void maskMirrorBeams(const LaserMirror& mirror, std::vector<float>& ranges);

}  // namespace laser_odom
}  // namespace uav_indoor_nav
