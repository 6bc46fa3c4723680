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
    : world_(std::move(world)), K_(intrinsics), cfg_(cfg), model_(cfg.vehicle.model, cfg.dt) {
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
  in_contact_ = inGroundContact(cfg_.flight_height, cfg_.ground);  // starting on the floor: no touchdown
  laser_ = std::make_unique<LaserSimulator>(world_, cfg_.laser);
  if (cfg_.camera)
    camera_ = std::make_unique<CameraSimulator>(world_, K_, cfg_.camera_cfg,
                                                cfg_.realism.camera.enabled ? &cfg_.realism.camera : nullptr,
                                                realismSeed(cfg_.seed, RealismPart::kCamera));
  imu_ = std::make_unique<ImuSimulator>(cfg_.imu, s.yaw);
  baro_ = std::make_unique<BaroSimulator>(cfg_.baro);

  // Realism parts, each on its own generator (realism.h).
  const RealismConfig& r = cfg_.realism;
  const double delay_s = (r.timing.enabled ? r.timing.control_delay_s : 0.0) + cfg_.vehicle.actuator_delay_s;
  command_delay_ns_ = std::llround(delay_s * 1e9);
  if (r.ahrs.enabled)
    imu_->enableRealism(r.ahrs, realismSeed(cfg_.seed, RealismPart::kAhrs), realismSeed(cfg_.seed, RealismPart::kVibration));
  if (r.baro.enabled) baro_->enableRealism(r.baro, realismSeed(cfg_.seed, RealismPart::kBaro));
  laser_rng_.seed(realismSeed(cfg_.seed, RealismPart::kLaser));
  mirror_rng_.seed(cfg_.seed * 7919u + 223u);
  if (cfg_.laser_mirror) {
    const std::string e = cfg_.mirror.check(cfg_.laser.beams);
    if (!e.empty()) throw std::invalid_argument("simulation: " + e);
  }
  draft_rng_.seed(realismSeed(cfg_.seed, RealismPart::kDraft));
  if (r.draft.enabled) {
    draft_x_ = GaussMarkov(r.draft.speed_rms_mps, r.draft.tau_s, draft_rng_);
    draft_y_ = GaussMarkov(r.draft.speed_rms_mps, r.draft.tau_s, draft_rng_);
  }
  onboard_laser_ = cfg_.base_to_laser;
  onboard_camera_ = cfg_.base_to_camera;
  onboard_K_ = K_;
  if (r.calibration.enabled) {
    calib_rng_.seed(realismSeed(cfg_.seed, RealismPart::kCalibration));
    onboard_laser_ = perturbMount(cfg_.base_to_laser, r.calibration, calib_rng_);
    onboard_camera_ = perturbMount(cfg_.base_to_camera, r.calibration, calib_rng_);
    std::normal_distribution<double> n01(0.0, 1.0);
    onboard_K_.fx *= 1.0 + r.calibration.focal_error * n01(calib_rng_);
    onboard_K_.fy *= 1.0 + r.calibration.focal_error * n01(calib_rng_);
    onboard_K_.cx += r.calibration.principal_point_px * n01(calib_rng_);
    onboard_K_.cy += r.calibration.principal_point_px * n01(calib_rng_);
  }
  history_.push_back(bodyPose());
}

std::array<double, 5> Simulation::distortion() const {
  if (cfg_.realism.camera.enabled) return cfg_.realism.camera.distortion;
  return {{0.0, 0.0, 0.0, 0.0, 0.0}};
}

void Simulation::command(const model::StickInput& u, int64_t stamp_ns) {
  commands_.emplace_back(stamp_ns + command_delay_ns_, u);
}

Due Simulation::step() {
  const int64_t now = static_cast<int64_t>(timeNs());
  while (!commands_.empty() && commands_.front().first <= now) {
    applied_ = commands_.front().second;
    commands_.pop_front();
  }
  return step(applied_);
}

FrameTiming Simulation::frameTiming() const {
  const TimingRealism& t = cfg_.realism.timing;
  FrameTiming f;
  const int64_t now = static_cast<int64_t>(timeNs());
  if (!t.enabled) {
    f.mid_exposure_ns = f.stamp_ns = f.release_ns = now;
    return f;
  }
  // The frame tick is the end of the exposure.
  f.mid_exposure_ns = now - std::llround(0.5 * t.exposure_s * 1e9);
  f.stamp_ns = f.mid_exposure_ns + std::llround(t.camera_clock_offset_s * 1e9);
  f.release_ns = f.mid_exposure_ns + std::llround(t.camera_latency_s * 1e9);
  return f;
}

