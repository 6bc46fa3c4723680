// A w x h metre room at 0.05 m cells, walls 0.2 m thick inside the border, origin (0, 0): the
// world of the simulator's sensor tests (test_sensors, test_realism, test_mirror_height).
#pragma once

#include <cmath>

#include <opencv2/core.hpp>

#include "uav_indoor_nav/simulator/world.h"

namespace uav_indoor_nav {
namespace simulator {

inline World walledRoom(double w, double h) {
  const auto free = static_cast<unsigned char>(Cell::Free), occ = static_cast<unsigned char>(Cell::Occupied);
  const int cols = static_cast<int>(std::lround(w / 0.05)), rows = static_cast<int>(std::lround(h / 0.05));
  cv::Mat c(rows, cols, CV_8U, cv::Scalar(free));
  c.colRange(0, 4).setTo(occ);
  c.colRange(cols - 4, cols).setTo(occ);
  c.rowRange(0, 4).setTo(occ);
  c.rowRange(rows - 4, rows).setTo(occ);
  return World(c, 0.05, 0.0, 0.0);
}

}  // namespace simulator
}  // namespace uav_indoor_nav
