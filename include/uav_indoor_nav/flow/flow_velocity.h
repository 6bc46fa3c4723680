// The optical-flow velocity sensor (paper IV-A): features tracked between consecutive
// downward images, the floor homography, and with the IMU attitude at both image stamps
// (eq. 10-11) and the height, the translation T (eq. 12 or the constrained estimators),
// turned into the body (FLU) velocity at the middle of the frame interval. ROS-free.
#pragma once

#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <string>

#include "uav_indoor_nav/flow/feature_tracker.h"
#include "uav_indoor_nav/flow/flow_config.h"
#include "uav_indoor_nav/flow/plane_homography.h"

namespace uav_indoor_nav {
namespace flow {

/// Pose of camera_optical in base_link (the TF base_link -> camera_optical).
struct CameraMounting {
  Eigen::Matrix3d R_bc{Eigen::Matrix3d::Identity()};
  Eigen::Vector3d t_bc{Eigen::Vector3d::Zero()};
  /// Looking straight down, image top towards the nose: x_c = -y_b, y_c = -x_b, z_c = -z_b.
  static CameraMounting lookingDown();
};

/// What is known about one image besides its pixels.
struct FrameInfo {
  double stamp{0.0};
  bool has_attitude{false};
  Eigen::Quaterniond q_wb{Eigen::Quaterniond::Identity()};  ///< base_link in odom (ENU/FLU)
  bool has_height{false};
  double height_m{0.0};  ///< base_link height above the floor
  /// Body rotation since the previous frame's stamp from the gyro (RotationSource::kGyro):
  /// q_wb(this) = q_wb(previous) q_from_previous.
  bool has_gyro_rotation{false};
  Eigen::Quaterniond q_from_previous{Eigen::Quaterniond::Identity()};
};

struct FlowResult {
  bool valid{false};               ///< a velocity was measured
  double stamp{0.0};               ///< middle of the frame interval (valid only)
  Eigen::Vector3d velocity_body{Eigen::Vector3d::Zero()};  ///< base_link velocity, FLU [m/s]
  Eigen::Matrix3d velocity_cov{Eigen::Matrix3d::Identity()};
  Eigen::Vector3d angular_velocity_body{Eigen::Vector3d::Zero()};  ///< from the rotation used
  Eigen::Vector3d T{Eigen::Vector3d::Zero()};  ///< eq. 12 translation (camera frames)
  // What T was solved with (valid only; for the time-offset estimate, time_offset.h):
  double t1{0.0}, t2{0.0};                        ///< the interval's stamps
  Eigen::Matrix3d R_used{Eigen::Matrix3d::Identity()};  ///< rotation (IMU's, or joint-corrected)
  Eigen::Vector3d N{Eigen::Vector3d::UnitZ()};    ///< floor normal in camera 1 (eq. 10)
  double d{0.0};                                  ///< camera height [m]
  double height1_m{0.0};                          ///< base_link height at t1
  int features{0};
  int inliers{0};
  double quality{0.0};
  double residual_px{0.0};
  std::string message;  ///< empty when valid
};

/// Rotation R (frame 1 -> 2, eq. 11), normal N in camera 1 (eq. 10) and distance d.
struct FrameGeometry {
  Eigen::Matrix3d R;
  Eigen::Vector3d N;
  double d;
};
FrameGeometry frameGeometry(const Eigen::Quaterniond& q_wb1, const Eigen::Quaterniond& q_wb2,
                            double height1_m, const CameraMounting& mount);

/// Body velocity from T: camera velocity -R^T T / dt (camera 1), rotated to the world,
/// less the lever-arm term w x r, in base_link at the middle attitude.
Eigen::Vector3d bodyVelocity(const Eigen::Vector3d& T, const Eigen::Matrix3d& R, double dt,
                             const Eigen::Quaterniond& q_wb1, const Eigen::Quaterniond& q_wb2,
                             const CameraMounting& mount, Eigen::Vector3d* omega_body = nullptr);

/// Pixels to undistorted normalized coordinates (x/z, y/z): cv::undistortPoints with K.D when
/// the lens is distorted, else (u - cx) / fx, (v - cy) / fy.
void normalizePoints(const std::vector<cv::Point2f>& px, const CameraIntrinsics& K, Points2d* xn);
/// The inverse: normalized coordinates to (distorted) pixels (cv::projectPoints with K.D).
void projectNormalized(const Points2d& xn, const CameraIntrinsics& K, std::vector<cv::Point2f>* px);

/// Mean grey level and standard deviation of a CV_8UC1 image (every 2nd row and column).
void imageContrast(const cv::Mat& gray, double* mean, double* stddev);

/// Not thread-safe: one instance per camera, called in stamp order.
class FlowVelocity {
 public:
  FlowVelocity(const FlowConfig& cfg, const CameraIntrinsics& K, const CameraMounting& mount);
  void setConfig(const FlowConfig& cfg);
  void setIntrinsics(const CameraIntrinsics& K) { K_ = K; }
  void setMounting(const CameraMounting& m) { mount_ = m; }
  const FlowConfig& config() const { return cfg_; }
  /// One image (CV_8UC1). Always returns a result; valid only with a velocity.
  FlowResult process(const cv::Mat& gray, const FrameInfo& info);
  void reset();
  /// Stamp of the frame the next one will be paired with, if any.
  bool previousStamp(double* t) const {
    if (have_prev_) *t = prev_.stamp;
    return have_prev_;
  }

 private:
  FlowConfig cfg_;
  CameraIntrinsics K_;
  CameraMounting mount_;
  FeatureTracker tracker_;
  bool have_prev_{false};
  FrameInfo prev_;
  cv::Mat prev_gray_;  // the last frame processed, for the identical-frame test
  bool have_last_T_{false};  // translation of the last valid interval, for the LK prediction
  Eigen::Vector3d last_T_{Eigen::Vector3d::Zero()};
  double last_dt_{0.0};
};

}  // namespace flow
}  // namespace uav_indoor_nav
