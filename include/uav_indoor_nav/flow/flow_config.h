// Configuration of the optical-flow velocity sensor (paper IV-A). ROS-free.
#pragma once

#include <string>
#include <vector>

#include "uav_indoor_nav/common/camera_intrinsics.h"

namespace uav_indoor_nav {
namespace flow {

/// How the translation T of the plane-induced homography H = R + T N^T / d is found.
enum class TranslationMethod {
  kPaper = 0,        ///< 8-DoF H (RANSAC + Ceres), then T = d (H - R) N (eq. 12)
  kConstrained = 1,  ///< Ceres on T alone (3 DoF) in H = R + T N^T / d, R, N, d known
  kJoint = 2,        ///< Ceres on T and a rotation correction with the IMU's R as a prior
};
const char* methodName(TranslationMethod m);

/// Where the rotation R between the two frames comes from.
enum class RotationSource {
  kAttitude = 0,  ///< the AHRS attitude at both stamps (eq. 11, the paper's)
  kGyro = 1,      ///< the body rates integrated between the two stamps
};
const char* rotationSourceName(RotationSource s);
bool rotationSourceFromName(const std::string& name, RotationSource* s);
bool methodFromName(const std::string& name, TranslationMethod* m);

/// The camera's intrinsics and distortion (common/camera_intrinsics.h). Tracked points are
/// undistorted (cv::undistortPoints), not the image.
using uav_indoor_nav::CameraIntrinsics;

struct FlowConfig {
  /// sigma of the relative rotation of the configured source [rad]
  double rotationSigma() const {
    return rotation_source == RotationSource::kGyro ? gyro_rotation_sigma_rad
                                                    : imu_rotation_sigma_rad;
  }
  // Features (cv::goodFeaturesToTrack) and tracking (cv::calcOpticalFlowPyrLK).
  int max_features{100};        ///< feature budget per frame (bench_flow: 3 ms budget)
  double quality_level{0.01};   ///< goodFeaturesToTrack qualityLevel
  double min_distance_px{12.0}; ///< goodFeaturesToTrack minDistance
  int block_size{5};            ///< goodFeaturesToTrack blockSize
  int detect_level{1};          ///< detect on this pyramid level (0 = full size, 1 = half)
  double topup_fraction{0.7};   ///< re-detect (in empty cells) when tracks < this * max_features
  bool redetect_every_frame{false};  ///< detect from scratch each frame instead of tracking
  int lk_window_px{11};         ///< LK window side
  int lk_levels{2};             ///< LK pyramid levels above the base
  int lk_iterations{20};
  double fb_max_px{0.5};        ///< forward-backward check: max |p - back(forward(p))|
  double border_px{4.0};        ///< drop tracks closer than this to the image border
  // Homography.
  double ransac_px{1.5};        ///< findHomography RANSAC threshold [px]
  int ransac_iterations{500};
  unsigned ransac_seed{12345};  ///< cv::theRNG() is reset to this before each call
  double huber_px{1.0};         ///< robust loss scale of the Ceres refinements [px]
  int ceres_iterations{10};
  TranslationMethod method{TranslationMethod::kJoint};
  RotationSource rotation_source{RotationSource::kGyro};
  /// sigma of the relative rotation between two frames from the AHRS attitude (joint prior):
  /// a consumer AHRS's output steps by its filter corrections and quantisation, about 0.15 deg
  /// between samples 33 ms apart (docs/flow.md); not the simulator's own noise figure.
  double imu_rotation_sigma_rad{0.003};
  /// same for the gyro-integrated rotation: MEMS gyro angle random walk and residual bias over
  /// 33 ms are ~5e-5 rad, dominated by a camera-IMU sync residual of ~0.5 ms at 0.5 rad/s.
  double gyro_rotation_sigma_rad{0.0003};
  double tracking_sigma_px{0.3};          ///< assumed LK point noise (joint prior weight)
  // Validity.
  int min_inliers{25};
  double min_contrast{3.0};     ///< minimum grey-level standard deviation of a usable frame
  /// A frame equal to the previous one, byte for byte, gives no velocity: a real sensor's noise
  /// never repeats, so the camera is frozen (a stalled driver resending its last buffer).
  bool reject_identical_frames{true};
  double min_dt_s{1e-4};        ///< frame intervals outside [min_dt, max_dt] give no velocity
  double max_dt_s{0.25};
  double min_height_m{0.1};     ///< camera heights below this give no velocity
  double max_residual_px{2.0};  ///< inlier RMS residual above this gives no velocity
  // Covariance model: sigma_v^2 = (d sigma_px' / (f dt))^2 / n + (d sigma_rot / dt)^2 + floor^2.
  double pixel_sigma_floor_px{0.1};
  double velocity_sigma_floor_mps{0.01};
};

}  // namespace flow
}  // namespace uav_indoor_nav
