#include <gtest/gtest.h>

#include <random>

#include "uav_indoor_nav/common/frames.h"

using namespace uav_indoor_nav::frames;

TEST(Frames, VectorsRoundTrip) {
  const Eigen::Vector3d east_north_up(1.0, 2.0, 3.0);
  const Eigen::Vector3d ned = enuToNed(east_north_up);
  EXPECT_DOUBLE_EQ(ned.x(), 2.0);  // north
  EXPECT_DOUBLE_EQ(ned.y(), 1.0);  // east
  EXPECT_DOUBLE_EQ(ned.z(), -3.0); // down
  EXPECT_TRUE(nedToEnu(ned).isApprox(east_north_up));
  EXPECT_TRUE((enuToNed() * east_north_up).isApprox(ned));
  const Eigen::Vector3d flu(1.0, 2.0, 3.0);
  EXPECT_TRUE(fluToFrd(flu).isApprox(Eigen::Vector3d(1.0, -2.0, -3.0)));
  EXPECT_TRUE(frdToFlu(fluToFrd(flu)).isApprox(flu));
}

TEST(Frames, YawConventions) {
  EXPECT_NEAR(yawEnuToNed(0.0), M_PI_2, 1e-12);       // facing east
  EXPECT_NEAR(yawEnuToNed(M_PI_2), 0.0, 1e-12);       // facing north
  EXPECT_NEAR(yawNedToEnu(yawEnuToNed(2.5)), 2.5, 1e-12);
  EXPECT_NEAR(wrapAngle(3 * M_PI), M_PI, 1e-12);
  EXPECT_NEAR(wrapAngle(-M_PI), M_PI, 1e-12);
  EXPECT_NEAR(wrapAngle(0.3 - 4 * M_PI), 0.3, 1e-12);
}

TEST(Frames, AttitudeMatchesEulerRule) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> ang(-1.2, 1.2), yaw(-M_PI, M_PI);
  for (int i = 0; i < 200; ++i) {
    const Euler e_enu{ang(rng), ang(rng), yaw(rng)};
    const Eigen::Quaterniond q_enu(eulerToMatrix(e_enu));
    const Eigen::Quaterniond q_ned = enuFluToNedFrd(q_enu);
    const Euler e_ned = matrixToEuler(q_ned.toRotationMatrix());
    const Euler expect = eulerEnuFluToNedFrd(e_enu);
    EXPECT_NEAR(e_ned.roll, expect.roll, 1e-9);
    EXPECT_NEAR(e_ned.pitch, expect.pitch, 1e-9);
    EXPECT_NEAR(wrapAngle(e_ned.yaw - expect.yaw), 0.0, 1e-9);
    EXPECT_TRUE(nedFrdToEnuFlu(q_ned).toRotationMatrix().isApprox(q_enu.toRotationMatrix(), 1e-12));
    // A body vector maps to the same physical world vector in both conventions.
    const Eigen::Vector3d v_flu(0.3, -0.7, 1.1);
    const Eigen::Vector3d w_enu = q_enu * v_flu;
    const Eigen::Vector3d w_ned = q_ned * fluToFrd(v_flu);
    EXPECT_TRUE(enuToNed(w_enu).isApprox(w_ned, 1e-12));
  }
}

TEST(Frames, PositivePitchNedIsNoseUp) {
  // FLU pitch +0.2 about +y(left) is nose DOWN; in FRD that is pitch -0.2 (nose down).
  const Euler e_enu{0.0, 0.2, 0.0};
  const Eigen::Vector3d nose_enu = eulerToMatrix(e_enu) * Eigen::Vector3d::UnitX();
  EXPECT_LT(nose_enu.z(), 0.0);
  EXPECT_NEAR(eulerEnuFluToNedFrd(e_enu).pitch, -0.2, 1e-12);
}

TEST(Frames, QuaternionToYawMatchesEulerAndIgnoresScale) {
  for (double yaw : {-3.0, -1.2, 0.0, 0.4, 2.9}) {
    const Euler e{0.1, -0.2, yaw};
    const Eigen::Quaterniond q(eulerToMatrix(e));
    EXPECT_NEAR(wrapAngle(quaternionToYaw(q) - yaw), 0.0, 1e-12);
    const Eigen::Quaterniond scaled(2.5 * q.w(), 2.5 * q.x(), 2.5 * q.y(), 2.5 * q.z());
    EXPECT_NEAR(wrapAngle(quaternionToYaw(scaled) - yaw), 0.0, 1e-12);
  }
  EXPECT_TRUE(std::isnan(quaternionToYaw(Eigen::Quaterniond(0, 0, 0, 0))));
}

