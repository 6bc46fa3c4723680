// Geometry of the flow velocity sensor on synthetic correspondences (no images, no ROS).
#include <gtest/gtest.h>

#include <cstdio>
#include <opencv2/calib3d.hpp>
#include <random>

#include "uav_indoor_nav/common/frames.h"
#include "uav_indoor_nav/flow/flow_velocity.h"
#include "uav_indoor_nav/flow/plane_homography.h"
#include "uav_indoor_nav/flow/stamped_buffer.h"

using namespace uav_indoor_nav;
using namespace uav_indoor_nav::flow;

namespace {

const CameraIntrinsics kK;  // 640x480, f = 457

struct Scene {
  Eigen::Matrix3d R;  // frame 1 -> frame 2
  Eigen::Vector3d T, N;
  double d;
  Points2d x1, x2;             // normalized, with noise and outliers
  std::vector<bool> outlier;
};

Eigen::Quaterniond attitude(double roll, double pitch, double yaw) {
  return Eigen::Quaterniond(frames::eulerToMatrix({roll, pitch, yaw}));
}

// Two camera poses over a floor: body attitudes with tilt, the camera looking down.
// pixel_noise: Gaussian noise [px] on each tracked point in image 2 (the pair's error).
Scene makeScene(std::mt19937& gen, int n, double pixel_noise, double outlier_fraction,
                double d = 1.5, double t_norm = 0.03) {
  std::uniform_real_distribution<double> tilt(-0.17, 0.17), yaw(-3.0, 3.0), u01(0.0, 1.0),
      small(-0.01, 0.01);
  std::normal_distribution<double> px(0.0, pixel_noise);
  const CameraMounting mount = CameraMounting::lookingDown();
  const Eigen::Quaterniond q1 = attitude(tilt(gen), tilt(gen), yaw(gen));
  const Eigen::Quaterniond q2 = q1 * attitude(small(gen), small(gen), small(gen));
  const FrameGeometry g = frameGeometry(q1, q2, d, mount);
  Scene s;
  s.R = g.R;
  s.N = g.N;
  s.d = g.d;
  Eigen::Vector3d dir(u01(gen) - 0.5, u01(gen) - 0.5, 0.3 * (u01(gen) - 0.5));
  s.T = t_norm * dir.normalized();
  const Eigen::Matrix3d H = planeHomography(s.R, s.T, s.N, s.d);
  while (static_cast<int>(s.x1.size()) < n) {
    const Eigen::Vector2d p((u01(gen) * kK.width - kK.cx) / kK.fx,
                            (u01(gen) * kK.height - kK.cy) / kK.fy);
    const Eigen::Vector3d y = H * Eigen::Vector3d(p.x(), p.y(), 1.0);
    Eigen::Vector2d q = y.head<2>() / y.z();
    const bool out = u01(gen) < outlier_fraction;
    if (out) {  // a wrong match: anywhere within 40 px
      q += Eigen::Vector2d(80.0 * (u01(gen) - 0.5), 80.0 * (u01(gen) - 0.5)) / kK.fx;
    }
    s.x1.push_back(p);
    s.x2.push_back(q + Eigen::Vector2d(px(gen), px(gen)) / kK.fx);
    s.outlier.push_back(out);
  }
  return s;
}

// cv::decomposeHomographyMat on the pixel homography; the solution whose normal is
// closest to the true one, its t scaled by d (the usual way without an IMU).
double decomposeError(const Scene& s) {
  std::vector<cv::Point2d> a, b;
  for (std::size_t i = 0; i < s.x1.size(); ++i) {
    a.emplace_back(s.x1[i].x() * kK.fx + kK.cx, s.x1[i].y() * kK.fy + kK.cy);
    b.emplace_back(s.x2[i].x() * kK.fx + kK.cx, s.x2[i].y() * kK.fy + kK.cy);
  }
  cv::theRNG() = cv::RNG(12345);
  const cv::Mat H = cv::findHomography(a, b, cv::RANSAC, 3.0);
  const cv::Mat K = (cv::Mat_<double>(3, 3) << kK.fx, 0, kK.cx, 0, kK.fy, kK.cy, 0, 0, 1);
  std::vector<cv::Mat> Rs, ts, ns;
  cv::decomposeHomographyMat(H, K, Rs, ts, ns);
  double best_dot = -2.0, err = 1e9;
  for (std::size_t i = 0; i < ns.size(); ++i) {
    const Eigen::Vector3d n(ns[i].at<double>(0), ns[i].at<double>(1), ns[i].at<double>(2));
    const Eigen::Vector3d t(ts[i].at<double>(0), ts[i].at<double>(1), ts[i].at<double>(2));
    if (n.dot(s.N) > best_dot) {
      best_dot = n.dot(s.N);
      err = (t * s.d - s.T).norm();
    }
  }
  return err;
}

FlowConfig testConfig() {
  FlowConfig c;
  c.min_inliers = 10;
  return c;
}

}  // namespace

