// The paper's KF (eq. 14) matrices, one hand-computed predict + update, gating, the bias
// variant, and the barometer height (eq. 13).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "uav_indoor_nav/estimator/baro_height.h"
#include "uav_indoor_nav/estimator/kalman_filter.h"

using namespace uav_indoor_nav::estimator;

TEST(PaperMatrices, AsPrintedFor50Hz) {
  // A = [I, 0.02 I; 0, I], B = [0.0002 I; 0.02 I], C picks z, u, v (paper eq. 14).
  const auto A = paperA(0.02);
  const auto B = paperB(0.02);
  const auto C = paperC();
  for (int r = 0; r < 6; ++r)
    for (int c = 0; c < 6; ++c) {
      double want = r == c ? 1.0 : 0.0;
      if (r < 3 && c == r + 3) want = 0.02;
      EXPECT_DOUBLE_EQ(A(r, c), want) << r << "," << c;
    }
  for (int r = 0; r < 6; ++r)
    for (int c = 0; c < 3; ++c) {
      double want = 0.0;
      if (r == c) want = 0.0002;
      if (r == c + 3) want = 0.02;
      EXPECT_DOUBLE_EQ(B(r, c), want) << r << "," << c;
    }
  Eigen::Matrix<double, 3, 6> Cw = Eigen::Matrix<double, 3, 6>::Zero();
  Cw(0, 2) = Cw(1, 3) = Cw(2, 4) = 1.0;
  EXPECT_EQ(C, Cw);
}

TEST(PaperKalmanFilter, PredictIsAxPlusBuAndAPAt) {
  PaperKalmanFilter f;
  PaperKalmanFilter::State x;
  x << 1.0, -2.0, -1.5, 0.3, -0.2, 0.05;
  PaperKalmanFilter::Covariance P = PaperKalmanFilter::Covariance::Identity() * 0.04;
  P(0, 3) = P(3, 0) = 0.01;
  f.reset(x, P);
  f.setProcessNoise({1e-3, 1e-2, 0.0});
  const Eigen::Vector3d a(0.5, -0.25, 0.1);
  for (double dt : {0.02, 0.013, 0.031}) {
    PaperKalmanFilter g = f;
    ASSERT_TRUE(g.predict(dt, a, Eigen::Matrix3d::Identity()));
    const auto A = paperA(dt);
    const PaperKalmanFilter::State xw = A * x + paperB(dt) * a;
    PaperKalmanFilter::Covariance Pw = A * P * A.transpose();
    for (int i = 0; i < 3; ++i) {
      Pw(i, i) += 1e-3 * dt;
      Pw(i + 3, i + 3) += 1e-2 * dt;
    }
    EXPECT_LT((g.state() - xw).norm(), 1e-12);
    EXPECT_LT((g.covariance() - Pw).norm(), 1e-12);
  }
}

TEST(PaperKalmanFilter, OnePredictAndUpdateByHand) {
  // x0 = (0, 0, -1, 0.1, 0, 0), P0 = diag(0.01 I, 0.04 I), a = (0.5, 0, 0), dt = 0.02,
  // q = (1e-3 m^2/s, 1e-2 (m/s)^2/s); then (u, v) = (0.2, 0) with R = 0.01 I.
  PaperKalmanFilter f;
  PaperKalmanFilter::State x = PaperKalmanFilter::State::Zero();
  x(2) = -1.0;
  x(3) = 0.1;
  PaperKalmanFilter::Covariance P = PaperKalmanFilter::Covariance::Zero();
  P.diagonal() << 0.01, 0.01, 0.01, 0.04, 0.04, 0.04;
  f.reset(x, P);
  f.setProcessNoise({1e-3, 1e-2, 0.0});
  ASSERT_TRUE(f.predict(0.02, Eigen::Vector3d(0.5, 0, 0), Eigen::Matrix3d::Identity()));
  // x = 0 + 0.02 * 0.1 + 0.0002 * 0.5 = 0.0021;  u = 0.1 + 0.02 * 0.5 = 0.11
  EXPECT_NEAR(f.state()(0), 0.0021, 1e-15);
  EXPECT_NEAR(f.state()(3), 0.11, 1e-15);
  // Pxx = 0.01 + 0.02^2 * 0.04 + 1e-3 * 0.02 = 0.010036; Pxu = 0.02 * 0.04 = 0.0008;
  // Puu = 0.04 + 1e-2 * 0.02 = 0.0402
  EXPECT_NEAR(f.covariance()(0, 0), 0.010036, 1e-15);
  EXPECT_NEAR(f.covariance()(0, 3), 0.0008, 1e-15);
  EXPECT_NEAR(f.covariance()(3, 3), 0.0402, 1e-15);
  EXPECT_EQ(f.updateVelocity(Eigen::Vector2d(0.2, 0.0), Eigen::Matrix2d::Identity() * 0.01, 13.82),
            UpdateStatus::kAccepted);
  // S = 0.0402 + 0.01 = 0.0502; innovation 0.09; Ku = 0.0402 / 0.0502, Kx = 0.0008 / 0.0502
  EXPECT_NEAR(f.state()(3), 0.11 + 0.09 * 0.0402 / 0.0502, 1e-12);  // 0.182072
  EXPECT_NEAR(f.state()(0), 0.0021 + 0.09 * 0.0008 / 0.0502, 1e-12);
  EXPECT_NEAR(f.state()(3), 0.18207171314741, 1e-10);
  // Puu = 0.0402 - 0.0402^2 / 0.0502 = 0.0402 * 0.01 / 0.0502
  EXPECT_NEAR(f.covariance()(3, 3), 0.0402 * 0.01 / 0.0502, 1e-12);
  EXPECT_NEAR(f.covariance()(0, 0), 0.010036 - 0.0008 * 0.0008 / 0.0502, 1e-12);
  // The v channel: innovation 0 leaves v at 0, its variance shrinks the same way.
  EXPECT_NEAR(f.state()(4), 0.0, 1e-15);
  // Mahalanobis^2 = 0.09^2 / 0.0502 + 0
  EXPECT_NEAR(f.lastMahalanobis2(), 0.0081 / 0.0502, 1e-12);
  // Height: z = -1.2 with R = 0.01 against Pzz = 0.010036: K = 0.010036 / 0.020036.
  const double z_before = f.state()(2);
  EXPECT_NEAR(z_before, -1.0, 1e-15);
  EXPECT_EQ(f.updateHeight(-1.2, 0.01, 10.83), UpdateStatus::kAccepted);
  EXPECT_NEAR(f.state()(2), -1.0 - 0.2 * 0.010036 / 0.020036, 1e-12);
}

