// Pinhole intrinsics of the downward camera and its lens distortion, as camera_info carries
// them: one type for the simulator (the camera file it renders with) and the flow (what it is
// told). ROS-free.
#pragma once

#include <string>
#include <vector>

namespace uav_indoor_nav {

/// fx, fy, cx, cy [px] on a width x height image; D: the plumb_bob (OpenCV) coefficients
/// k1 k2 p1 p2 [k3 ...] of camera_info's D, empty or all zero for a rectified image.
struct CameraIntrinsics {
  int width = 640, height = 480;
  double fx = 457.0, fy = 457.0, cx = 319.5, cy = 239.5;
  std::vector<double> D;
  std::string camera_name = "camera_down";
  bool distorted() const {
    for (double d : D)
      if (d != 0.0) return true;
    return false;
  }
};

}  // namespace uav_indoor_nav
