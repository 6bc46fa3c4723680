// Laser geometry and noise, camera projection (a known displacement moves the texture by
// fx dx / h), IMU at rest, barometer eq. 13 round trip.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <numeric>

#include <opencv2/imgproc.hpp>

#include "uav_indoor_nav/common/frames.h"
#include "uav_indoor_nav/estimator/baro_height.h"
#include "uav_indoor_nav/simulator/sensors.h"
#include "walled_room.h"

using namespace uav_indoor_nav;
using namespace uav_indoor_nav::simulator;

namespace {

cv::Mat blobTexture(int n, unsigned seed) {
  cv::Mat t(n, n, CV_8UC1);
  cv::RNG rng(seed);
  rng.fill(t, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(t, t, cv::Size(0, 0), 2.0, 2.0, cv::BORDER_REFLECT);
  cv::normalize(t, t, 0, 255, cv::NORM_MINMAX);
  cv::Mat bgr;
  cv::cvtColor(t, bgr, cv::COLOR_GRAY2BGR);
  return bgr;
}

// Camera optical frame looking straight down from (x, y, h): optical x = map -y, y = map -x
// (the camera of a vehicle heading +x), z = down.
Eigen::Isometry3d downCamera(double x, double y, double h) {
  Eigen::Matrix3d R;
  R.col(0) = Eigen::Vector3d(0, -1, 0);
  R.col(1) = Eigen::Vector3d(-1, 0, 0);
  R.col(2) = Eigen::Vector3d(0, 0, -1);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  T.translation() = Eigen::Vector3d(x, y, h);
  return T;
}

cv::Point2d shiftBetween(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat fa, fb, win;
  a.convertTo(fa, CV_64F);
  b.convertTo(fb, CV_64F);
  cv::createHanningWindow(win, a.size(), CV_64F);
  return cv::phaseCorrelate(fa, fb, win);
}

}  // namespace

// ---------------------------------------------------------------- laser
TEST(Laser, BeamCountAndAngles) {
  const World w = walledRoom(10, 8);
  LaserSimulator laser(w, LaserConfig{});
  std::vector<float> r;
  laser.scan({5.0, 4.0, 0.0}, r);
  ASSERT_EQ(r.size(), 1081u);
  EXPECT_NEAR(laser.angleMin(), -135.0 * M_PI / 180.0, 1e-12);
  EXPECT_NEAR(laser.angleIncrement(), 0.25 * M_PI / 180.0, 1e-12);
}

TEST(Laser, CentralAndSideBeamsHitWallsAtKnownDistance) {
  // Inner wall faces at x = 0.2, x = 9.8, y = 0.2, y = 7.8. Laser at (6.3, 3.1), heading +x.
  const World w = walledRoom(10, 8);
  LaserConfig cfg;
  cfg.noise = false;
  LaserSimulator exact(w, cfg);
  std::vector<float> r;
  exact.scan({6.3, 3.1, 0.0}, r);
  const double sigma = LaserConfig{}.range_sigma;
  // Without noise the ranges are exact to the cell boundary (float precision).
  EXPECT_NEAR(r[540], 3.5, 1e-4);   // straight ahead (+x)
  EXPECT_NEAR(r[900], 4.7, 1e-4);   // +90 deg (left, +y)
  EXPECT_NEAR(r[180], 2.9, 1e-4);   // -90 deg (right, -y)
  // 45 deg left: hits x = 9.8 at y = 3.1 + 3.5 = 6.6 < 7.8 -> 3.5 * sqrt(2).
  EXPECT_NEAR(r[720], 3.5 * std::sqrt(2.0), 1e-4);
  // Yawed by 90 deg the central beam looks at +y.
  exact.scan({6.3, 3.1, M_PI_2}, r);
  EXPECT_NEAR(r[540], 4.7, 1e-4);

  // With the default noise: one scan's central beam within 3 sigma; over 400 scans the mean
  // within 3 sigma / sqrt(400) and the spread equal to sigma.
  LaserSimulator noisy(w, LaserConfig{});
  noisy.scan({6.3, 3.1, 0.0}, r);
  EXPECT_NEAR(r[540], 3.5, 3 * sigma);
  std::vector<double> err;
  for (int k = 0; k < 400; ++k) {
    noisy.scan({6.3, 3.1, 0.0}, r);
    err.push_back(r[540] - 3.5);
  }
  const double mean = std::accumulate(err.begin(), err.end(), 0.0) / err.size();
  double var = 0;
  for (double e : err) var += (e - mean) * (e - mean);
  EXPECT_NEAR(mean, 0.0, 3 * sigma / 20.0);
  EXPECT_NEAR(std::sqrt(var / (err.size() - 1)), sigma, 0.15 * sigma);
}

TEST(Laser, OutOfRangeIsInfinity) {
  const World w = walledRoom(40, 6);  // 40 m long: +x from x = 2 sees the wall at 37.8 m > 30 m
  LaserSimulator laser(w, LaserConfig{});
  std::vector<float> r;
  laser.scan({2.0, 3.0, 0.0}, r);
  EXPECT_TRUE(std::isinf(r[540]) && r[540] > 0) << r[540];
  EXPECT_TRUE(std::isfinite(r[900]));
}

TEST(Laser, DeterministicForASeed) {
  const World w = walledRoom(10, 8);
  LaserSimulator a(w, LaserConfig{}), b(w, LaserConfig{});
  std::vector<float> ra, rb;
  a.scan({5.0, 4.0, 0.1}, ra);
  b.scan({5.0, 4.0, 0.1}, rb);
  EXPECT_EQ(ra, rb);
}

// ---------------------------------------------------------------- camera
class Camera : public ::testing::Test {
 protected:
  static World texturedRoom() {
    World w = walledRoom(20, 20);
    w.floor_texture = blobTexture(512, 5);
    w.floor_texture_size = 2.0;
    return w;
  }
};

TEST_F(Camera, DisplacementMovesTheTextureByFxDxOverH) {
  const World w = texturedRoom();
  const CameraIntrinsics K;  // 640 x 480, fx = fy = 457
  CameraConfig cfg;
  cfg.noise = false;
  CameraSimulator cam(w, K, cfg);
  cv::Mat a, b, c;
  const double h = 1.5, dx = 0.2;
  cam.render(downCamera(10.1, 10.1, h), a);
  ASSERT_EQ(a.type(), CV_8UC1);
  ASSERT_EQ(a.cols, 640);
  ASSERT_EQ(a.rows, 480);
  cv::Scalar mean, sd;
  cv::meanStdDev(a, mean, sd);
  EXPECT_GT(sd[0], 10.0) << "the floor texture is not visible";
  // Camera moves +x in the map = -y optical: the scene moves +v (down) in the image.
  cam.render(downCamera(10.1 + dx, 10.1, h), b);
  const cv::Point2d s = shiftBetween(a, b);
  const double expected = K.fy * dx / h;
  EXPECT_NEAR(s.y, expected, 0.02 * expected) << s;
  EXPECT_NEAR(s.x, 0.0, 0.5) << s;
  // Camera moves +y in the map = -x optical: the scene moves +u (right).
  cam.render(downCamera(10.1, 10.1 + dx, h), c);
  const cv::Point2d t = shiftBetween(a, c);
  EXPECT_NEAR(t.x, K.fx * dx / h, 0.02 * K.fx * dx / h) << t;
  EXPECT_NEAR(t.y, 0.0, 0.5) << t;
}

TEST_F(Camera, TextureIsTiledAtItsMetricSize) {
  const World w = texturedRoom();
  CameraConfig cfg;
  cfg.noise = false;
  CameraSimulator cam(w, CameraIntrinsics{}, cfg);
  cv::Mat a, b, d;
  cam.render(downCamera(9.3, 9.6, 1.5), a);
  cam.render(downCamera(9.3 + w.floor_texture_size, 9.6, 1.5), b);  // one tile further: same view
  cv::absdiff(a, b, d);
  EXPECT_LT(cv::mean(d)[0], 1.0);
}

TEST_F(Camera, PixelNoiseHasSigmaAndIsSeeded) {
  const World w = texturedRoom();
  CameraConfig quiet;
  quiet.noise = false;
  CameraSimulator clean(w, CameraIntrinsics{}, quiet);
  CameraSimulator n1(w, CameraIntrinsics{}, CameraConfig{}), n2(w, CameraIntrinsics{}, CameraConfig{});
  cv::Mat a, b, c;
  clean.render(downCamera(10, 10, 1.5), a);
  n1.render(downCamera(10, 10, 1.5), b);
  n2.render(downCamera(10, 10, 1.5), c);
  cv::Mat diff;
  cv::subtract(b, a, diff, cv::noArray(), CV_32F);
  cv::Scalar mean, sd;
  cv::meanStdDev(diff, mean, sd);
  EXPECT_NEAR(sd[0], 2.0, 0.2);
  EXPECT_NEAR(mean[0], 0.0, 0.1);
  EXPECT_EQ(cv::countNonZero(b != c), 0);
}

TEST_F(Camera, WallsAreExtruded) {
  // Camera 0.4 m from the x = 19.8 wall face, looking down: the wall covers the image side
  // beyond the face (image u of the face = cx + fx * 0.4 / 1.5 ... along -v here).
  const World w = texturedRoom();
  CameraConfig cfg;
  cfg.noise = false;
  CameraSimulator cam(w, CameraIntrinsics{}, cfg);
  cv::Mat a;
  cam.render(downCamera(19.4, 10.0, 1.5), a);
  // Map +x is image -v: the face at 0.4 m ahead projects to v = cy - fy * 0.4 / 1.5 = 117.6;
  // above it (rows 0..100) the wall: a uniform grey band, below it the texture.
  cv::Scalar m1, s1, m2, s2;
  cv::meanStdDev(a.rowRange(0, 100), m1, s1);
  cv::meanStdDev(a.rowRange(140, 480), m2, s2);
  EXPECT_LT(s1[0], 3.0);
  EXPECT_GT(s2[0], 10.0);
}

TEST(CameraIntrinsicsFile, ReadsCalibrationAndRejectsBadFiles) {
  const std::string dir = ::testing::TempDir();
  {
    std::ofstream f(dir + "/cam_ok.yaml");
    f << "image_width: 320\nimage_height: 240\ncamera_name: c\ncamera_matrix:\n  rows: 3\n  cols: 3\n"
         "  data: [200.0, 0.0, 159.5, 0.0, 201.0, 119.5, 0.0, 0.0, 1.0]\n"
         "distortion_coefficients:\n  rows: 1\n  cols: 5\n  data: [0, 0, 0, 0, 0]\n";
  }
  const CameraIntrinsics K = readCameraIntrinsics(dir + "/cam_ok.yaml");
  EXPECT_EQ(K.width, 320);
  EXPECT_DOUBLE_EQ(K.fy, 201.0);
  EXPECT_DOUBLE_EQ(K.cx, 159.5);
  {
    std::ofstream f(dir + "/cam_bad.yaml");
    f << "image_width: 320\nimage_height: 240\ncamera_matrix:\n  data: [1, 2, 3]\n";
  }
  for (const std::string& p : {dir + "/cam_missing.yaml", dir + "/cam_bad.yaml"}) {
    try {
      readCameraIntrinsics(p);
      ADD_FAILURE() << "no error for " << p;
    } catch (const std::runtime_error& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find(p), std::string::npos) << m;
      EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    }
  }
}