TEST(PaperKalmanFilter, MahalanobisGateRejectsOutliers) {
  PaperKalmanFilter f;
  PaperKalmanFilter::Covariance P = PaperKalmanFilter::Covariance::Identity() * 1e-4;  // sigma 1 cm/s
  f.reset(PaperKalmanFilter::State::Zero(), P);
  const Eigen::Matrix2d R = Eigen::Matrix2d::Identity() * 1e-4;
  // S = 2e-4 per axis: 0.05 m/s is 0.05^2 / 2e-4 = 12.5 < 13.82 (accepted); 0.06 -> 18 (gated).
  PaperKalmanFilter a = f, b = f;
  EXPECT_EQ(a.updateVelocity(Eigen::Vector2d(0.05, 0.0), R, 13.82), UpdateStatus::kAccepted);
  EXPECT_NEAR(a.lastMahalanobis2(), 12.5, 1e-9);
  EXPECT_GT(a.state()(3), 0.02);
  EXPECT_EQ(b.updateVelocity(Eigen::Vector2d(0.06, 0.0), R, 13.82), UpdateStatus::kRejectedGate);
  EXPECT_NEAR(b.lastMahalanobis2(), 18.0, 1e-9);
  EXPECT_EQ(b.state(), f.state());
  EXPECT_EQ(b.covariance(), f.covariance());
  // Gate off: fused. Forced: the covariance is widened first, so the state moves most of the way.
  PaperKalmanFilter c = f, d = f;
  EXPECT_EQ(c.updateVelocity(Eigen::Vector2d(0.06, 0.0), R, 0.0), UpdateStatus::kAccepted);
  EXPECT_NEAR(c.state()(3), 0.03, 1e-12);
  EXPECT_EQ(d.updateVelocity(Eigen::Vector2d(0.5, 0.0), R, 13.82, true), UpdateStatus::kForced);
  EXPECT_GT(d.state()(3), 0.45);
  EXPECT_GT(d.covariance()(3, 3), 1.5 * c.covariance()(3, 3));  // less sure than a normal update
  // Height gate, 1 dof.
  PaperKalmanFilter e = f;
  EXPECT_EQ(e.updateHeight(0.1, 1e-4, 10.83), UpdateStatus::kRejectedGate);  // 0.01 / 2e-4 = 50
  EXPECT_EQ(e.updateHeight(0.04, 1e-4, 10.83), UpdateStatus::kAccepted);    // 8
}

