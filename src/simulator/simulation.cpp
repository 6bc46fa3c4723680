#include "uav_indoor_nav/simulator/simulation.h"

#include <cmath>
#include <stdexcept>

#include "uav_indoor_nav/common/frames.h"

namespace uav_indoor_nav {
namespace simulator {

Eigen::Isometry3d SimulationConfig::defaultLaserMount() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(0.0, 0.0, 0.1);
  return T;
}

Eigen::Isometry3d SimulationConfig::defaultCameraMount() {
  // Columns: optical x, y, z in base_link (FLU): x right = -y_body, y down-image = -x_body,
  // z out of the lens = -z_body (down).
  Eigen::Matrix3d R;
  R << 0, -1, 0,
      -1, 0, 0,
       0, 0, -1;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  return T;
}

Simulation::Simulation(World world, const CameraIntrinsics& intrinsics, const SimulationConfig& cfg)
    : world_(std::move(world)), K_(intrinsics), cfg_(cfg), model_(model::ModelParams{}, cfg.dt) {
  if (!(cfg_.flight_height > 0.0)) throw std::invalid_argument("simulation: flight_height must be > 0");
  if (cfg_.imu_every < 1 || cfg_.baro_every < 1 || cfg_.truth_every < 1 || cfg_.scan_every < 1 || !(cfg_.camera_rate > 0.0))
    throw std::invalid_argument("simulation: sensor periods must be >= 1 step and the camera rate > 0");
  // Seeds: one base seed, distinct streams per sensor.
  cfg_.laser.seed = cfg_.seed * 7919u + 1u;
  cfg_.camera_cfg.seed = cfg_.seed * 7919u + 2u;
  cfg_.imu.seed = cfg_.seed * 7919u + 3u;
  cfg_.baro.seed = cfg_.seed * 7919u + 4u;
  cfg_.laser.noise = cfg_.camera_cfg.noise = cfg_.imu.noise = cfg_.baro.noise = cfg_.noise;
  const Pose2D& s = world_.start_pose;
  model_.reset(frames::enuToNed(Eigen::Vector3d(s.x, s.y, cfg_.flight_height)), frames::yawEnuToNed(s.yaw));
  laser_ = std::make_unique<LaserSimulator>(world_, cfg_.laser);
  if (cfg_.camera) camera_ = std::make_unique<CameraSimulator>(world_, K_, cfg_.camera_cfg);
  imu_ = std::make_unique<ImuSimulator>(cfg_.imu, s.yaw);
  baro_ = std::make_unique<BaroSimulator>(cfg_.baro);
}

Simulation::~Simulation() = default;

Due Simulation::step(const model::StickInput& u) {
  model_.step(u);
  applyGroundContact();
  last_col_ = u.col;
  ++steps_;
  Due d;
  const uint64_t k = steps_;
  if (!pushed_ && cfg_.push_at >= 0.0 && time() >= cfg_.push_at - 1e-9) {
    // Paper's disturbance test: an instantaneous horizontal velocity change.
    const Eigen::Vector3d dv_enu(cfg_.push_speed * std::cos(cfg_.push_direction),
                                 cfg_.push_speed * std::sin(cfg_.push_direction), 0.0);
    model_.applyVelocityKick(frames::enuToNed(dv_enu), cfg_.push_duration);
    pushed_ = true;
    d.push = true;
  }
  d.imu = k % static_cast<uint64_t>(cfg_.imu_every) == 0;
  d.baro = k % static_cast<uint64_t>(cfg_.baro_every) == 0;
  d.truth = k % static_cast<uint64_t>(cfg_.truth_every) == 0;
  d.scan = k % static_cast<uint64_t>(cfg_.scan_every) == 0;
  if (camera_) {
    // Frame n at step round(n / (rate dt)): due when the frame counter advances.
    const double per = 1.0 / (cfg_.camera_rate * cfg_.dt);
    d.image = std::floor((k + 0.5) / per) > std::floor((k - 0.5) / per);
  }
  return d;
}

ImuSample Simulation::imu() { return imu_->sample(model_, cfg_.imu_every * cfg_.dt); }

double Simulation::pressure() {
  const double h = -model_.positionNed().z();
  return baro_->sample(h, cfg_.baro_every * cfg_.dt) + groundEffectPa(h, last_col_, cfg_.ground);
}

void Simulation::applyGroundContact() {
  // Standing on the floor: at rest and level at the standing height (heading kept).
  const Eigen::Vector3d p = model_.positionNed();
  if (inGroundContact(-p.z(), cfg_.ground) && model_.velocityNed().z() >= 0.0)
    model_.reset(Eigen::Vector3d(p.x(), p.y(), -cfg_.ground.contact_height_m), model_.yaw());
}

Eigen::Isometry3d Simulation::bodyPose() const {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = frames::enuToNed().transpose() * model_.rotationNedFrd() * frames::fluToFrd();
  T.translation() = frames::nedToEnu(model_.positionNed());
  return T;
}

void Simulation::scan(std::vector<float>& ranges) {
  // The laser is a 2D scanner: its planar pose (walls are vertical, tilt is ignored).
  const Eigen::Isometry3d T = bodyPose() * cfg_.base_to_laser;
  const Eigen::Vector3d x_axis = T.linear().col(0);
  laser_->scan({T.translation().x(), T.translation().y(), std::atan2(x_axis.y(), x_axis.x())}, ranges);
}

void Simulation::render(cv::Mat& out) {
  if (!camera_) throw std::logic_error("simulation: camera disabled");
  camera_->render(bodyPose() * cfg_.base_to_camera, out);
}

Truth Simulation::truth() const {
  Truth t;
  const Eigen::Isometry3d T = bodyPose();
  t.position = T.translation();
  t.orientation = Eigen::Quaterniond(T.linear()).normalized();
  t.linear_velocity_body = T.linear().transpose() * frames::nedToEnu(model_.velocityNed());
  t.angular_velocity_body = frames::frdToFlu(model_.angularVelocityFrd());
  t.clearance = world_.clearance(t.position.x(), t.position.y());
  return t;
}

}  // namespace simulator
}  // namespace uav_indoor_nav