// ---------------------------------------------------------------- IMU
TEST(Imu, AtRestReadsPlusGUpAndStartRelativeYaw) {
  model::QuadrotorModel m(model::ModelParams{}, 0.001);
  const double start_yaw_enu = 0.7;
  m.reset(Eigen::Vector3d(1, 2, -1.5), frames::yawEnuToNed(start_yaw_enu + 0.2));
  ImuConfig cfg;
  cfg.noise = false;
  ImuSimulator imu(cfg, start_yaw_enu);
  const ImuSample s = imu.sample(m, 0.01);
  EXPECT_NEAR(s.linearAccelerationFlu().x(), 0.0, 1e-9);
  EXPECT_NEAR(s.linearAccelerationFlu().y(), 0.0, 1e-9);
  EXPECT_NEAR(s.linearAccelerationFlu().z(), 9.80665, 1e-9);
  EXPECT_NEAR(s.angularVelocityFlu().norm(), 0.0, 1e-12);
  const frames::Euler e = frames::matrixToEuler(s.orientationEnuFlu().toRotationMatrix());
  EXPECT_NEAR(e.yaw, 0.2, 1e-9);  // relative to the start heading (odom frame)
  EXPECT_NEAR(e.roll, 0.0, 1e-12);
  EXPECT_NEAR(e.pitch, 0.0, 1e-12);
}

