// Simulated sensors on a World: Hokuyo UTM-30LX class laser (MRPT ray tracing), a downward
// camera rendered headless (MRPT CFBORender over EGL), an AHRS/IMU and a barometer, with the
// noise floors of DESIGN.md "Simulated sensor noise". ROS-free; every noise source is seeded
// (std::mt19937) and can be switched off (noise = false) for geometry tests.
#pragma once

#include <memory>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

namespace mrpt {
namespace img {
class CImage;
}
}  // namespace mrpt

#include "uav_indoor_nav/common/camera_intrinsics.h"
#include "uav_indoor_nav/common/imu_sample.h"
#include "uav_indoor_nav/common/laser_mirror.h"
#include "uav_indoor_nav/model/quadrotor_model.h"
#include "uav_indoor_nav/simulator/realism.h"
#include "uav_indoor_nav/simulator/world.h"

namespace uav_indoor_nav {
namespace simulator {

// ---------------------------------------------------------------- laser
struct LaserConfig {
  double fov = 270.0 * M_PI / 180.0;  // [rad], centred on the laser's x axis
  int beams = 1081;                   // 0.25 deg step
  double range_min = 0.1, range_max = 30.0;  // [m]
  double range_sigma = 0.01;          // [m] white range noise
  bool noise = true;
  unsigned seed = 1;
};

/// 2D laser at the laser frame's planar pose in the map (walls are vertical, so height and
/// tilt do not matter). Beam i points at angleMin() + i * angleIncrement(), counter-clockwise.
class LaserSimulator {
 public:
  LaserSimulator(const World& world, const LaserConfig& cfg);
  /// Fills ranges (resized to beams) [m]: no return within range_max -> +inf,
  /// closer than range_min -> -inf (REP-117).
  void scan(const Pose2D& laser_pose_map, std::vector<float>& ranges);
  /// Realism (LaserRealism): every beam cast in 3-D from the tilted scan plane at the laser
  /// frame's full pose in the map; walls from the floor (z = 0) to wall_height, a floor and a
  /// ceiling; grazing-incidence dropouts (+inf, no return) and range-growing noise from the
  /// part's own generator (seed).
  void scan3d(const Eigen::Isometry3d& T_map_laser, const LaserRealism& realism, std::mt19937& realism_rng,
              std::vector<float>& ranges);
  /// The height mirror: the ranges of mirror.beams from the laser frame's full pose, each
  /// mirror_distance_m to the mirror plus the deflected path to the floor (z = 0), or to a wall
  /// met first; white noise range_sigma from rng (one draw per beam). The rest is untouched.
  void mirrorBeams(const Eigen::Isometry3d& T_map_laser, const LaserMirror& mirror, std::mt19937& rng,
                   std::vector<float>& ranges) const;
  double angleMin() const { return -0.5 * cfg_.fov; }
  double angleIncrement() const { return cfg_.fov / (cfg_.beams - 1); }
  const LaserConfig& config() const { return cfg_; }

