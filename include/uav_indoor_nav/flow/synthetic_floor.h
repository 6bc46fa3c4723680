// Synthetic downward-camera frames for tests and benchmarks: a textured floor (z = 0 in
// ENU) rendered through a pinhole camera with cv::warpPerspective, which is exactly the
// plane-induced homography, and a flight with known velocity and attitude swings. ROS-free.
#pragma once

#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <string>

#include "uav_indoor_nav/flow/flow_config.h"
#include "uav_indoor_nav/flow/flow_velocity.h"

namespace uav_indoor_nav {
namespace flow {
namespace synthetic {

/// Procedural floor textures: "speckle" (multi-scale noise), "gravel" (random stones),
/// "low_contrast" (speckle at about 1/8 of the contrast). Square, `size` texels.
cv::Mat makeTexture(const std::string& kind, int size, unsigned seed);

/// A floor texture laid centred on the world origin, `metres_per_texel` per texel.
struct Floor {
  cv::Mat texture;
  double metres_per_texel{0.002};
};

/// Renders the camera (camera_optical pose in the world: R_wc, position p_wc) into a
/// CV_8UC1 image with additive Gaussian pixel noise of `noise_sigma` grey levels. With lens
/// distortion in K.D, each pixel shows the floor along its undistorted ray (cv::remap).
cv::Mat render(const Floor& floor, const CameraIntrinsics& K, const Eigen::Matrix3d& R_wc,
               const Eigen::Vector3d& p_wc, double noise_sigma, cv::RNG& rng);

/// Undistorted normalized coordinates of every pixel (CV_32FC2), cached per intrinsics.
const cv::Mat& undistortedGrid(const CameraIntrinsics& K);

/// Ground truth of base_link at time t: a Lissajous path (speed up to about 1 m/s at
/// speed_scale 1), roll/pitch swings of +-max_tilt, a slow yaw, height about `height`.
struct Truth {
  Eigen::Vector3d p_wb, v_world;
  Eigen::Quaterniond q_wb;
  double roll, pitch, yaw;
  Eigen::Vector3d velocityBody() const { return q_wb.inverse() * v_world; }
};
Truth flight(double t, double height = 1.5, double max_tilt_rad = 10.0 * M_PI / 180.0,
             double speed_scale = 1.0);

/// Camera pose of a body pose.
void cameraPose(const Truth& tr, const CameraMounting& m, Eigen::Matrix3d* R_wc,
                Eigen::Vector3d* p_wc);

}  // namespace synthetic
}  // namespace flow
}  // namespace uav_indoor_nav