TEST(Imu, NoiseFloorsAndSeed) {
  model::QuadrotorModel m(model::ModelParams{}, 0.001);
  m.reset(Eigen::Vector3d(0, 0, -1.5), 0.0);
  ImuSimulator a(ImuConfig{}, frames::yawNedToEnu(0.0)), b(ImuConfig{}, frames::yawNedToEnu(0.0));
  std::vector<double> az;
  for (int k = 0; k < 2000; ++k) {
    const ImuSample s = a.sample(m, 0.01), t = b.sample(m, 0.01);
    ASSERT_EQ(s.linearAccelerationFlu(), t.linearAccelerationFlu());
    az.push_back(s.linearAccelerationFlu().z());
  }
  const double mean = std::accumulate(az.begin(), az.end(), 0.0) / az.size();
  double var = 0;
  for (double v : az) var += (v - mean) * (v - mean);
  EXPECT_NEAR(mean, 9.80665, 0.05 + 0.02);               // bias within its bound (+ a little walk)
  EXPECT_GT(std::sqrt(var / az.size()), 0.03 * 0.9);     // at least the white floor
  EXPECT_LT(std::sqrt(var / az.size()), 0.03 * 1.5);
}

TEST(Imu, AttitudeNoiseBiasAndYawDrift) {
  model::QuadrotorModel m(model::ModelParams{}, 0.001);
  m.reset(Eigen::Vector3d(0, 0, -1.5), frames::yawEnuToNed(0.0));
  ImuSimulator imu(ImuConfig{}, 0.0);
  const double deg = M_PI / 180.0;
  std::vector<double> roll, yaw_first, yaw_last;
  for (int k = 0; k < 6000; ++k) {  // 60 s at 100 Hz, at rest
    const frames::Euler e = frames::matrixToEuler(imu.sample(m, 0.01).orientationEnuFlu().toRotationMatrix());
    roll.push_back(e.roll);
    if (k < 100) yaw_first.push_back(e.yaw);
    if (k >= 5900) yaw_last.push_back(e.yaw);
  }
  auto mean = [](const std::vector<double>& v) { return std::accumulate(v.begin(), v.end(), 0.0) / v.size(); };
  const double mr = mean(roll);
  double var = 0;
  for (double r : roll) var += (r - mr) * (r - mr);
  EXPECT_LE(std::abs(mr), 0.2 * deg + 0.01 * deg);                 // bias within 0.2 deg
  EXPECT_NEAR(std::sqrt(var / roll.size()), 0.1 * deg, 0.01 * deg);  // white 0.1 deg
  // Yaw drifts 0.5 deg/min (seeded sign): after a minute the mean moved by 0.5 deg.
  EXPECT_NEAR(std::abs(mean(yaw_last) - mean(yaw_first)), 0.5 * deg * 59.0 / 60.0, 0.06 * deg);
}

