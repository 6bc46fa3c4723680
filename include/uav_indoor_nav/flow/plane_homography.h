// Plane-induced homography between two views of the floor and the translation it holds
// (paper IV-A, eq. 9-12). All points are normalized camera coordinates (K^-1 applied).
// Convention: a floor point X1 (camera-1 coordinates) is X2 = R X1 + T in camera 2, the
// floor is N^T X1 = d in camera 1 (N: unit normal towards the floor, d > 0: distance), so
// x2 ~ H x1 with H = R + T N^T / d (eq. 9). T is the motion of frame 1 seen in frame 2;
// the camera's own displacement, in camera-1 coordinates, is -R^T T. ROS-free.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <vector>

#include "uav_indoor_nav/flow/flow_config.h"

namespace uav_indoor_nav {
namespace flow {

using Points2d = std::vector<Eigen::Vector2d>;

/// Scales a homography of normalized coordinates so that its middle singular value is 1
/// and its sign makes the points in x1 map with positive depth: the Euclidean H of eq. 9.
Eigen::Matrix3d euclideanHomography(const Eigen::Matrix3d& H, const Points2d& x1);

/// Paper eq. 12: T = d (H - R) N, H Euclidean (see euclideanHomography).
Eigen::Vector3d translationFromHomography(const Eigen::Matrix3d& H, const Eigen::Matrix3d& R,
                                          const Eigen::Vector3d& N, double d);

/// H = R + T N^T / d (eq. 9).
Eigen::Matrix3d planeHomography(const Eigen::Matrix3d& R, const Eigen::Vector3d& T,
                                const Eigen::Vector3d& N, double d);

/// Forward transfer error |pi(H x1) - x2| of one pair.
double transferError(const Eigen::Matrix3d& H, const Eigen::Vector2d& x1, const Eigen::Vector2d& x2);

/// cv::findHomography (RANSAC, threshold in normalized units) with cv::theRNG() reset to
/// `seed`. Returns false if no homography was found; `inliers` gets 0/1 per pair.
bool ransacHomography(const Points2d& x1, const Points2d& x2, double threshold, int iterations,
                      unsigned seed, Eigen::Matrix3d* H, std::vector<unsigned char>* inliers);

/// Robust (Huber, scale `huber`) least squares of the symmetric transfer error (in both
/// images), in normalized units multiplied by `weight` (use the focal length for pixels).
struct RefineOptions {
  double weight{457.0};
  double huber{1.0};
  int max_iterations{10};
};

/// 8-DoF refinement of H (H33 held) over the given pairs.
Eigen::Matrix3d refineHomography(const Eigen::Matrix3d& H0, const Points2d& x1, const Points2d& x2,
                                 const RefineOptions& opt);

/// Constrained estimator: T alone (3 DoF) in H = R + T N^T / d, R, N, d known.
Eigen::Vector3d refineTranslation(const Eigen::Vector3d& T0, const Eigen::Matrix3d& R,
                                  const Eigen::Vector3d& N, double d, const Points2d& x1,
                                  const Points2d& x2, const RefineOptions& opt);

/// Joint estimator: T and a small rotation correction w (R' = exp(w) R), with the prior
/// |w| ~ N(0, rotation_sigma^2) on it (R from the IMU). Returns T; R' in *R_refined.
Eigen::Vector3d refineTranslationRotation(const Eigen::Vector3d& T0, const Eigen::Matrix3d& R,
                                          const Eigen::Vector3d& N, double d, const Points2d& x1,
                                          const Points2d& x2, const RefineOptions& opt,
                                          double rotation_sigma, double pixel_sigma,
                                          Eigen::Matrix3d* R_refined);

/// Result of estimating T from one set of correspondences.
struct MotionEstimate {
  bool ok{false};
  Eigen::Vector3d T{Eigen::Vector3d::Zero()};
  Eigen::Matrix3d R{Eigen::Matrix3d::Identity()};  ///< rotation used (refined by kJoint)
  int inliers{0};
  double residual{0.0};  ///< RMS forward transfer error of the inliers, normalized units
  const char* message{""};
};

/// RANSAC + the chosen method (paper: 8-DoF Ceres + eq. 12; constrained; joint).
/// R, N, d from the IMU and height; x1, x2 normalized. `focal` converts px thresholds.
MotionEstimate estimateMotion(const Points2d& x1, const Points2d& x2, const Eigen::Matrix3d& R,
                              const Eigen::Vector3d& N, double d, double focal,
                              const FlowConfig& cfg, TranslationMethod method);

}  // namespace flow
}  // namespace uav_indoor_nav
