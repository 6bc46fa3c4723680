// Realism of the twin (config/realism/<profile>.yaml): the ways a real vehicle and its sensors
// are unkinder than the ideal simulator. Each part has its own parameters (units in the names),
// an `enabled` switch and its own seeded generator, so switching one part leaves every other
// noise sequence bit-identical. All parts disabled (config/realism/ideal.yaml) is the ideal twin.
// ROS-free.
#pragma once

#include <array>
#include <cstdint>
#include <random>
#include <string>

#include <Eigen/Geometry>

namespace uav_indoor_nav {
namespace simulator {

/// Latencies and clocks (data sheets: USB camera + driver, serial AHRS, radio + flight controller).
struct TimingRealism {
  bool enabled = false;
  double control_delay_s = 0.020;       // control/input applied this long after its stamp
  double exposure_s = 0.008;            // camera exposure; the image is stamped at mid-exposure
  double camera_latency_s = 0.030;      // delivery after mid-exposure
  double ahrs_latency_s = 0.005;        // imu/data delivered this long after its stamp
  double camera_clock_offset_s = 0.010; // camera clock ahead of the IMU clock, not told onboard
};

/// AHRS attitude error as its filter leaves it (first-order Gauss-Markov per tilt axis) and the
/// rotor vibration aliased into the 100 Hz accelerometer and gyro samples.
struct AhrsRealism {
  bool enabled = false;
  double tilt_error_rms_deg = 0.4;   // stationary RMS of each of roll and pitch error
  double tilt_error_tau_s = 30.0;    // correlation time
  double rotor_frequency_hz = 183.0; // blade-pass frequency at hover (aliases to 17 Hz at 100 Hz)
  double rotor_frequency_jitter_hz = 3.0;  // slow random wander of that frequency (RMS)
  double accel_vibration_mps2 = 0.4; // amplitude per axis
  double gyro_vibration_radps = 0.02;
};

/// Lens, exposure and sensor of the downward camera.
struct CameraRealism {
  bool enabled = false;
  std::array<double, 5> distortion{{-0.30, 0.10, 0.0005, -0.0003, 0.0}};  // plumb_bob k1 k2 p1 p2 k3
  bool motion_blur = true;              // blur over TimingRealism::exposure_s from the true motion
  double exposure_gain_rms = 0.08;      // auto-exposure brightness gain wander (fraction, RMS)
  double exposure_gain_tau_s = 4.0;
  double vignetting_corner_loss = 0.30; // brightness lost at the image corners (cos^4-like)
  bool fresh_noise = true;              // new pixel noise every frame (ideal: a 4-frame table)
  // The undistorted view is rendered at this fraction of the output's focal length (the lens
  // sees past the pinhole frame; 1 renders 1.7x the pixels, the renderer's main cost).
  double render_scale = 0.8;
};

/// Laser rays in 3-D from the tilted scan plane, grazing-incidence dropouts, range noise.
struct LaserRealism {
  bool enabled = false;
  double ceiling_height_m = 3.0;         // rays above the walls hit a ceiling this high
  double grazing_start_deg = 70.0;       // incidence from the normal where dropouts begin
  double grazing_full_deg = 88.0;        // ... and where every return is lost
  double dropout_probability = 0.002;    // random lost returns at any incidence
  double range_sigma_per_m = 0.001;      // extra range noise growing with range (UTM-30LX: 3 cm at 30 m)
  double grazing_sigma_gain = 2.0;       // range noise multiplied by 1 + gain (1 / cos - 1), capped
};

/// MEMS barometer indoors: temperature drift, ventilation, doors, rotor wash.
struct BaroRealism {
  bool enabled = false;
  double temperature_drift_pa_per_s = 0.02;  // slow sensor drift from warming (BMP280: 1.5 Pa/K)
  double ventilation_rms_pa = 1.5;           // Gauss-Markov pressure wander of the HVAC
  double ventilation_tau_s = 8.0;
  double door_events_per_min = 0.5;          // Poisson rate of a door opening somewhere
  double door_step_pa = 6.0;                 // RMS of the step a door gives ...
  double door_decay_s = 15.0;                // ... decaying back over this time
  double rotor_wash_pa_per_mps2 = 1.5;       // static-port offset, -k v^2 with horizontal speed v
};

/// Calibration the onboard side is given vs. the truth the simulator uses.
struct CalibrationRealism {
  bool enabled = false;
  double mount_angle_deg = 1.0;     // RMS of each mounting's rotation error (total angle)
  double mount_offset_m = 0.01;     // RMS of each mounting's translation error (length)
  double focal_error = 0.01;        // relative RMS error of fx, fy
  double principal_point_px = 2.0;  // RMS error of cx, cy
};

/// A slow random horizontal draft (air velocity, Gauss-Markov per axis).
struct DraftRealism {
  bool enabled = false;
  double speed_rms_mps = 0.3;
  double tau_s = 20.0;
};

struct RealismConfig {
  std::string profile = "ideal";
  TimingRealism timing;
  AhrsRealism ahrs;
  CameraRealism camera;
  LaserRealism laser;
  BaroRealism baro;
  CalibrationRealism calibration;
  DraftRealism draft;
  /// Any part on.
  bool any() const;
};

/// Reads a profile. Missing sections/keys keep the defaults above (sections default disabled).
/// Throws std::runtime_error with one line naming the file and the bad key.
RealismConfig readRealism(const std::string& yaml_path);

/// Seed of a realism part's own generator, from the flight seed and a part number.
enum class RealismPart : unsigned { kAhrs = 101, kCamera, kLaser, kBaro, kCalibration, kDraft, kVibration };
inline unsigned realismSeed(unsigned seed, RealismPart part) {
  return seed * 7919u + static_cast<unsigned>(part);
}

/// First-order Gauss-Markov process x' = -x / tau + w, stationary RMS sigma; exact discrete
/// step, starts from a stationary draw.
class GaussMarkov {
 public:
  GaussMarkov() = default;
  GaussMarkov(double sigma, double tau_s, std::mt19937& rng);
  double step(double dt, std::mt19937& rng);
  double value() const { return x_; }

 private:
  double sigma_ = 0.0, tau_ = 1.0, x_ = 0.0;
  std::normal_distribution<double> n01_{0.0, 1.0};
};

/// Calibration given to the onboard side: a mounting perturbed by the part's RMS errors.
Eigen::Isometry3d perturbMount(const Eigen::Isometry3d& T, const CalibrationRealism& c, std::mt19937& rng);

/// Distortion (plumb_bob, OpenCV convention) of a normalised pinhole point.
Eigen::Vector2d distortNormalized(const Eigen::Vector2d& p, const std::array<double, 5>& d);

}  // namespace simulator
}  // namespace uav_indoor_nav