TEST(PaperKalmanFilter, RejectsBadInput) {
  PaperKalmanFilter f;
  const auto x0 = f.state();
  const auto P0 = f.covariance();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  EXPECT_FALSE(f.predict(0.0, Eigen::Vector3d::Zero(), I));
  EXPECT_FALSE(f.predict(-0.02, Eigen::Vector3d::Zero(), I));
  EXPECT_FALSE(f.predict(nan, Eigen::Vector3d::Zero(), I));
  EXPECT_FALSE(f.predict(inf, Eigen::Vector3d::Zero(), I));
  EXPECT_FALSE(f.predict(0.02, Eigen::Vector3d(nan, 0, 0), I));
  EXPECT_FALSE(f.predict(0.02, Eigen::Vector3d(0, inf, 0), I));
  EXPECT_EQ(f.updateHeight(nan, 0.01, 10.83), UpdateStatus::kRejectedInvalid);
  EXPECT_EQ(f.updateHeight(1.0, 0.0, 10.83), UpdateStatus::kRejectedInvalid);
  EXPECT_EQ(f.updateHeight(1.0, -1.0, 10.83), UpdateStatus::kRejectedInvalid);
  EXPECT_EQ(f.updateVelocity(Eigen::Vector2d(inf, 0), Eigen::Matrix2d::Identity(), 13.82),
            UpdateStatus::kRejectedInvalid);
  EXPECT_EQ(f.updateVelocity(Eigen::Vector2d(0, 0), Eigen::Matrix2d::Identity() * nan, 13.82),
            UpdateStatus::kRejectedInvalid);
  EXPECT_EQ(f.state(), x0);
  EXPECT_EQ(f.covariance(), P0);
}

TEST(BiasKalmanFilter, BodyFrameBiasIsObservedAtRest) {
  // Vehicle at rest, yawed 40 deg and tilted 3 deg; the accelerometer reads a bias b (FRD), so
  // the NED input is R b. Zero-velocity flow and a constant height make b observable.
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitX()))
                                .toRotationMatrix();
  const Eigen::Vector3d b(0.04, -0.05, 0.03);
  BiasKalmanFilter f;
  BiasKalmanFilter::Covariance P = BiasKalmanFilter::Covariance::Identity() * 0.01;
  P.bottomRightCorner<3, 3>() = Eigen::Matrix3d::Identity() * 0.0025;
  f.reset(BiasKalmanFilter::State::Zero(), P);
  f.setProcessNoise({1e-5, 1e-4, 1e-7});
  PaperKalmanFilter g;
  g.reset(PaperKalmanFilter::State::Zero(), PaperKalmanFilter::Covariance::Identity() * 0.01);
  g.setProcessNoise({1e-5, 1e-4, 0.0});
  for (int k = 0; k < 1500; ++k) {  // 30 s at 50 Hz
    f.predict(0.02, R * b, R);
    g.predict(0.02, R * b, R);
    f.updateHeight(0.0, 0.0064, 0.0);
    g.updateHeight(0.0, 0.0064, 0.0);
    f.updateVelocity(Eigen::Vector2d::Zero(), Eigen::Matrix2d::Identity() * 9e-4, 0.0);
    g.updateVelocity(Eigen::Vector2d::Zero(), Eigen::Matrix2d::Identity() * 9e-4, 0.0);
  }
  EXPECT_LT((f.bias() - b).norm(), 0.003);
  EXPECT_LT(f.velocity().norm(), 1e-3);
  // The paper's filter has nothing to absorb the bias: it carries a steady velocity error.
  EXPECT_GT(g.velocity().head<2>().norm(), 3.0 * f.velocity().head<2>().norm());
}

TEST(BiasKalmanFilter, GaussMarkovBaroOffsetDecaysToItsStationaryVariance) {
  // o decays as exp(-t / tau); with nothing observed its variance goes to q tau / 2.
  BiasKalmanFilter f;
  BiasKalmanFilter::State x = BiasKalmanFilter::State::Zero();
  x(9) = 0.4;
  f.reset(x, BiasKalmanFilter::Covariance::Identity() * 0.01);
  ProcessNoise q{1e-5, 1e-4, 1e-7, 0.004};
  q.baro_offset_tau_s = 8.0;
  f.setProcessNoise(q);
  for (int k = 0; k < 400; ++k) f.predict(0.02, Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity());  // 8 s
  EXPECT_NEAR(f.baroOffset(), 0.4 * std::exp(-1.0), 1e-9);
  for (int k = 0; k < 5000; ++k) f.predict(0.02, Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity());
  EXPECT_NEAR(f.covariance()(9, 9), 0.004 * 8.0 / 2.0, 0.0004);
  // tau 0: the random walk, its variance grows without bound (100 s more: +0.4 m^2).
  q.baro_offset_tau_s = 0.0;
  f.setProcessNoise(q);
  const double v = f.covariance()(9, 9);
  for (int k = 0; k < 5000; ++k) f.predict(0.02, Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity());
  EXPECT_NEAR(f.covariance()(9, 9) - v, 0.4, 1e-6);
}