TEST(Imu, GyroBiasWithinItsBoundAndYawRateBiasIsTheYawDrift) {
  model::QuadrotorModel m(model::ModelParams{}, 0.001);
  m.reset(Eigen::Vector3d(0, 0, -1.5), 0.0);
  const double deg = M_PI / 180.0;
  int nonzero_xy = 0;
  for (unsigned seed = 1; seed <= 5; ++seed) {
    ImuConfig cfg;
    cfg.seed = seed;
    ImuSimulator imu(cfg, 0.0);
    Eigen::Vector3d sum = Eigen::Vector3d::Zero(), first = Eigen::Vector3d::Zero(), last = Eigen::Vector3d::Zero();
    const int n = 4000;  // 40 s at rest
    for (int k = 0; k < n; ++k) {
      const ImuSample s = imu.sample(m, 0.01);
      sum += s.angularVelocityFlu();
      const double yaw = frames::matrixToEuler(s.orientationEnuFlu().toRotationMatrix()).yaw;
      if (k < 100) first.z() += yaw / 100.0;
      if (k >= n - 100) last.z() += yaw / 100.0;
    }
    const Eigen::Vector3d mean = sum / n;
    const double sem = 0.003 / std::sqrt(double(n)) * 4.0;  // 4 standard errors of the white noise
    EXPECT_LE(std::abs(mean.x()), 0.1 * deg + sem) << "seed " << seed;
    EXPECT_LE(std::abs(mean.y()), 0.1 * deg + sem) << "seed " << seed;
    nonzero_xy += std::abs(mean.x()) > sem || std::abs(mean.y()) > sem;
    // The AHRS yaw drifts as the yaw-rate bias integrates: same sign, same rate.
    const double drift_rate = (last.z() - first.z()) / ((n - 100) * 0.01);
    EXPECT_NEAR(mean.z(), drift_rate, sem + 0.02 * deg / 60.0) << "seed " << seed;
    EXPECT_NEAR(std::abs(mean.z()), 0.5 * deg / 60.0, sem) << "seed " << seed;
  }
  EXPECT_GE(nonzero_xy, 4);  // a bias, not just noise

  ImuConfig quiet;
  quiet.noise = false;
  ImuSimulator exact(quiet, 0.0);
  EXPECT_NEAR(exact.sample(m, 0.01).angularVelocityFlu().norm(), 0.0, 1e-12);
}