TEST(PlaneHomography, EuclideanScalingAndSign) {
  std::mt19937 gen(1);
  const Scene s = makeScene(gen, 50, 0.0, 0.0);
  const Eigen::Matrix3d H = planeHomography(s.R, s.T, s.N, s.d);
  const Eigen::Matrix3d He = euclideanHomography(-3.7 * H, s.x1);
  EXPECT_LT((He - H).norm(), 1e-12);
  const Eigen::Vector3d T = translationFromHomography(He, s.R, s.N, s.d);  // eq. 12
  EXPECT_LT((T - s.T).norm(), 1e-12);
}

TEST(PlaneHomography, NoiseFreeGivesExactTranslation) {
  std::mt19937 gen(2);
  for (int trial = 0; trial < 5; ++trial) {
    const Scene s = makeScene(gen, 100, 0.0, 0.0);
    for (TranslationMethod m :
         {TranslationMethod::kPaper, TranslationMethod::kConstrained, TranslationMethod::kJoint}) {
      const MotionEstimate e = estimateMotion(s.x1, s.x2, s.R, s.N, s.d, kK.fx, testConfig(), m);
      ASSERT_TRUE(e.ok) << methodName(m) << ": " << e.message;
      EXPECT_LT((e.T - s.T).norm() / s.T.norm(), 1e-9) << methodName(m);
      EXPECT_EQ(e.inliers, 100);
    }
  }
}

// 1 px noise, 30% outliers, d = 1.5 m, |T| = 3 cm, 300 correspondences over the image:
// the RMS error of the constrained (IMU-aided, 3-DoF) estimate over 20 scenes is <= 2% of
// |T|; the paper's 8-DoF route, the joint estimator and cv::decomposeHomographyMat's best
// solution (normal closest to the truth, t scaled by the true d) are printed beside it.
TEST(PlaneHomography, NoiseAndOutliersConstrainedWithinTwoPercent) {
  std::mt19937 gen(3);
  FlowConfig cfg;
  cfg.ransac_px = 3.0;  // about 3 sigma of 1 px noise
  const int trials = 20;
  double ss[3] = {0, 0, 0}, worst[3] = {0, 0, 0}, ss_dec = 0.0, worst_dec = 0.0;
  for (int trial = 0; trial < trials; ++trial) {
    const Scene s = makeScene(gen, 300, 1.0, 0.3, 1.5, 0.03);
    double rel[3];
    int k = 0;
    for (TranslationMethod m :
         {TranslationMethod::kPaper, TranslationMethod::kConstrained, TranslationMethod::kJoint}) {
      const MotionEstimate e = estimateMotion(s.x1, s.x2, s.R, s.N, s.d, kK.fx, cfg, m);
      ASSERT_TRUE(e.ok) << methodName(m) << ": " << e.message;
      rel[k] = (e.T - s.T).norm() / s.T.norm();
      ss[k] += rel[k] * rel[k];
      worst[k] = std::max(worst[k], rel[k]);
      ++k;
    }
    const double dec = decomposeError(s) / s.T.norm();
    ss_dec += dec * dec;
    worst_dec = std::max(worst_dec, dec);
    std::printf("scene %2d: |T| error / |T|: paper %.4f  constrained %.4f  joint %.4f  "
                "decomposeHomographyMat %.4f\n",
                trial, rel[0], rel[1], rel[2], dec);
  }
  const double rms_c = std::sqrt(ss[1] / trials);
  std::printf("RMS over %d scenes (worst): paper %.4f (%.4f)  constrained %.4f (%.4f)  joint %.4f "
              "(%.4f)  decomposeHomographyMat %.4f (%.4f)\n",
              trials, std::sqrt(ss[0] / trials), worst[0], rms_c, worst[1],
              std::sqrt(ss[2] / trials), worst[2], std::sqrt(ss_dec / trials), worst_dec);
  EXPECT_LE(rms_c, 0.02);
  EXPECT_LE(ss[1], ss[0]);  // the constrained estimator beats the paper's on the same data
}

