// Statistics of every realism part (realism.h): AHRS Gauss-Markov tilt error and rotor
// vibration, camera distortion / blur / exposure / fresh noise, laser 3-D rays and grazing
// dropouts, barometer disturbances, calibration errors, draft, the control and camera timing,
// and that switching one part leaves the other noise sequences bit-identical.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <fstream>
#include <limits>
#include <numeric>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "uav_indoor_nav/common/frames.h"
#include "uav_indoor_nav/simulator/realism.h"
#include "uav_indoor_nav/simulator/simulation.h"
#include "walled_room.h"

using namespace uav_indoor_nav;
using namespace uav_indoor_nav::simulator;

namespace {
const std::string kRoot = UAV_SOURCE_DIR;

// The walled room with a blurred-noise floor texture (for the camera parts).
World room(double w, double h) {
  World wd = walledRoom(w, h);
  cv::Mat t(512, 512, CV_8UC1);
  cv::RNG rng(5);
  rng.fill(t, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(t, t, cv::Size(0, 0), 2.0, 2.0, cv::BORDER_REFLECT);
  cv::normalize(t, t, 0, 255, cv::NORM_MINMAX);
  cv::cvtColor(t, wd.floor_texture, cv::COLOR_GRAY2BGR);
  wd.floor_texture_size = 2.0;
  return wd;
}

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

double rms(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x * x;
  return std::sqrt(s / v.size());
}
// Lag (in samples) where the normalised autocorrelation first drops below 1/e.
size_t correlationLag(const std::vector<double>& v) {
  const double r0 = std::inner_product(v.begin(), v.end(), v.begin(), 0.0);
  for (size_t lag = 1; lag < v.size() / 2; ++lag) {
    double r = 0.0;
    for (size_t i = 0; i + lag < v.size(); ++i) r += v[i] * v[i + lag];
    if (r / r0 * v.size() / (v.size() - lag) < std::exp(-1.0)) return lag;
  }
  return v.size();
}

World hall() { return World::load(kRoot + "/worlds/hall.yaml"); }

RealismConfig realProfile() { return readRealism(kRoot + "/config/realism/real.yaml"); }

SimulationConfig quietSim() {
  SimulationConfig c;
  c.camera = false;
  return c;
}
}  // namespace

// ---------------------------------------------------------------- profiles
TEST(RealismProfile, RealHasEveryPartIdealNone) {
  const RealismConfig r = realProfile();
  EXPECT_TRUE(r.timing.enabled && r.ahrs.enabled && r.camera.enabled && r.laser.enabled && r.baro.enabled &&
              r.calibration.enabled && r.draft.enabled);
  EXPECT_NEAR(r.timing.control_delay_s, 0.020, 1e-12);
  EXPECT_NEAR(r.timing.camera_latency_s, 0.030, 1e-12);
  EXPECT_NEAR(r.timing.ahrs_latency_s, 0.005, 1e-12);
  EXPECT_NEAR(r.timing.camera_clock_offset_s, 0.010, 1e-12);
  EXPECT_NEAR(r.camera.distortion[0], -0.3, 0.05);
  EXPECT_FALSE(readRealism(kRoot + "/config/realism/ideal.yaml").any());
}

TEST(RealismProfile, BadFilesNameTheKey) {
  auto msg = [](const std::string& text) {
    const std::string p = ::testing::TempDir() + "realism_test.yaml";
    std::ofstream(p) << text;
    try {
      readRealism(p);
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(msg("ahrs: {tilt_error_rms_deg: -1}\n").find("ahrs.tilt_error_rms_deg"), std::string::npos);
  EXPECT_NE(msg("camera: {distortion: [1, 2]}\n").find("camera.distortion"), std::string::npos);
  EXPECT_NE(msg("wind: {}\n").find("unknown section 'wind'"), std::string::npos);
  EXPECT_NE(msg("timing: {enabled: maybe}\n").find("timing.enabled"), std::string::npos);
  EXPECT_NE(msg("draft: [1\n").find("not valid YAML"), std::string::npos);
  EXPECT_NE(msg("laser: {grazing_start_deg: 80, grazing_full_deg: 70}\n").find("grazing_full_deg"), std::string::npos);
}

// ---------------------------------------------------------------- Gauss-Markov / AHRS
TEST(Ahrs, TiltErrorIsGaussMarkovWithItsRmsAndCorrelationTime) {
  const RealismConfig r = realProfile();
  model::QuadrotorModel m(model::ModelParams{}, 0.01);
  std::vector<double> roll_err, pitch_err;
  for (unsigned seed = 1; seed <= 6; ++seed) {
    ImuConfig ic;
    ImuSimulator imu(ic, 0.0);
    imu.enableRealism(r.ahrs, realismSeed(seed, RealismPart::kAhrs), realismSeed(seed, RealismPart::kVibration));
    for (int k = 0; k < 100 * 600; ++k) {  // 10 min at 100 Hz, level hover
      const ImuSample s = imu.sample(m, 0.01);
      const frames::Euler e = frames::matrixToEuler(s.orientationEnuFlu().toRotationMatrix());
      if (k % 10 == 0) roll_err.push_back(e.roll), pitch_err.push_back(e.pitch);
    }
  }
  const double want = r.ahrs.tilt_error_rms_deg * M_PI / 180.0;
  EXPECT_NEAR(rms(roll_err), want, 0.2 * want);
  EXPECT_NEAR(rms(pitch_err), want, 0.2 * want);
  EXPECT_GE(r.ahrs.tilt_error_rms_deg, 0.3);
  EXPECT_LE(r.ahrs.tilt_error_rms_deg, 0.5);
  // Correlation time per 10-min run (10 Hz decimated): tens of seconds, near tau.
  const std::vector<double> one(roll_err.begin(), roll_err.begin() + 6000);
  const double tau = correlationLag(one) * 0.1;
  EXPECT_GT(tau, 0.5 * r.ahrs.tilt_error_tau_s);
  EXPECT_LT(tau, 1.6 * r.ahrs.tilt_error_tau_s);
  EXPECT_GE(r.ahrs.tilt_error_tau_s, 10.0);
}

TEST(Ahrs, RotorVibrationAliasesIntoTheSamples) {
  const RealismConfig r = realProfile();
  model::QuadrotorModel m(model::ModelParams{}, 0.01);
  ImuConfig ic;
  ic.noise = false;
  ImuSimulator imu(ic, 0.0);
  imu.enableRealism(r.ahrs, 11, 12);
  std::vector<double> ax;
  for (int k = 0; k < 1024; ++k) ax.push_back(imu.sample(m, 0.01).linearAccelerationFlu().x());
  // Amplitude spectrum: its peak is the blade-pass frequency folded into 0..50 Hz.
  double best = 0.0, f_best = 0.0;
  for (int b = 1; b < 512; ++b) {
    std::complex<double> s = 0.0;
    for (int k = 0; k < 1024; ++k) s += ax[k] * std::polar(1.0, -2.0 * M_PI * b * k / 1024.0);
    if (std::abs(s) > best) best = std::abs(s), f_best = b * 100.0 / 1024.0;
  }
  const double f = r.ahrs.rotor_frequency_hz, alias = std::abs(f - 100.0 * std::round(f / 100.0));
  EXPECT_NEAR(f_best, alias, 2.0 + 2.0 * r.ahrs.rotor_frequency_jitter_hz);
  EXPECT_NEAR(rms(ax), r.ahrs.accel_vibration_mps2 / std::sqrt(2.0), 0.2 * r.ahrs.accel_vibration_mps2);
}

// ---------------------------------------------------------------- camera
TEST(CameraRealism, DistortionRoundTripAndTheImageFollowsIt) {
  const RealismConfig r = realProfile();
  const CameraIntrinsics K;
  const cv::Matx33d Km(K.fx, 0, K.cx, 0, K.fy, K.cy, 0, 0, 1);
  const std::vector<double> D(r.camera.distortion.begin(), r.camera.distortion.end());
  // distortNormalized is OpenCV's plumb_bob: projectPoints agrees, undistortPoints inverts it.
  for (double x : {-0.8, -0.3, 0.0, 0.4, 0.85})
    for (double y : {-0.6, 0.0, 0.5}) {
      const Eigen::Vector2d d = distortNormalized({x, y}, r.camera.distortion);
      std::vector<cv::Point3d> P{{x, y, 1.0}};
      std::vector<cv::Point2d> p;
      cv::projectPoints(P, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), Km, D, p);
      EXPECT_NEAR(p[0].x, K.fx * d.x() + K.cx, 1e-6);
      std::vector<cv::Point2d> u;
      cv::undistortPoints(p, u, Km, D, cv::noArray(), cv::noArray(),
                          cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 50, 1e-12));
      EXPECT_NEAR(u[0].x, x, 1e-5);
      EXPECT_NEAR(u[0].y, y, 1e-5);
    }
  // Rendered: the distorted image at p_d shows what the pinhole image shows at K undistort(p_d).
  const World w = room(20, 20);
  CameraConfig quiet;
  quiet.noise = false;
  CameraRealism cr = r.camera;
  cr.motion_blur = false;
  cr.vignetting_corner_loss = 0.0;
  cr.exposure_gain_rms = 0.0;
  cv::Mat a, b;
  const Eigen::Isometry3d T = downCamera(10.1, 10.2, 1.5);
  {
    CameraSimulator pin(w, K, quiet);
    pin.render(T, a);
  }
  {
    CameraSimulator lens(w, K, quiet, &cr, 3);
    lens.renderReal(T, T, T, 1.0 / 30, b);
  }
  double err_model = 0.0, err_identity = 0.0;
  int n = 0;
  for (int v = 60; v < 420; v += 40)
    for (int u = 40; u < 600; u += 40) {
      std::vector<cv::Point2d> pd{{double(u), double(v)}}, pu;
      cv::undistortPoints(pd, pu, Km, D, cv::noArray(), Km);
      if (pu[0].x < 1 || pu[0].y < 1 || pu[0].x > K.width - 2 || pu[0].y > K.height - 2) continue;
      cv::Mat px;
      cv::getRectSubPix(a, cv::Size(1, 1), cv::Point2f(pu[0].x, pu[0].y), px, CV_32F);
      err_model += std::abs(px.at<float>(0, 0) - b.at<uchar>(v, u));
      err_identity += std::abs(double(a.at<uchar>(v, u)) - b.at<uchar>(v, u));
      ++n;
    }
  ASSERT_GT(n, 50);
  EXPECT_LT(err_model / n, 3.0);
  EXPECT_GT(err_identity / n, 3.0 * err_model / n);
}

TEST(CameraRealism, BlurLengthFollowsTheTrueMotion) {
  const RealismConfig r = realProfile();
  const World w = room(20, 20);
  CameraConfig quiet;
  quiet.noise = false;
  const CameraIntrinsics K;
  CameraRealism cr = r.camera;
  cr.distortion = {{0, 0, 0, 0, 0}};
  cr.vignetting_corner_loss = 0.0;
  cr.exposure_gain_rms = 0.0;
  CameraSimulator cam(w, K, quiet, &cr, 3);
  // 1 m/s along map +x at 1.5 m for an 8 ms exposure: fy v e / h = 2.44 px along +v.
  const double h = 1.5, e = 0.008, v = 1.0;
  const Eigen::Isometry3d A = downCamera(10.0, 10.0, h), B = downCamera(10.0 + v * e, 10.0, h);
  const Eigen::Vector2d m = cam.centreMotionPx(A, B);
  EXPECT_NEAR(m.y(), K.fy * v * e / h, 0.01);
  EXPECT_NEAR(m.x(), 0.0, 1e-6);
  // A fast motion (20 px along v) smooths the image along v far more than along u.
  const Eigen::Isometry3d C = downCamera(10.0 + 20.0 * h / K.fy, 10.0, h), M = downCamera(10.0 + 10.0 * h / K.fy, 10.0, h);
  cv::Mat sharp, blurred;
  cam.renderReal(M, M, M, 1.0 / 30, sharp);
  cam.renderReal(A, M, C, 1.0 / 30, blurred);
  auto grad = [](const cv::Mat& img, int dx, int dy) {
    cv::Mat g;
    cv::Sobel(img, g, CV_32F, dx, dy);
    return cv::norm(g, cv::NORM_L2);
  };
  const double along = grad(blurred, 0, 1) / grad(sharp, 0, 1), across = grad(blurred, 1, 0) / grad(sharp, 1, 0);
  EXPECT_LT(along, 0.5 * across);
}

TEST(CameraRealism, FreshNoiseEveryFrameAndSlowExposureGain) {
  const RealismConfig r = realProfile();
  const World w = room(20, 20);
  CameraConfig quiet;
  quiet.noise = false;
  CameraRealism cr = r.camera;
  cr.exposure_gain_rms = 0.0;
  const Eigen::Isometry3d T = downCamera(10, 10, 1.5);
  // One renderer alive at a time (MRPT's EGL contexts do not like being torn down out of order).
  cv::Mat ref;
  {
    CameraSimulator clean(w, CameraIntrinsics{}, quiet, &cr, 3);
    clean.renderReal(T, T, T, 1.0 / 30, ref);
  }
  std::vector<cv::Mat> frames(6);
  {
    CameraSimulator noisy(w, CameraIntrinsics{}, CameraConfig{}, &cr, 3);
    for (auto& f : frames) noisy.renderReal(T, T, T, 1.0 / 30, f);
  }
  for (size_t i = 0; i < frames.size(); ++i) {
    cv::Mat d;
    cv::subtract(frames[i], ref, d, cv::noArray(), CV_32F);
    cv::Scalar mean, sd;
    cv::meanStdDev(d, mean, sd);
    EXPECT_NEAR(sd[0], CameraConfig{}.pixel_sigma, 0.25);
    // No frame repeats any earlier one's noise (the ideal twin cycles a 4-frame table).
    for (size_t j = 0; j < i; ++j) {
      cv::Mat e;
      cv::subtract(frames[i], frames[j], e, cv::noArray(), CV_32F);
      cv::meanStdDev(e, mean, sd);
      EXPECT_GT(sd[0], 2.5) << i << " vs " << j;
    }
  }
  // Vignetting: the corners darker than the centre by about the corner loss.
  EXPECT_LT(cv::mean(ref(cv::Rect(0, 0, 40, 40)))[0], cv::mean(ref(cv::Rect(300, 220, 40, 40)))[0]);
  // Auto-exposure gain: RMS and slowness over 10 minutes of frames.
  std::vector<double> gains;
  GaussMarkov probe;
  std::mt19937 rng(9);
  probe = GaussMarkov(r.camera.exposure_gain_rms, r.camera.exposure_gain_tau_s, rng);
  for (int k = 0; k < 30 * 600; ++k) gains.push_back(probe.step(1.0 / 30, rng));
  EXPECT_NEAR(rms(gains), r.camera.exposure_gain_rms, 0.35 * r.camera.exposure_gain_rms);
  EXPECT_GT(correlationLag(gains) / 30.0, 0.5 * r.camera.exposure_gain_tau_s);
  CameraSimulator g(w, CameraIntrinsics{}, quiet, &r.camera, 9);
  cv::Mat f1;
  g.renderReal(T, T, T, 1.0 / 30, f1);
  EXPECT_NE(g.exposureGain(), 1.0);
}

// ---------------------------------------------------------------- laser
TEST(LaserRealism, PitchedForwardSeesTheFloorAndGrazingBeamsDrop) {
  const World w = room(30, 30);
  LaserConfig lc;
  lc.noise = false;
  LaserSimulator laser(w, lc);
  LaserRealism lr = realProfile().laser;
  lr.dropout_probability = 0.0;
  std::mt19937 rng(1);
  std::vector<float> level, pitched;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(20.0, 15.0, 1.5);  // 9.8 m to the wall ahead (+x)
  laser.scan3d(T, lr, rng, level);
  const size_t mid = level.size() / 2;
  EXPECT_NEAR(level[mid], 9.8, 0.01);
  // Level: the same as the 2-D scan.
  std::vector<float> flat;
  laser.scan({20.0, 15.0, 0.0}, flat);
  EXPECT_NEAR(level[mid], flat[mid], 0.01);
  // Pitched 10 deg nose down (FLU: +pitch about y tips x down): the floor at h / sin(10 deg)
  // (80 deg incidence: grazing dropouts switched off for this geometry check).
  LaserRealism no_graze = lr;
  no_graze.grazing_start_deg = 89.0;
  no_graze.grazing_full_deg = 89.9;
  T.linear() = Eigen::AngleAxisd(10.0 * M_PI / 180.0, Eigen::Vector3d::UnitY()).toRotationMatrix();
  laser.scan3d(T, no_graze, rng, pitched);
  EXPECT_NEAR(pitched[mid], 1.5 / std::sin(10.0 * M_PI / 180.0), 0.01);
  // Sideways beams (+-90 deg) stay in the horizontal plane: they see the side walls.
  const size_t left = mid + static_cast<size_t>(std::lround(M_PI_2 / laser.angleIncrement()));
  EXPECT_NEAR(pitched[left], 14.8, 0.05);
  // Grazing incidence: near a wall, the beams along it (incidence > grazing_full) are lost.
  T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(15.0, 0.25, 1.5);  // 0.05 m from the wall y = 0.2
  std::vector<float> near;
  laser.scan3d(T, lr, rng, near);
  int lost_grazing = 0, grazing = 0, lost_normal = 0, normal = 0;
  for (size_t i = 0; i < near.size(); ++i) {
    const double b = laser.angleMin() + i * laser.angleIncrement();
    if (std::sin(b) >= -1e-9) continue;  // only the beams towards the wall y = 0.2
    const double inc = std::acos(std::abs(std::sin(b))) * 180.0 / M_PI;
    if (0.05 / std::abs(std::sin(b)) > 14.7 / std::abs(std::cos(b))) continue;  // the end walls come first
    if (inc > lr.grazing_full_deg) ++grazing, lost_grazing += near[i] == std::numeric_limits<float>::infinity();
    if (inc < lr.grazing_start_deg) ++normal, lost_normal += near[i] == std::numeric_limits<float>::infinity();
  }
  ASSERT_GE(grazing, 5);
  EXPECT_EQ(lost_grazing, grazing);
  EXPECT_EQ(lost_normal, 0);
}

TEST(LaserRealism, RangeNoiseGrowsWithRange) {
  const World w = room(30, 30);
  LaserConfig lc;
  LaserSimulator laser(w, lc);
  LaserRealism lr = realProfile().laser;
  lr.dropout_probability = 0.0;
  std::mt19937 rng(2);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(5.0, 15.0, 1.5);
  std::vector<double> err;
  std::vector<float> r;
  for (int k = 0; k < 400; ++k) {
    laser.scan3d(T, lr, rng, r);
    err.push_back(r[r.size() / 2] - 24.8);
  }
  const double want = lc.range_sigma + lr.range_sigma_per_m * 24.8;
  EXPECT_NEAR(rms(err), want, 0.15 * want);
}

// ---------------------------------------------------------------- barometer
TEST(BaroRealism, RotorWashVentilationDoorsAndDrift) {
  const BaroRealism br = realProfile().baro;
  BaroConfig bc;
  bc.noise = false;
  BaroSimulator b(bc), ref(bc);
  b.enableRealism(br, 7);
  const double p_hover = ref.sample(1.5, 0.02);
  // Rotor wash: -k v^2 (2 m/s: -4 k Pa), seen on the mean over 200 s.
  double sum_fast = 0.0, sum_slow = 0.0;
  const int n = 50 * 200;
  BaroSimulator c(bc);
  c.enableRealism(br, 7);
  for (int k = 0; k < n; ++k) {
    sum_fast += b.sample(1.5, 0.02, 2.0) - p_hover;
    sum_slow += c.sample(1.5, 0.02, 0.0) - p_hover;
  }
  EXPECT_NEAR((sum_fast - sum_slow) / n, -4.0 * br.rotor_wash_pa_per_mps2, 1e-6);
  // Over an hour at rest: the drift from temperature and the wander of ventilation and doors.
  BaroSimulator d(bc);
  d.enableRealism(br, 8);
  std::vector<double> off;
  for (int k = 0; k < 50 * 3600; ++k) {
    d.sample(1.5, 0.02, 0.0);
    off.push_back(d.realismOffset());
  }
  const double drift = br.temperature_drift_pa_per_s * 3600.0;
  double late = 0.0;
  for (size_t i = off.size() - 50 * 600; i < off.size(); ++i) late += off[i];
  late /= 50 * 600;
  EXPECT_NEAR(late, drift * (3300.0 / 3600.0), 3.0 * br.ventilation_rms_pa + 2.0 * br.door_step_pa);
  // Detrended: more than ventilation alone (doors), less than a few door steps.
  std::vector<double> detrended;
  for (size_t i = 0; i < off.size(); ++i) detrended.push_back(off[i] - br.temperature_drift_pa_per_s * i * 0.02);
  EXPECT_GT(rms(detrended), 0.8 * br.ventilation_rms_pa);
  EXPECT_LT(rms(detrended), br.ventilation_rms_pa + 3.0 * br.door_step_pa);
}

// ---------------------------------------------------------------- calibration
TEST(CalibrationRealism, OnboardMountsAndIntrinsicsDifferByTheirRms) {
  
  SimulationConfig cfg = quietSim();
  cfg.realism = realProfile();
  std::vector<double> ang, off, focal;
  for (unsigned seed = 1; seed <= 40; ++seed) {
    cfg.seed = seed;
    Simulation sim(hall(), CameraIntrinsics{}, cfg);
    for (const auto& pr : {std::make_pair(sim.onboardLaserMount(), cfg.base_to_laser),
                           std::make_pair(sim.onboardCameraMount(), cfg.base_to_camera)}) {
      ang.push_back(Eigen::AngleAxisd(pr.first.linear() * pr.second.linear().transpose()).angle());
      off.push_back((pr.first.translation() - pr.second.translation()).norm());
    }
    focal.push_back(sim.onboardIntrinsics().fx / CameraIntrinsics{}.fx - 1.0);
  }
  const CalibrationRealism& c = cfg.realism.calibration;
  EXPECT_NEAR(rms(ang), c.mount_angle_deg * M_PI / 180.0, 0.25 * c.mount_angle_deg * M_PI / 180.0);
  EXPECT_NEAR(rms(off), c.mount_offset_m, 0.25 * c.mount_offset_m);
  EXPECT_NEAR(rms(focal), c.focal_error, 0.35 * c.focal_error);
}

// ---------------------------------------------------------------- timing, vehicle, draft
TEST(TimingRealism, ControlActsAfterTheDelayInSamples) {
  
  SimulationConfig cfg = quietSim();
  cfg.noise = false;
  cfg.realism = realProfile();
  cfg.realism.draft.enabled = false;
  cfg.vehicle = model::readVehicle(kRoot + "/config/vehicles/airframe_a.yaml");
  Simulation sim(hall(), CameraIntrinsics{}, cfg);
  const int64_t delay_steps = std::llround(cfg.realism.timing.control_delay_s / cfg.dt + cfg.vehicle.actuator_delay_s / cfg.dt);
  EXPECT_EQ(sim.commandDelayNs(), delay_steps * 1000000);
  for (int k = 0; k < 100; ++k) sim.step();
  const int64_t stamp = static_cast<int64_t>(sim.timeNs());
  sim.command({0.0, 0.2, 0.0, 0.0}, stamp);
  // The sticks act on the step that starts at stamp + delay: nothing moves before it.
  for (int64_t k = 0; k < delay_steps; ++k) {
    sim.step();
    EXPECT_EQ(sim.model().pitch(), 0.0) << k;
  }
  sim.step();
  EXPECT_NE(sim.model().pitch(), 0.0);
}

TEST(TimingRealism, CameraStampAndDeliveryAndAhrsLatency) {
  
  SimulationConfig cfg = quietSim();
  cfg.realism = realProfile();
  Simulation sim(hall(), CameraIntrinsics{}, cfg);
  for (int k = 0; k < 100; ++k) sim.step();
  const FrameTiming f = sim.frameTiming();
  const int64_t now = static_cast<int64_t>(sim.timeNs());
  const TimingRealism& t = cfg.realism.timing;
  EXPECT_EQ(f.mid_exposure_ns, now - std::llround(0.5 * t.exposure_s * 1e9));
  EXPECT_EQ(f.release_ns - f.mid_exposure_ns, 30000000);
  EXPECT_EQ(f.stamp_ns - f.mid_exposure_ns, 10000000);
  EXPECT_EQ(sim.imuLatencyNs(), 5000000);
  // Ideal: everything now.
  SimulationConfig ideal = quietSim();
  Simulation s2(hall(), CameraIntrinsics{}, ideal);
  s2.step();
  EXPECT_EQ(s2.frameTiming().release_ns, static_cast<int64_t>(s2.timeNs()));
  EXPECT_EQ(s2.commandDelayNs(), 0);
}

TEST(DraftRealism, HorizontalDraftHasItsRmsAndPushesTheVehicle) {
  
  SimulationConfig cfg = quietSim();
  cfg.realism.draft = realProfile().draft;
  cfg.dt = 0.01;
  std::vector<double> wx;
  for (unsigned seed = 1; seed <= 10; ++seed) {
    cfg.seed = seed;
    Simulation sim(hall(), CameraIntrinsics{}, cfg);
    for (int k = 0; k < 100 * 300; ++k) {
      sim.step(model::StickInput{});
      if (k % 100 == 0) wx.push_back(sim.draft().x());
    }
  }
  EXPECT_NEAR(rms(wx), cfg.realism.draft.speed_rms_mps, 0.25 * cfg.realism.draft.speed_rms_mps);
  EXPECT_GE(cfg.realism.draft.speed_rms_mps, 0.2);
  EXPECT_LE(cfg.realism.draft.speed_rms_mps, 0.4);
  // Uncontrolled, the vehicle drifts with the air.
  cfg.seed = 3;
  Simulation sim(hall(), CameraIntrinsics{}, cfg);
  for (int k = 0; k < 100 * 60; ++k) sim.step(model::StickInput{});
  EXPECT_GT(sim.truth().linear_velocity_body.head<2>().norm(), 0.02);
}

// ---------------------------------------------------------------- independence of the parts
TEST(Realism, SwitchingOnePartLeavesTheOtherSequencesBitIdentical) {
  
  struct Run {
    std::vector<double> accel, pressure;
    std::vector<float> scans;
  };
  auto fly = [&](const RealismConfig& r) {
    SimulationConfig cfg = quietSim();
    cfg.realism = r;
    Simulation sim(hall(), CameraIntrinsics{}, cfg);
    Run out;
    std::vector<float> s;
    for (int k = 0; k < 2000; ++k) {
      const Due d = sim.step(model::StickInput{0.01, 0.0, 0.0, 0.0});
      if (d.imu) out.accel.push_back(sim.imu().linearAccelerationFlu().x());
      if (d.baro) out.pressure.push_back(sim.pressure());
      if (d.scan) sim.scan(s), out.scans.insert(out.scans.end(), s.begin(), s.end());
    }
    return out;
  };
  const RealismConfig real = realProfile();
  RealismConfig base;  // ideal
  const Run ideal = fly(base);
  RealismConfig baro_on = base;
  baro_on.baro = real.baro;
  RealismConfig laser_calib_on = base;
  laser_calib_on.laser = real.laser;
  laser_calib_on.calibration = real.calibration;
  RealismConfig ahrs_on = base;
  ahrs_on.ahrs = real.ahrs;
  const Run a = fly(baro_on), b = fly(laser_calib_on), c = fly(ahrs_on);
  EXPECT_EQ(a.accel, ideal.accel);
  EXPECT_EQ(a.scans, ideal.scans);
  EXPECT_NE(a.pressure, ideal.pressure);
  EXPECT_EQ(b.accel, ideal.accel);
  EXPECT_EQ(b.pressure, ideal.pressure);
  EXPECT_NE(b.scans, ideal.scans);
  EXPECT_EQ(c.pressure, ideal.pressure);
  EXPECT_EQ(c.scans, ideal.scans);
  EXPECT_NE(c.accel, ideal.accel);
}