 private:
  double refineHit(const Pose2D& pose, double beam_angle, double coarse) const;
  /// Exact cell walk along azimuth a from horizontal distance t0 to t1; the hit distance, or
  /// +inf; *x_face: the face crossed was normal to x.
  double walk(double x, double y, double a, double t0, double t1, bool* x_face) const;
  const World& world_;
  LaserConfig cfg_;
  std::mt19937 rng_;
  struct Impl;
  std::shared_ptr<Impl> impl_;
};

// ---------------------------------------------------------------- camera
/// The camera file's intrinsics (common/camera_intrinsics.h); its distortion must be zero, D
/// stays empty: the lens distortion of the twin is a realism part, CameraRealism::distortion.
using uav_indoor_nav::CameraIntrinsics;
/// Reads a camera_calibration_parsers YAML (image_width, image_height, camera_matrix, ...).
/// Throws std::runtime_error with one line naming the file and the problem.
CameraIntrinsics readCameraIntrinsics(const std::string& yaml_path);

struct CameraConfig {
  double pixel_sigma = 2.0;  // [grey levels] white pixel noise
  bool noise = true;
  unsigned seed = 2;
  double near_clip = 0.05, far_clip = 100.0;  // [m]
};

/// Renders the world seen from a camera optical frame (x right, y down, z out of the lens)
/// into an 8-bit grey image: the floor with one texture tiled at floor_texture_size metres,
/// the occupied cells extruded to wall_height. Not thread-safe; keep it on one thread.
class CameraSimulator {
 public:
  /// Throws std::runtime_error if the EGL context cannot be created.
  /// realism (optional): CameraRealism on, from its own generator seeded with realism_seed.
  CameraSimulator(const World& world, const CameraIntrinsics& intrinsics, const CameraConfig& cfg,
                  const CameraRealism* realism = nullptr, unsigned realism_seed = 0);
  ~CameraSimulator();
  /// pose: camera optical frame in the map (T_map_optical). out: CV_8UC1 of width x height,
  /// written in place (it may wrap a message buffer).
  void render(const Eigen::Isometry3d& T_map_optical, cv::Mat& out);
  const CameraIntrinsics& intrinsics() const { return K_; }

  /// A realistic frame: rendered at the mid-exposure pose, blurred along the image motion from
  /// exposure start to end (if motion_blur), distorted (plumb_bob), auto-exposure gain and
  /// vignetting, fresh pixel noise. dt: time since the previous frame [s].
  void renderReal(const Eigen::Isometry3d& T_start, const Eigen::Isometry3d& T_mid, const Eigen::Isometry3d& T_end,
                  double dt, cv::Mat& out);
  /// Image motion of the image centre [px] between two optical poses, for the floor (z = 0) seen
  /// along the optical axis of `a`; zero if it does not look at the floor.
  Eigen::Vector2d centreMotionPx(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) const;
  /// Last auto-exposure gain applied (1 = nominal).
  double exposureGain() const { return gain_.value() + 1.0; }

 private:
  void renderPinhole(const Eigen::Isometry3d& T, mrpt::img::CImage& rgb);
  void setupRealism(const CameraRealism& r, unsigned seed);  // before the renderer exists
  CameraIntrinsics K_;
  CameraConfig cfg_;
  std::mt19937 rng_;
  bool real_ = false;
  CameraRealism realism_;
  std::mt19937 real_rng_;
  GaussMarkov gain_;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// ---------------------------------------------------------------- IMU / AHRS
struct ImuConfig {
  double accel_sigma = 0.03;          // [m/s^2] white, per 100 Hz sample
  double accel_bias_max = 0.05;       // [m/s^2] constant bias per axis, uniform in +-max
  double accel_bias_walk = 0.002;     // [m/s^2/sqrt(s)] slow random walk of the bias
  double gyro_sigma = 0.003;          // [rad/s] white
  // [rad/s] constant roll/pitch-rate bias per axis, uniform in +-max (seeded); the yaw-rate bias
  // is the AHRS yaw drift (yaw_drift_rate), as the AHRS integrates that gyro.
  double gyro_bias_max = 0.1 * M_PI / 180.0;
  double roll_pitch_sigma = 0.1 * M_PI / 180.0;     // [rad] white
  double roll_pitch_bias_max = 0.2 * M_PI / 180.0;  // [rad] constant, uniform in +-max
  double yaw_sigma = 0.2 * M_PI / 180.0;            // [rad] white
  double yaw_drift_rate = 0.5 * M_PI / 180.0 / 60.0;  // [rad/s] magnitude, seeded sign
  bool noise = true;
  unsigned seed = 3;
};

/// One AHRS sample (common/imu_sample.h, the estimator's type): the world is the odom frame
/// (x axis = start heading); orientationEnuFlu() etc. give the ROS view (docs/CONTRACT.md).
using uav_indoor_nav::ImuSample;

class ImuSimulator {
 public:
  /// start_yaw_map: ENU yaw of the odom frame's x axis in the map [rad].
  ImuSimulator(const ImuConfig& cfg, double start_yaw_map);
  /// dt: time since the previous sample [s] (drives the bias walk and yaw drift).
  /// extra_accel_ned: an acceleration the model does not carry (the floor stopping a descent,
  /// spread over the sample) [m/s^2, NED].
  ImuSample sample(const model::QuadrotorModel& m, double dt,
                   const Eigen::Vector3d& extra_accel_ned = Eigen::Vector3d::Zero());
  /// Realism (AhrsRealism): Gauss-Markov tilt error instead of constant bias + white noise, and
  /// rotor vibration; each from its own generator (seeds), before the first sample.
  void enableRealism(const AhrsRealism& r, unsigned tilt_seed, unsigned vibration_seed);
  /// Current tilt error (roll, pitch) [rad] the realism adds.
  Eigen::Vector2d tiltError() const { return {gm_roll_.value(), gm_pitch_.value()}; }