TEST(FrameGeometry, NormalAndRotationAreEq10And11) {
  // A camera aligned with the FRD body: N = (-sin th, sin ph cos th, cos ph cos th).
  CameraMounting frd;
  frd.R_bc = frames::fluToFrd().transpose();  // FRD axes in FLU coordinates
  const double ph = 0.12, th = -0.08, ps = 0.7;
  const frames::Euler ned{ph, th, ps};
  const Eigen::Quaterniond q1 = frames::nedFrdToEnuFlu(Eigen::Quaterniond(frames::eulerToMatrix(ned)));
  const frames::Euler ned2{ph + 0.01, th - 0.02, ps + 0.03};
  const Eigen::Quaterniond q2 = frames::nedFrdToEnuFlu(Eigen::Quaterniond(frames::eulerToMatrix(ned2)));
  const FrameGeometry g = frameGeometry(q1, q2, 1.5, frd);
  const Eigen::Vector3d N(-std::sin(th), std::sin(ph) * std::cos(th), std::cos(ph) * std::cos(th));
  EXPECT_LT((g.N - N).norm(), 1e-12);
  const Eigen::Matrix3d R = frames::eulerToMatrix(ned2).transpose() * frames::eulerToMatrix(ned);
  EXPECT_LT((g.R - R).norm(), 1e-12);  // eq. 11: R_b/n(t2) R_n/b(t1)
  EXPECT_DOUBLE_EQ(g.d, 1.5);
}

TEST(FrameGeometry, BodyVelocityRoundTrip) {
  CameraMounting mount = CameraMounting::lookingDown();
  mount.t_bc = Eigen::Vector3d(0.05, -0.02, -0.06);
  const Eigen::Quaterniond q1 = attitude(0.1, -0.05, 0.4), q2 = attitude(0.12, -0.04, 0.45);
  const double dt = 1.0 / 30.0;
  const Eigen::Vector3d p1(0.3, -0.2, 1.5);
  const Eigen::Vector3d v_body_origin(0.6, -0.4, 0.1);  // world frame, constant
  const Eigen::Vector3d p2 = p1 + v_body_origin * dt;
  // Camera centres and the translation T: X2 = R X1 + T with X_ci = R_wci^T (X_w - c_i).
  const Eigen::Matrix3d R_wc1 = q1.toRotationMatrix() * mount.R_bc, R_wc2 = q2.toRotationMatrix() * mount.R_bc;
  const Eigen::Vector3d c1 = p1 + q1 * mount.t_bc, c2 = p2 + q2 * mount.t_bc;
  const Eigen::Matrix3d R = R_wc2.transpose() * R_wc1;
  const Eigen::Vector3d T = R_wc2.transpose() * (c1 - c2);
  const Eigen::Vector3d v = bodyVelocity(T, R, dt, q1, q2, mount);
  const Eigen::Quaterniond qm = q1.slerp(0.5, q2);
  // Lever-arm correction with the mid-interval attitude is exact to second order in dt.
  EXPECT_LT((v - qm.inverse() * v_body_origin).norm(), 2e-3);
  // And the plane geometry agrees: the floor z = 0 at distance c1.z along N.
  const FrameGeometry g = frameGeometry(q1, q2, p1.z(), mount);
  EXPECT_NEAR(g.d, c1.z(), 1e-12);
  EXPECT_LT((g.R - R).norm(), 1e-12);
}