// MAVLink (PX4/ArduPilot) attitude: FRD body in NED world. Facing east (+90 deg NED yaw) is
// REP-103 yaw 0; a nose-up pitch stays nose-up; a right roll is a positive roll about FLU x.
TEST(Frames, MavlinkAttitudeToRep103) {
  const Eigen::Quaterniond east_ned(Eigen::AngleAxisd(M_PI_2, Eigen::Vector3d::UnitZ()));
  const Euler e = matrixToEuler(nedFrdToEnuFlu(east_ned).toRotationMatrix());
  EXPECT_NEAR(e.yaw, 0.0, 1e-12);
  EXPECT_NEAR(e.roll, 0.0, 1e-12);
  EXPECT_NEAR(e.pitch, 0.0, 1e-12);
  // Facing north (NED yaw 0) is REP-103 yaw +90 deg; facing west (NED -90) is 180.
  EXPECT_NEAR(matrixToEuler(nedFrdToEnuFlu(Eigen::Quaterniond::Identity()).toRotationMatrix()).yaw, M_PI_2, 1e-12);
  const Eigen::Quaterniond west_ned(Eigen::AngleAxisd(-M_PI_2, Eigen::Vector3d::UnitZ()));
  EXPECT_NEAR(std::abs(matrixToEuler(nedFrdToEnuFlu(west_ned).toRotationMatrix()).yaw), M_PI, 1e-12);
  // Roll right 0.2 and pitch up 0.1 in NED/FRD (Z-Y-X) -> roll 0.2, pitch -0.1 about FLU axes.
  const Euler ned{0.2, 0.1, 0.7};
  const Euler enu = matrixToEuler(nedFrdToEnuFlu(Eigen::Quaterniond(eulerToMatrix(ned))).toRotationMatrix());
  EXPECT_NEAR(enu.roll, 0.2, 1e-12);
  EXPECT_NEAR(enu.pitch, -0.1, 1e-12);
  EXPECT_NEAR(enu.yaw, yawNedToEnu(0.7), 1e-12);
  // Body rates: a clockwise (seen from above) yaw rate is +z FRD and -z FLU.
  EXPECT_TRUE(frdToFlu(Eigen::Vector3d(0.1, 0.2, 0.3)).isApprox(Eigen::Vector3d(0.1, -0.2, -0.3)));
}

TEST(Frames, CovariancesToMavlink) {
  Eigen::Matrix<double, 6, 6> c = Eigen::Matrix<double, 6, 6>::Zero();
  c.diagonal() << 1, 2, 3, 4, 5, 6;
  c(0, 1) = c(1, 0) = 0.5;  // east-north correlation stays a north-east one
  c(3, 5) = c(5, 3) = 0.25;  // roll-yaw correlation changes sign (yaw axis flips)
  const Eigen::Matrix<double, 6, 6> n = poseCovarianceEnuFluToNedFrd(c);
  EXPECT_DOUBLE_EQ(n(0, 0), 2.0);  // north variance = ENU y variance
  EXPECT_DOUBLE_EQ(n(1, 1), 1.0);
  EXPECT_DOUBLE_EQ(n(2, 2), 3.0);
  EXPECT_DOUBLE_EQ(n(0, 1), 0.5);
  EXPECT_DOUBLE_EQ(n(3, 5), -0.25);
  EXPECT_DOUBLE_EQ(n(5, 5), 6.0);
  EXPECT_TRUE(n.isApprox(n.transpose()));
  Eigen::Matrix<double, 6, 6> t = c;
  t(0, 2) = t(2, 0) = 0.1;  // forward-up -> forward-down: sign flips
  const Eigen::Matrix<double, 6, 6> f = twistCovarianceFluToFrd(t);
  EXPECT_DOUBLE_EQ(f(0, 2), -0.1);
  EXPECT_DOUBLE_EQ(f(1, 1), 2.0);
  EXPECT_DOUBLE_EQ(f(3, 5), -0.25);
}

TEST(Frames, MatrixYawAndQuaternionYawAgree) {
  const Euler e{0.2, -0.3, 2.5};
  const Eigen::Matrix3d r = eulerToMatrix(e);
  EXPECT_NEAR(matrixYaw(r), 2.5, 1e-12);
  EXPECT_NEAR(quaternionToYaw(Eigen::Quaterniond(r)), 2.5, 1e-12);
  const Eigen::Quaterniond scaled(Eigen::Vector4d(3.0 * Eigen::Quaterniond(r).coeffs()));
  EXPECT_NEAR(quaternionToYaw(scaled), 2.5, 1e-12);  // not normalised: the same yaw
}

TEST(Frames, UsableQuaternionRefusesZeroAndNaN) {
  EXPECT_TRUE(usableQuaternion(Eigen::Quaterniond::Identity()));
  EXPECT_TRUE(usableQuaternion(Eigen::Quaterniond(0.9, 0.0, 0.0, 0.0)));  // a driver's rounding: normalise it
  EXPECT_FALSE(usableQuaternion(Eigen::Quaterniond(0.0, 0.0, 0.0, 0.0)));  // "no attitude"
  EXPECT_FALSE(usableQuaternion(Eigen::Quaterniond(std::nan(""), 0.0, 0.0, 1.0)));
  EXPECT_FALSE(usableQuaternion(Eigen::Quaterniond(1e-3, 0.0, 0.0, 0.0)));
}