TEST(BiasKalmanFilter, ClimbRateUpdatesTheVerticalVelocityAndIsGated) {
  BiasKalmanFilter f;
  f.reset(BiasKalmanFilter::State::Zero(), BiasKalmanFilter::Covariance::Identity() * 0.01);
  // By hand: P_ww = 0.01, var 0.01: K = 0.5, w = 0.5 * 0.1.
  EXPECT_EQ(f.updateClimb(0.1, 0.0, 0.01, 10.83), UpdateStatus::kAccepted);
  EXPECT_NEAR(f.velocity().z(), 0.05, 1e-12);
  EXPECT_NEAR(f.covariance()(5, 5), 0.005, 1e-12);
  EXPECT_NEAR(f.velocity().x(), 0.0, 1e-12);
  EXPECT_EQ(f.updateClimb(5.0, 0.0, 0.01, 10.83), UpdateStatus::kRejectedGate);
  EXPECT_NEAR(f.velocity().z(), 0.05, 1e-12);
  EXPECT_EQ(f.updateClimb(0.0, 0.0, 0.0, 10.83), UpdateStatus::kRejectedInvalid);
  EXPECT_EQ(f.updateClimb(std::nan(""), 0.0, 0.01, 10.83), UpdateStatus::kRejectedInvalid);
  EXPECT_EQ(f.updateClimb(0.0, std::nan(""), 0.01, 10.83), UpdateStatus::kRejectedInvalid);
}

TEST(BiasKalmanFilter, ClimbRateScaledByTheUsedHeightObservesTheHeight) {
  // Climbing at 0.5 m/s (NED w = -0.5) from 1 m; the state believes 1.3 m. The flow scales the
  // expansion rate by the state's height, so it reads 0.5 * 1.3 / 1.0 too fast; with the
  // accelerometer (no acceleration) the state's height is pulled to the truth.
  BiasKalmanFilter f;
  BiasKalmanFilter::State x = BiasKalmanFilter::State::Zero();
  x(2) = -1.3;
  x(5) = -0.5;
  BiasKalmanFilter::Covariance P = BiasKalmanFilter::Covariance::Zero();
  P(2, 2) = 0.09;
  P(5, 5) = 1e-4;
  f.reset(x, P);
  f.setProcessNoise({1e-6, 1e-6, 0.0});
  double z_true = -1.0;
  for (int k = 0; k < 60; ++k) {  // 2 s at 30 Hz
    const double dt = 1.0 / 30.0;
    f.predict(dt, Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity());
    z_true += -0.5 * dt;
    const double h_used = -f.position().z();
    EXPECT_NE(f.updateClimb(-0.5 * h_used / -z_true, h_used, 1e-4, 0.0), UpdateStatus::kRejectedInvalid);
  }
  EXPECT_NEAR(f.position().z(), z_true, 0.03);
  EXPECT_NEAR(f.velocity().z(), -0.5, 0.02);
}

TEST(BaroHeight, Eq13AgainstHandComputedPressures) {
  // z = -44307 [1 - (P/P0)^0.1902], values from a calculator.
  const double P0 = 101325.0;
  EXPECT_DOUBLE_EQ(baroHeightNed(P0, P0), 0.0);
  EXPECT_NEAR(baroHeightNed(101324.0, P0), -0.0831702450, 1e-9);  // 1 Pa ~ 8.3 cm up
  EXPECT_NEAR(baroHeightNed(100311.75, P0), -84.615203999, 1e-6);  // P = 0.99 P0
  EXPECT_NEAR(baroHeightNed(100000.0, P0), -110.78826423, 1e-6);
  EXPECT_NEAR(baroHeightNed(102000.0, P0), 55.988869197, 1e-6);   // below the reference
  for (double z : {-1.5, -30.0, 0.7})
    EXPECT_NEAR(baroHeightNed(pressureAtHeightNed(z, P0), P0), z, 1e-9);
}

TEST(BaroReference, MeanOfFirstSamplesThenFixed) {
  BaroReference ref(4);
  EXPECT_FALSE(ref.valid());
  ref.addSample(100.0);
  EXPECT_TRUE(ref.valid());
  EXPECT_FALSE(ref.calibrated());
  EXPECT_DOUBLE_EQ(ref.p0(), 100.0);
  ref.addSample(102.0);
  ref.addSample(101.0);
  ref.addSample(105.0);
  EXPECT_TRUE(ref.calibrated());
  EXPECT_DOUBLE_EQ(ref.p0(), 102.0);
  ref.addSample(200.0);  // after calibration: ignored
  EXPECT_DOUBLE_EQ(ref.p0(), 102.0);
  ref.setP0(101325.0);
  EXPECT_DOUBLE_EQ(ref.p0(), 101325.0);
  ref.restart();
  ref.addSample(99.0);
  EXPECT_DOUBLE_EQ(ref.p0(), 99.0);
}