 private:
  bool real_ = false;
  AhrsRealism realism_;
  std::mt19937 tilt_rng_, vib_rng_;
  GaussMarkov gm_roll_, gm_pitch_, freq_wander_;
  Eigen::Vector3d accel_phase_ = Eigen::Vector3d::Zero(), gyro_phase_ = Eigen::Vector3d::Zero();
  double phase_ = 0.0;  // [rad] rotor phase
  ImuConfig cfg_;
  double start_yaw_;
  std::mt19937 rng_;
  std::normal_distribution<double> n01_{0.0, 1.0};
  Eigen::Vector3d accel_bias_ = Eigen::Vector3d::Zero();
  double roll_bias_ = 0.0, pitch_bias_ = 0.0, yaw_drift_rate_ = 0.0, yaw_drift_ = 0.0;
  Eigen::Vector3d gyro_bias_ = Eigen::Vector3d::Zero();  // FLU
};

// ---------------------------------------------------------------- barometer
struct BaroConfig {
  double p0 = 101325.0;       // [Pa] at floor level (height 0)
  double sigma = 1.0;         // [Pa] white, per 50 Hz sample
  double drift_walk = 0.05;   // [Pa/sqrt(s)] random walk
  bool noise = true;
  unsigned seed = 4;
};

class BaroSimulator {
 public:
  explicit BaroSimulator(const BaroConfig& cfg);
  /// height_up: height above the floor [m]; dt since the previous sample [s]. Returns Pa.
  double sample(double height_up, double dt);
  /// With realism: also the horizontal speed [m/s] for the rotor-wash offset.
  double sample(double height_up, double dt, double horizontal_speed);
  void enableRealism(const BaroRealism& r, unsigned seed);
  /// Pressure the realism adds at the last sample [Pa].
  double realismOffset() const { return real_offset_; }

 private:
  bool real_ = false;
  BaroRealism realism_;
  std::mt19937 real_rng_;
  GaussMarkov ventilation_;
  double temperature_ = 0.0, door_ = 0.0, real_offset_ = 0.0;
  BaroConfig cfg_;
  std::mt19937 rng_;
  std::normal_distribution<double> n01_{0.0, 1.0};
  double drift_ = 0.0;
};

/// A downward rangefinder (ToF class) at the body origin along the body's down axis over a flat
/// floor at z = 0 (map ENU, body FLU): range [m] with white noise sigma_m, +inf beyond max_m or
/// tilted more than 60 deg (no return, REP-117).
struct RangeConfig {
  double sigma_m = 0.01;
  double max_m = 4.0;
  double min_m = 0.05;
  double rate_hz = 20.0;
};
double downwardRange(const Eigen::Vector3d& position_enu, const Eigen::Quaterniond& q_enu_flu, const RangeConfig& c,
                     std::mt19937& rng);

}  // namespace simulator
}  // namespace uav_indoor_nav
