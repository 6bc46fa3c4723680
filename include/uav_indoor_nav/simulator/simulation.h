// The simulator without ROS: the identified quadrotor model stepped at 1 ms in a World, and the
// schedule of its sensors (docs/CONTRACT.md): IMU 100 Hz, baro 50 Hz, ground truth 50 Hz (the
// 20 ms grid), laser 40 Hz, camera 30 Hz (frame n at round(n * 1000 / 30) ms).
#pragma once

#include <cstdint>
#include <deque>
#include <random>
#include <array>
#include <memory>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "uav_indoor_nav/model/quadrotor_model.h"
#include "uav_indoor_nav/model/vehicle.h"
#include "uav_indoor_nav/simulator/realism.h"
#include "uav_indoor_nav/simulator/ground.h"
#include "uav_indoor_nav/simulator/sensors.h"
#include "uav_indoor_nav/simulator/world.h"

namespace uav_indoor_nav {
namespace simulator {

struct SimulationConfig {
  double dt = 0.001;             // [s] physics step
  double flight_height = 1.5;    // [m] start height above the floor (hovering, at rest)
  unsigned seed = 1;             // all sensor noise is seeded from it
  bool noise = true;             // false: every sensor noise off (geometry tests)
  double push_at = -1.0;         // [s] sim time of the push; < 0: none
  double push_speed = 1.0;       // [m/s] horizontal velocity kick (paper's disturbance test)
  double push_direction = M_PI_2;  // [rad] map-frame (ENU) direction of the kick
  double push_duration = 0.1;    // [s] the kick is a shove this long (felt by the IMU); 0: a jump
  bool camera = true;            // false: no renderer (laser/IMU only)
  int imu_every = 10, baro_every = 20, truth_every = 20, scan_every = 25;  // [steps]
  double camera_rate = 30.0;     // [Hz]
  /// Sensor mounting, base_link (FLU) -> sensor frame. Default: laser 0.1 m above the centre;
  /// camera at the centre looking down, image top towards the nose (optical x = body -y).
  Eigen::Isometry3d base_to_laser = defaultLaserMount();
  Eigen::Isometry3d base_to_camera = defaultCameraMount();
  LaserConfig laser;
  bool laser_mirror = false;  // the height mirror deflects mirror's beams to the floor
  LaserMirror mirror;
  CameraConfig camera_cfg;
  ImuConfig imu;
  BaroConfig baro;
  /// The airframe flown (config/vehicles/<name>.yaml); default: the paper's model exactly.
  model::VehicleParams vehicle;
  /// Realism parts (config/realism/<profile>.yaml); default: all off (the ideal twin).
  RealismConfig realism;
  GroundConfig ground;  // floor contact and baro ground effect (flight_height >= its contact height)

  static Eigen::Isometry3d defaultLaserMount();
  static Eigen::Isometry3d defaultCameraMount();
};

/// What became due at the current time, after a step.
struct Due {
  bool imu = false, baro = false, truth = false, scan = false, image = false, push = false;
};

/// When a camera frame exists and what the onboard side is told: stamps in the IMU's clock [ns].
struct FrameTiming {
  int64_t mid_exposure_ns = 0;  // true mid-exposure time
  int64_t stamp_ns = 0;         // header stamp: mid-exposure in the camera's clock (offset hidden)
  int64_t release_ns = 0;       // when the image reaches the onboard side
};

/// Ground truth in ROS conventions: pose of base_link_truth (FLU) in the map (ENU), twist in
/// the body (FLU) frame, and the clearance of the body centre [m].
struct Truth {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d linear_velocity_body = Eigen::Vector3d::Zero();
  Eigen::Vector3d angular_velocity_body = Eigen::Vector3d::Zero();
  double clearance = 0.0;
};

class Simulation {
 public:
  /// Takes the world; throws std::runtime_error if the camera renderer cannot start.
  Simulation(World world, const CameraIntrinsics& intrinsics, const SimulationConfig& cfg);
  ~Simulation();