TEST(StampedBuffer, AttitudeInterpolationGapAndExtrapolation) {
  AttitudeBuffer buf(0.05, 0.02);
  Eigen::Quaterniond q;
  EXPECT_EQ(buf.lookup(0.0, &q), LookupStatus::kEmpty);
  const Eigen::Vector3d w(0.0, 0.0, 1.0);  // 1 rad/s yaw
  for (int i = 0; i <= 10; ++i) buf.add(0.01 * i, attitude(0, 0, 0.01 * i), w);
  EXPECT_FALSE(buf.add(0.05, attitude(0, 0, 0), w));  // not increasing: ignored
  ASSERT_EQ(buf.lookup(0.055, &q), LookupStatus::kOk);
  EXPECT_NEAR(frames::matrixToEuler(q.toRotationMatrix()).yaw, 0.055, 1e-12);
  ASSERT_EQ(buf.lookup(0.115, &q), LookupStatus::kOk);  // gyro extrapolation 15 ms
  EXPECT_NEAR(frames::matrixToEuler(q.toRotationMatrix()).yaw, 0.115, 1e-12);
  EXPECT_EQ(buf.lookup(0.125, &q), LookupStatus::kAfterLast);
  EXPECT_EQ(buf.lookup(-0.01, &q), LookupStatus::kBeforeFirst);
  buf.add(0.3, attitude(0, 0, 0.3), w);  // a 200 ms IMU gap
  EXPECT_EQ(buf.lookup(0.2, &q), LookupStatus::kGap);
  ScalarBuffer h(0.2, 0.1);
  h.add(0.0, 1.0);
  h.add(0.1, 2.0);
  double v;
  ASSERT_EQ(h.lookup(0.025, &v), LookupStatus::kOk);
  EXPECT_NEAR(v, 1.25, 1e-12);
  ASSERT_EQ(h.lookup(0.15, &v), LookupStatus::kOk);
  EXPECT_NEAR(v, 2.0, 1e-12);
  EXPECT_EQ(h.lookup(0.25, &v), LookupStatus::kAfterLast);
}

TEST(StampedBuffer, GyroIntegration) {
  AttitudeBuffer buf(0.05, 0.02);
  // A constant body rate about a tilted axis: the rotation over [t1, t2] is exp(w (t2 - t1)).
  const Eigen::Vector3d w(0.3, -0.2, 0.5);
  for (int i = 0; i <= 20; ++i) buf.add(0.01 * i, Eigen::Quaterniond::Identity(), w);
  Eigen::Quaterniond q;
  ASSERT_EQ(buf.integrateRates(0.013, 0.046, &q), LookupStatus::kOk);
  const Eigen::Quaterniond ref(Eigen::AngleAxisd(w.norm() * 0.033, w.normalized()));
  EXPECT_LT(q.angularDistance(ref), 1e-12);
  ASSERT_EQ(buf.integrateRates(0.19, 0.215, &q), LookupStatus::kOk);  // held past the newest
  EXPECT_LT(q.angularDistance(Eigen::Quaterniond(Eigen::AngleAxisd(w.norm() * 0.025, w.normalized()))), 1e-12);
  EXPECT_EQ(buf.integrateRates(0.19, 0.23, &q), LookupStatus::kAfterLast);
  EXPECT_EQ(buf.integrateRates(-0.01, 0.02, &q), LookupStatus::kBeforeFirst);
  buf.add(0.4, Eigen::Quaterniond::Identity(), w);  // a gap
  EXPECT_EQ(buf.integrateRates(0.19, 0.3, &q), LookupStatus::kGap);
}