int64_t Simulation::imuLatencyNs() const {
  return cfg_.realism.timing.enabled ? std::llround(cfg_.realism.timing.ahrs_latency_s * 1e9) : 0;
}

Eigen::Isometry3d Simulation::bodyPoseAgo(double age_s) const {
  const long k = std::max(0L, std::lround(age_s / cfg_.dt));
  const size_t i = static_cast<size_t>(std::min<long>(k, static_cast<long>(history_.size()) - 1));
  return history_[history_.size() - 1 - i];
}

Simulation::~Simulation() = default;

Due Simulation::step(const model::StickInput& u) {
  const RealismConfig& r = cfg_.realism;
  if (r.draft.enabled || cfg_.vehicle.drag_quadratic_per_m > 0.0) {
    // Draft through the linear drag the model already has, and the quadratic drag of the air
    // speed (model::airAccelerationNed).
    Eigen::Vector2d w_enu = Eigen::Vector2d::Zero();
    if (r.draft.enabled) w_enu = Eigen::Vector2d(draft_x_.step(cfg_.dt, draft_rng_), draft_y_.step(cfg_.dt, draft_rng_));
    const Eigen::Vector3d w_ned = frames::enuToNed(Eigen::Vector3d(w_enu.x(), w_enu.y(), 0.0));
    model_.setExternalAccelerationNed(model::airAccelerationNed(cfg_.vehicle, model_.velocityNed(), w_ned));
  }
  model_.step(u);
  applyGroundContact();
  last_col_ = u.col;
  ++steps_;
  history_.push_back(bodyPose());
  if (history_.size() > 101) history_.pop_front();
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

ImuSample Simulation::imu() {
  const double T = cfg_.imu_every * cfg_.dt;
  const ImuSample s = imu_->sample(model_, T, contact_dv_ned_ / T);
  contact_dv_ned_.setZero();
  return s;
}

double Simulation::pressure() {
  const double h = -model_.positionNed().z();
  const double p = cfg_.realism.baro.enabled
                       ? baro_->sample(h, cfg_.baro_every * cfg_.dt, model_.velocityNed().head<2>().norm())
                       : baro_->sample(h, cfg_.baro_every * cfg_.dt);
  return p + groundEffectPa(h, last_col_, cfg_.ground);
}

void Simulation::applyGroundContact() {
  // Standing on the floor: at rest and level at the standing height (heading kept).
  const Eigen::Vector3d p = model_.positionNed();
  const Eigen::Vector3d v = model_.velocityNed();
  if (inGroundContact(-p.z(), cfg_.ground) && v.z() >= 0.0) {
    model_.reset(Eigen::Vector3d(p.x(), p.y(), -cfg_.ground.contact_height_m), model_.yaw());
    // The touchdown's impulse (standing on, the model's own small pushes down are not counted:
    // it reads at rest).
    if (!in_contact_) contact_dv_ned_ += model_.velocityNed() - v;
    in_contact_ = true;
  } else if (!inGroundContact(-p.z(), cfg_.ground)) {
    in_contact_ = false;
  }
}

Eigen::Isometry3d Simulation::bodyPose() const {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = frames::enuToNed().transpose() * model_.rotationNedFrd() * frames::fluToFrd();
  T.translation() = frames::nedToEnu(model_.positionNed());
  return T;
}

void Simulation::scan(std::vector<float>& ranges) {
  const Eigen::Isometry3d T = bodyPose() * cfg_.base_to_laser;
  if (cfg_.realism.laser.enabled) {
    laser_->scan3d(T, cfg_.realism.laser, laser_rng_, ranges);
  } else {
    // The laser is a 2D scanner: its planar pose (walls are vertical, tilt is ignored).
    laser_->scan({T.translation().x(), T.translation().y(), frames::matrixYaw(T.linear())}, ranges);
  }
  if (cfg_.laser_mirror) laser_->mirrorBeams(T, cfg_.mirror, mirror_rng_, ranges);
}

void Simulation::render(cv::Mat& out) {
  if (!camera_) throw std::logic_error("simulation: camera disabled");
  if (!cfg_.realism.camera.enabled) {
    camera_->render(bodyPose() * cfg_.base_to_camera, out);
    return;
  }
  // Exposure e ends at the frame tick; rendered at mid-exposure, blurred over it.
  const TimingRealism& t = cfg_.realism.timing;
  const double e = t.exposure_s, mid = t.enabled ? 0.5 * e : 0.0;
  const Eigen::Isometry3d& M = cfg_.base_to_camera;
  camera_->renderReal(bodyPoseAgo(mid + 0.5 * e) * M, bodyPoseAgo(mid) * M, bodyPoseAgo(std::max(0.0, mid - 0.5 * e)) * M,
                      1.0 / cfg_.camera_rate, out);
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