// ---------------------------------------------------------------- barometer
// The simulator's barometer inverts the estimator's eq. 13 (estimator/baro_height.h), one implementation.
double baroHeightFromPressure(double p, double p0) { return -uav_indoor_nav::estimator::baroHeightNed(p, p0); }
double pressureFromBaroHeight(double h, double p0) { return uav_indoor_nav::estimator::pressureAtHeightNed(-h, p0); }

TEST(Baro, Eq13RoundTrip) {
  const double p0 = 101325.0;
  EXPECT_DOUBLE_EQ(pressureFromBaroHeight(0.0, p0), p0);
  for (double h : {-2.0, 0.0, 0.5, 1.5, 3.0, 100.0})
    EXPECT_NEAR(baroHeightFromPressure(pressureFromBaroHeight(h, p0), p0), h, 1e-9);
  // About 12 Pa per metre near sea level.
  EXPECT_NEAR(p0 - pressureFromBaroHeight(1.0, p0), 12.0, 0.3);
  BaroConfig quiet;
  quiet.noise = false;
  BaroSimulator exact(quiet);
  EXPECT_NEAR(baroHeightFromPressure(exact.sample(1.5, 0.02), p0), 1.5, 1e-9);
  BaroSimulator noisy(BaroConfig{});
  std::vector<double> d;
  for (int k = 0; k < 1000; ++k) d.push_back(noisy.sample(1.5, 0.02) - pressureFromBaroHeight(1.5, p0));
  double var = 0;
  for (size_t k = 1; k < d.size(); ++k) var += 0.5 * (d[k] - d[k - 1]) * (d[k] - d[k - 1]);
  EXPECT_NEAR(std::sqrt(var / (d.size() - 1)), 1.0, 0.1);  // white part from successive differences
}

TEST(DownwardRange, NoiseTiltAndNoReturn) {
  simulator::RangeConfig c;  // 1 cm, 4 m
  std::mt19937 rng(5);
  const Eigen::Quaterniond level = Eigen::Quaterniond::Identity();
  double sum = 0.0, sum2 = 0.0;
  const int n = 4000;
  for (int i = 0; i < n; ++i) {
    const double r = simulator::downwardRange(Eigen::Vector3d(1.0, 2.0, 1.5), level, c, rng);
    sum += r - 1.5;
    sum2 += (r - 1.5) * (r - 1.5);
  }
  EXPECT_NEAR(sum / n, 0.0, 0.001);
  EXPECT_NEAR(std::sqrt(sum2 / n), 0.01, 0.001);
  // Tilted 20 deg: the beam is longer by 1 / cos.
  c.sigma_m = 0.0;
  const Eigen::Quaterniond tilt(Eigen::AngleAxisd(20.0 * M_PI / 180.0, Eigen::Vector3d::UnitX()));
  EXPECT_NEAR(simulator::downwardRange(Eigen::Vector3d(0, 0, 1.5), tilt, c, rng), 1.5 / std::cos(20.0 * M_PI / 180.0), 1e-9);
  // Beyond 4 m, or tilted past 60 deg: no return (+inf, REP-117).
  EXPECT_TRUE(std::isinf(simulator::downwardRange(Eigen::Vector3d(0, 0, 4.5), level, c, rng)));
  const Eigen::Quaterniond steep(Eigen::AngleAxisd(65.0 * M_PI / 180.0, Eigen::Vector3d::UnitY()));
  EXPECT_TRUE(std::isinf(simulator::downwardRange(Eigen::Vector3d(0, 0, 1.0), steep, c, rng)));
  // On the floor: the minimum.
  EXPECT_EQ(simulator::downwardRange(Eigen::Vector3d(0, 0, 0.02), level, c, rng), c.min_m);
}