  /// Advances one dt with the stick input held; returns what is due at the new time.
  Due step(const model::StickInput& u);
  /// A control input computed from the state stamped stamp_ns; it acts from
  /// stamp + control delay (TimingRealism) + the vehicle's actuator delay on.
  void command(const model::StickInput& u, int64_t stamp_ns);
  /// Advances one dt with the latest commanded input that is due (hover sticks before any).
  Due step();
  /// The input step() applies next and the total command-to-rotor delay [ns].
  const model::StickInput& appliedInput() const { return applied_; }
  int64_t commandDelayNs() const { return command_delay_ns_; }
  /// Timing of the frame due now (call when due.image) and the AHRS delivery delay [ns].
  FrameTiming frameTiming() const;
  int64_t imuLatencyNs() const;

  uint64_t steps() const { return steps_; }
  double time() const { return steps_ * cfg_.dt; }  // [s]
  /// Time of step k exactly in nanoseconds (stamps).
  uint64_t timeNs() const { return steps_ * static_cast<uint64_t>(std::llround(cfg_.dt * 1e9)); }

  ImuSample imu();                        // call when due.imu (noise advances per call)
  double pressure();                      // [Pa], when due.baro
  void scan(std::vector<float>& ranges);  // when due.scan
  void render(cv::Mat& out);              // when due.image; out CV_8UC1, may wrap a buffer
  Truth truth() const;
  /// What the onboard side is told (CalibrationRealism): mountings and intrinsics, and the
  /// camera's distortion (plumb_bob k1 k2 p1 p2 k3; zero without camera realism).
  const Eigen::Isometry3d& onboardLaserMount() const { return onboard_laser_; }
  const Eigen::Isometry3d& onboardCameraMount() const { return onboard_camera_; }
  const CameraIntrinsics& onboardIntrinsics() const { return onboard_K_; }
  std::array<double, 5> distortion() const;
  /// The draft (air velocity) in the map, ENU [m/s].
  Eigen::Vector2d draft() const { return {draft_x_.value(), draft_y_.value()}; }
  /// Body pose (FLU in ENU) at t - age_s, from the last 100 ms (clamped).
  Eigen::Isometry3d bodyPoseAgo(double age_s) const;

  const World& world() const { return world_; }
  const model::QuadrotorModel& model() const { return model_; }
  const SimulationConfig& config() const { return cfg_; }
  const LaserSimulator& laser() const { return *laser_; }
  const CameraIntrinsics& intrinsics() const { return K_; }
  /// Pose of the body (FLU) in the map (ENU).
  Eigen::Isometry3d bodyPose() const;

 private:
  World world_;
  CameraIntrinsics K_;
  SimulationConfig cfg_;
  model::QuadrotorModel model_;
  std::unique_ptr<LaserSimulator> laser_;
  std::unique_ptr<CameraSimulator> camera_;
  std::unique_ptr<ImuSimulator> imu_;
  std::unique_ptr<BaroSimulator> baro_;
  uint64_t steps_ = 0;
  bool pushed_ = false;
  // Realism state.
  int64_t command_delay_ns_ = 0;
  std::deque<std::pair<int64_t, model::StickInput>> commands_;  // (acts at [ns], input)
  model::StickInput applied_;
  std::deque<Eigen::Isometry3d> history_;  // body poses, newest last, one per step
  std::mt19937 laser_rng_, draft_rng_, calib_rng_, mirror_rng_;
  GaussMarkov draft_x_, draft_y_;
  Eigen::Isometry3d onboard_laser_, onboard_camera_;
  CameraIntrinsics onboard_K_;
  double last_col_ = -1.0;  // collective of the last step (ground effect)
  // Touchdown: the descent the floor stopped (NED velocity change at the first contact step),
  // seen by the next IMU sample as an acceleration over its interval, as a real one sees it.
  bool in_contact_ = false;
  Eigen::Vector3d contact_dv_ned_ = Eigen::Vector3d::Zero();
  void applyGroundContact();
};

}  // namespace simulator
}  // namespace uav_indoor_nav
