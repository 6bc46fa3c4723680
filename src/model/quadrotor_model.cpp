#include "uav_indoor_nav/model/quadrotor_model.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "uav_indoor_nav/common/frames.h"

namespace uav_indoor_nav {
namespace model {

namespace {
double clamp1(double v) { return std::max(-1.0, std::min(1.0, v)); }
bool inRange(double v) { return std::isfinite(v) && v >= -1.0 && v <= 1.0; }
}  // namespace

bool StickInput::valid() const { return inRange(lat) && inRange(lon) && inRange(col) && inRange(ped); }

TransferFunction designH3(const ModelParams& p) {
  const double h1_dc = p.h1.evaluate(0.0).real();
  return {{h1_dc * p.h2_gain}, {1.0, p.h2_pole}};
}

QuadrotorModel::QuadrotorModel(const ModelParams& params, double dt) : p_(params), dt_(dt) {
  if (!(dt > 0.0)) throw std::invalid_argument("QuadrotorModel: dt must be > 0");
  h1c_ = toStateSpace(p_.h1);
  // Per-axis chain: h1 (n states) -> v' = -p2 v + k2 angle -> dp' = v.
  const int n = h1c_.order();
  StateSpace chain;
  chain.A = Eigen::MatrixXd::Zero(n + 2, n + 2);
  chain.A.topLeftCorner(n, n) = h1c_.A;
  chain.A.block(n, 0, 1, n) = p_.h2_gain * h1c_.C;
  chain.A(n, n) = -p_.h2_pole;
  chain.A(n + 1, n) = 1.0;
  chain.B = Eigen::MatrixXd::Zero(n + 2, 1);
  chain.B.topRows(n) = h1c_.B;
  chain.C = Eigen::MatrixXd::Zero(1, n + 2);
  chain.D = Eigen::MatrixXd::Zero(1, 1);
  chain_d_ = discretizeZoh(chain, dt_);
  heave_a_ = std::exp(-p_.h5_pole * dt_);
  heave_b_ = p_.h5_gain * (1.0 - heave_a_) / p_.h5_pole;
  reset(Eigen::Vector3d::Zero(), 0.0);
}

void QuadrotorModel::reset(const Eigen::Vector3d& position_ned, double yaw_ned) {
  x_lon_ = Eigen::VectorXd::Zero(h1c_.order());
  x_lat_ = Eigen::VectorXd::Zero(h1c_.order());
  position_ = position_ned;
  velocity_.setZero();
  yaw_ = frames::wrapAngle(yaw_ned);
  time_ = 0.0;
  last_u_ = StickInput{};
  kick_accel_.setZero();
  kick_left_ = 0.0;
  external_accel_.setZero();
}

void QuadrotorModel::step(const StickInput& u_in) {
  StickInput u{clamp1(u_in.lat), clamp1(u_in.lon), clamp1(u_in.col), clamp1(u_in.ped)};
  const int n = h1c_.order();
  const Eigen::Vector2d fwd(std::cos(yaw_), std::sin(yaw_)), right(-std::sin(yaw_), std::cos(yaw_));
  const Eigen::Vector2d v_xy = velocity_.head<2>();
  auto propagate = [&](Eigen::VectorXd& x_h1, double v_axis, double stick, double& v_new, double& dp) {
    Eigen::VectorXd x(n + 2);
    x << x_h1, v_axis, 0.0;
    const Eigen::VectorXd xn = chain_d_.A * x + chain_d_.B * stick;
    x_h1 = xn.head(n);
    v_new = xn(n);
    dp = xn(n + 1);
  };
  double v_fwd, dp_fwd, v_right, dp_right;
  propagate(x_lon_, fwd.dot(v_xy), u.lon, v_fwd, dp_fwd);
  propagate(x_lat_, right.dot(v_xy), u.lat, v_right, dp_right);
  velocity_.head<2>() = v_fwd * fwd + v_right * right;
  position_.head<2>() += dp_fwd * fwd + dp_right * right;
  // Heave: exact first-order step of w' = -p5 w + k5 col, position by the exact integral.
  const double w0 = velocity_.z();
  const double w1 = heave_a_ * w0 + heave_b_ * u.col;
  const double w_inf = p_.h5_gain * u.col / p_.h5_pole;
  position_.z() += w_inf * dt_ + (w0 - w_inf) * (1.0 - heave_a_) / p_.h5_pole;
  velocity_.z() = w1;
  yaw_ = frames::wrapAngle(yaw_ + p_.h4_gain * u.ped * dt_);
  if (external_accel_.squaredNorm() > 0.0) {  // constant over the step (its effect on v decays
    position_ += 0.5 * external_accel_ * dt_ * dt_;  // through the drag pole next step)
    velocity_ += external_accel_ * dt_;
  }
  if (kick_left_ > 0.0) {  // constant extra acceleration for tau <= dt of this step
    const double tau = std::min(dt_, kick_left_);
    position_ += kick_accel_ * tau * (dt_ - 0.5 * tau);
    velocity_ += kick_accel_ * tau;
    kick_left_ -= tau;
    if (kick_left_ <= 1e-12) {
      kick_left_ = 0.0;
      kick_accel_.setZero();
    }
  }
  last_u_ = u;
  time_ += dt_;
}

void QuadrotorModel::applyVelocityKick(const Eigen::Vector3d& dv_ned, double duration) {
  if (!(duration > 0.0)) {
    velocity_ += dv_ned;
    return;
  }
  kick_accel_ = dv_ned / duration;
  kick_left_ = duration;
}

double QuadrotorModel::roll() const { return angle(x_lat_); }
double QuadrotorModel::pitch() const { return -angle(x_lon_); }

Eigen::Matrix3d QuadrotorModel::rotationNedFrd() const {
  return frames::eulerToMatrix({roll(), pitch(), yaw_});
}

double QuadrotorModel::angleRate(const Eigen::VectorXd& x, double u) const {
  return (h1c_.C * (h1c_.A * x + h1c_.B * u))(0, 0);
}

Eigen::Vector3d QuadrotorModel::accelerationNed() const {
  const Eigen::Vector2d fwd(std::cos(yaw_), std::sin(yaw_)), right(-std::sin(yaw_), std::cos(yaw_));
  Eigen::Vector3d a;
  a.head<2>() = -p_.h2_pole * velocity_.head<2>() + p_.h2_gain * (angle(x_lon_) * fwd + angle(x_lat_) * right);
  a.z() = -p_.h5_pole * velocity_.z() + p_.h5_gain * last_u_.col;
  return a + kick_accel_ + external_accel_;
}

Eigen::Vector3d QuadrotorModel::specificForceFrd() const {
  return rotationNedFrd().transpose() * (accelerationNed() - Eigen::Vector3d(0.0, 0.0, p_.gravity));
}

Eigen::Vector3d QuadrotorModel::angularVelocityFrd() const {
  const double phi = roll(), theta = pitch();
  const double phi_dot = angleRate(x_lat_, last_u_.lat);
  const double theta_dot = -angleRate(x_lon_, last_u_.lon);
  const double psi_dot = p_.h4_gain * last_u_.ped;
  // Body rates from Z-Y-X Euler-angle rates.
  return {phi_dot - std::sin(theta) * psi_dot,
          std::cos(phi) * theta_dot + std::sin(phi) * std::cos(theta) * psi_dot,
          -std::sin(phi) * theta_dot + std::cos(phi) * std::cos(theta) * psi_dot};
}

}  // namespace model
}  // namespace uav_indoor_nav
