// The one place where the ROS frames (REP-103: ENU world, FLU body) and the paper's
// frames (NED world, FRD body) are converted. Core libraries may work in NED/FRD to
// match the paper's equations; ROS interfaces are ENU/FLU. Header-only, ROS-free.
#pragma once

#include <Eigen/Geometry>
#include <cmath>

namespace uav_indoor_nav {
namespace frames {

/// Rotation taking ENU world coordinates to NED: (x, y, z)_ned = (y, x, -z)_enu.
inline Eigen::Matrix3d enuToNed() {
  Eigen::Matrix3d m;
  m << 0, 1, 0, 1, 0, 0, 0, 0, -1;
  return m;
}
/// Rotation taking FLU body coordinates to FRD: (x, y, z)_frd = (x, -y, -z)_flu.
inline Eigen::Matrix3d fluToFrd() { return Eigen::Vector3d(1, -1, -1).asDiagonal(); }

inline Eigen::Vector3d enuToNed(const Eigen::Vector3d& v) { return {v.y(), v.x(), -v.z()}; }
inline Eigen::Vector3d nedToEnu(const Eigen::Vector3d& v) { return {v.y(), v.x(), -v.z()}; }
inline Eigen::Vector3d fluToFrd(const Eigen::Vector3d& v) { return {v.x(), -v.y(), -v.z()}; }
inline Eigen::Vector3d frdToFlu(const Eigen::Vector3d& v) { return {v.x(), -v.y(), -v.z()}; }

/// Wraps an angle to (-pi, pi].
inline double wrapAngle(double a) {
  a = std::fmod(a + M_PI, 2.0 * M_PI);
  if (a <= 0.0) a += 2.0 * M_PI;
  return a - M_PI;
}

/// Heading: ENU yaw (from +x east, counter-clockwise) <-> NED yaw (from north, clockwise).
inline double yawEnuToNed(double yaw_enu) { return wrapAngle(M_PI_2 - yaw_enu); }
inline double yawNedToEnu(double yaw_ned) { return wrapAngle(M_PI_2 - yaw_ned); }

/// Attitude of FLU body in ENU world  <->  attitude of FRD body in NED world.
inline Eigen::Quaterniond enuFluToNedFrd(const Eigen::Quaterniond& q_enu_flu) {
  return Eigen::Quaterniond(enuToNed() * q_enu_flu.toRotationMatrix() * fluToFrd().transpose());
}
inline Eigen::Quaterniond nedFrdToEnuFlu(const Eigen::Quaterniond& q_ned_frd) {
  return Eigen::Quaterniond(enuToNed().transpose() * q_ned_frd.toRotationMatrix() * fluToFrd());
}

/// 6x6 covariances (ROS order: x, y, z, then rotations about x, y, z) to MAVLink's frames.
/// Pose: position ENU -> NED, attitude errors about FLU axes -> about FRD axes.
inline Eigen::Matrix<double, 6, 6> poseCovarianceEnuFluToNedFrd(const Eigen::Matrix<double, 6, 6>& c) {
  Eigen::Matrix<double, 6, 6> t = Eigen::Matrix<double, 6, 6>::Zero();
  t.topLeftCorner<3, 3>() = enuToNed();
  t.bottomRightCorner<3, 3>() = fluToFrd();
  return t * c * t.transpose();
}
/// Body twist (linear, angular) FLU -> FRD.
inline Eigen::Matrix<double, 6, 6> twistCovarianceFluToFrd(const Eigen::Matrix<double, 6, 6>& c) {
  Eigen::Matrix<double, 6, 6> t = Eigen::Matrix<double, 6, 6>::Zero();
  t.topLeftCorner<3, 3>() = fluToFrd();
  t.bottomRightCorner<3, 3>() = fluToFrd();
  return t * c * t.transpose();
}

/// Z-Y-X Euler angles (roll phi, pitch theta, yaw psi): R = Rz(psi) Ry(theta) Rx(phi).
struct Euler {
  double roll{0.0}, pitch{0.0}, yaw{0.0};
};
inline Eigen::Matrix3d eulerToMatrix(const Euler& e) {
  return (Eigen::AngleAxisd(e.yaw, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(e.pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(e.roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}
/// Yaw (Z-Y-X Euler) of a rotation matrix: the heading of the body x axis in the world.
inline double matrixYaw(const Eigen::Matrix3d& r) { return std::atan2(r(1, 0), r(0, 0)); }
inline Euler matrixToEuler(const Eigen::Matrix3d& r) {
  Euler e;
  e.pitch = std::asin(std::max(-1.0, std::min(1.0, -r(2, 0))));
  e.roll = std::atan2(r(2, 1), r(2, 2));
  e.yaw = matrixYaw(r);
  return e;
}
/// An attitude a message may carry: finite and of norm about 1 (> 0.5; a zero or NaN quaternion,
/// as drivers send when they have no attitude, is not one). Normalise it before use.
inline bool usableQuaternion(const Eigen::Quaterniond& q) { return q.coeffs().allFinite() && q.norm() > 0.5; }
/// Yaw (Z-Y-X Euler) of a rotation given as a quaternion, normalised or not; NaN for a zero one.
inline double quaternionToYaw(const Eigen::Quaterniond& q) {
  if (!(q.norm() > 0.0)) return std::nan("");
  return std::atan2(2.0 * (q.w() * q.z() + q.x() * q.y()), q.w() * q.w() + q.x() * q.x() - q.y() * q.y() - q.z() * q.z());
}
/// FLU/ENU Euler angles <-> FRD/NED Euler angles: roll kept, pitch negated, yaw = pi/2 - yaw.
inline Euler eulerEnuFluToNedFrd(const Euler& e) { return {e.roll, -e.pitch, yawEnuToNed(e.yaw)}; }
inline Euler eulerNedFrdToEnuFlu(const Euler& e) { return {e.roll, -e.pitch, yawNedToEnu(e.yaw)}; }

}  // namespace frames
}  // namespace uav_indoor_nav
