#include "uav_indoor_nav/controller/outer_loop_controller.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "uav_indoor_nav/common/frames.h"

namespace uav_indoor_nav {
namespace controller {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

bool finite(const Eigen::Vector3d& v) { return v.allFinite(); }

/// Saturates to [-limit, limit]; a non-finite value becomes the neutral stick 0.
double saturate(double v, double limit, bool& hit) {
  if (!std::isfinite(v)) return 0.0;
  const double l = std::max(0.0, std::min(1.0, limit));
  if (v > l || v < -l) hit = true;
  return std::max(-l, std::min(l, v));
}
}  // namespace

ReferenceState ReferenceState::holdAt(const VehicleState& s) {
  ReferenceState r;
  r.position = s.position;
  r.yaw = s.yaw;
  return r;
}

OuterLoopController::OuterLoopController(const ControllerParams& params) { setParams(params); }

void OuterLoopController::setParams(const ControllerParams& params) {
  p_ = params;
  k3_ = model::designH3(p_.model).num[0];
}

ControlOutput OuterLoopController::compute(const VehicleState& state, const ReferenceState& ref) const {
  ControlOutput out;
  const Gains& g = p_.gains;
  const model::ModelParams& m = p_.model;
  out.state_finite = finite(state.position) && finite(state.velocity) && std::isfinite(state.yaw);
  out.reference_finite = finite(ref.position) && finite(ref.velocity) && finite(ref.acceleration) &&
                         std::isfinite(ref.yaw) && std::isfinite(ref.yaw_rate);

  // Horizontal: errors in NED, rotated into the heading frame (forward, right), where the
  // model's forcing acts (lon along forward, lat along right).
  const Eigen::Vector3d p_ned = frames::enuToNed(state.position);
  const Eigen::Vector3d v_ned = frames::enuToNed(state.velocity);
  const Eigen::Vector3d pr_ned = frames::enuToNed(ref.position);
  const Eigen::Vector3d vr_ned = frames::enuToNed(ref.velocity);
  const Eigen::Vector3d ar_ned = frames::enuToNed(ref.acceleration);
  const double psi = frames::yawEnuToNed(state.yaw);
  const Eigen::Vector2d fwd(std::cos(psi), std::sin(psi)), right(-std::sin(psi), std::cos(psi));
  const Eigen::Vector2d e_p = (p_ned - pr_ned).head<2>();
  const Eigen::Vector2d e_v = (v_ned - vr_ned).head<2>();
  Eigen::Vector2d ff = Eigen::Vector2d::Zero();
  if (p_.feed_forward) ff = (ar_ned.head<2>() + m.h2_pole * vr_ned.head<2>()) / k3_;  // H3^-1
  const bool xy_ok = std::isfinite(psi) && e_p.allFinite() && e_v.allFinite() && ff.allFinite();
  out.unsaturated.lon = xy_ok ? g.f1 * fwd.dot(e_p) + g.f2 * fwd.dot(e_v) + fwd.dot(ff) : kNaN;
  out.unsaturated.lat = xy_ok ? g.f1 * right.dot(e_p) + g.f2 * right.dot(e_v) + right.dot(ff) : kNaN;

  // Heave: height and climb rate, UP positive. H5 maps collective to DOWN velocity, so
  // collective -> climb rate is -h5_gain / (s + h5_pole).
  const double k5_up = -m.h5_gain;
  double col = g.f3 * (state.position.z() - ref.position.z()) + g.f4 * (state.velocity.z() - ref.velocity.z());
  if (p_.feed_forward) col += (ref.acceleration.z() + m.h5_pole * ref.velocity.z()) / k5_up;  // H5^-1
  out.unsaturated.col = std::isfinite(col) ? col : kNaN;

  // Yaw: NED (clockwise) yaw error, wrapped; H4 = k4 / s.
  const double e_psi = frames::wrapAngle(psi - frames::yawEnuToNed(ref.yaw));
  double ped = g.f5 * e_psi;
  if (p_.feed_forward) ped += -ref.yaw_rate / m.h4_gain;  // H4^-1; NED rate = -ENU rate
  out.unsaturated.ped = std::isfinite(ped) ? ped : kNaN;

  out.u.lon = saturate(out.unsaturated.lon, p_.limit_lon, out.saturated);
  out.u.lat = saturate(out.unsaturated.lat, p_.limit_lat, out.saturated);
  out.u.col = saturate(out.unsaturated.col, p_.limit_col, out.saturated);
  out.u.ped = saturate(out.unsaturated.ped, p_.limit_ped, out.saturated);
  return out;
}

namespace {
// First-order velocity model v' = -pole v + gain u with position p' = v, under
// u = f_position p + f_velocity v; states (position, velocity).
DesignLoop integratorWithLag(double pole, double gain, double f_position, double f_velocity) {
  DesignLoop l;
  l.A = Eigen::Matrix2d::Zero();
  l.A(0, 1) = 1.0;
  l.A(1, 1) = -pole;
  l.B = Eigen::Vector2d(0.0, gain);
  l.F = Eigen::RowVector2d(f_position, f_velocity);
  return l;
}
}  // namespace

DesignLoop OuterLoopController::horizontalDesignLoop() const {
  // H3: v' = -p2 v + k3 u, p' = v.
  return integratorWithLag(p_.model.h2_pole, k3_, p_.gains.f1, p_.gains.f2);
}

DesignLoop OuterLoopController::heaveDesignLoop() const {
  // Climb rate c' = -p5 c + (-k5) u, h' = c; states (height, climb rate), UP positive.
  return integratorWithLag(p_.model.h5_pole, -p_.model.h5_gain, p_.gains.f3, p_.gains.f4);
}

DesignLoop OuterLoopController::yawDesignLoop() const {
  DesignLoop l;
  l.A = Eigen::MatrixXd::Zero(1, 1);
  l.B = Eigen::MatrixXd::Constant(1, 1, p_.model.h4_gain);
  l.F = Eigen::RowVectorXd::Constant(1, p_.gains.f5);
  return l;
}

DesignLoop OuterLoopController::horizontalFullModelLoop() const {
  const model::StateSpace h1 = model::toStateSpace(p_.model.h1);
  const int n = h1.order();
  DesignLoop l;
  l.A = Eigen::MatrixXd::Zero(n + 2, n + 2);
  l.A.topLeftCorner(n, n) = h1.A;
  l.A.block(n, 0, 1, n) = p_.model.h2_gain * h1.C;  // H2: v' = -p2 v + k2 angle
  l.A(n, n) = -p_.model.h2_pole;
  l.A(n + 1, n) = 1.0;  // p' = v
  l.B = Eigen::MatrixXd::Zero(n + 2, 1);
  l.B.topRows(n) = h1.B;
  l.F = Eigen::RowVectorXd::Zero(n + 2);
  l.F(n) = p_.gains.f2;
  l.F(n + 1) = p_.gains.f1;
  return l;
}

}  // namespace controller
}  // namespace uav_indoor_nav
