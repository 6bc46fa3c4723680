#include "uav_indoor_nav/estimator/synthetic_flight.h"

#include <algorithm>
#include <cmath>
#include <random>

#include "uav_indoor_nav/common/frames.h"
#include "uav_indoor_nav/estimator/baro_height.h"
#include "uav_indoor_nav/model/quadrotor_model.h"

namespace uav_indoor_nav {
namespace estimator {

namespace {
constexpr double kDeg = M_PI / 180.0;

// Reference on the rectangle (NED north x east), arc length s: position and unit direction.
void rectangle(const SyntheticPlan& p, double s, Eigen::Vector2d* pos, Eigen::Vector2d* dir) {
  const double per = 2.0 * (p.length + p.width);
  s = std::fmod(std::max(0.0, s), per);
  const Eigen::Vector2d c[4] = {{0, 0}, {p.length, 0}, {p.length, p.width}, {0, p.width}};
  const double len[4] = {p.length, p.width, p.length, p.width};
  for (int i = 0; i < 4; ++i) {
    if (s <= len[i] || i == 3) {
      const Eigen::Vector2d d = (c[(i + 1) % 4] - c[i]).normalized();
      *pos = c[i] + std::min(s, len[i]) * d;
      *dir = d;
      return;
    }
    s -= len[i];
  }
}

double signedMagnitude(std::mt19937& rng, double max) {
  std::uniform_real_distribution<double> mag(0.5 * max, max);
  std::bernoulli_distribution sign(0.5);
  return (sign(rng) ? 1.0 : -1.0) * mag(rng);
}
}  // namespace

std::vector<SyntheticEvent> simulateFlight(const SyntheticPlan& plan, const SyntheticNoise& n) {
  std::mt19937 rng(plan.seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  const Eigen::Vector3d accel_bias0(signedMagnitude(rng, n.accel_bias), signedMagnitude(rng, n.accel_bias),
                                    signedMagnitude(rng, n.accel_bias));
  const double roll_bias = signedMagnitude(rng, n.rp_bias_deg) * kDeg;
  const double pitch_bias = signedMagnitude(rng, n.rp_bias_deg) * kDeg;
  Eigen::Vector3d accel_walk = Eigen::Vector3d::Zero();
  double baro_walk = 0.0;

  const model::ModelParams mp;
  const double dt = 0.001;
  model::QuadrotorModel quad(mp, dt);
  quad.reset(Eigen::Vector3d(0.0, 0.0, -plan.height), 0.0);
  const double stick_per_accel = 1.0 / (mp.h1.evaluate(0.0).real() * mp.h2_gain);  // 1 / 5.3275

  std::vector<SyntheticEvent> ev;
  const long steps = static_cast<long>(std::llround(plan.duration / dt));
  ev.reserve(static_cast<std::size_t>(plan.duration * 220.0) + 16);
  Eigen::Vector2d flow_sum = Eigen::Vector2d::Zero();
  long flow_count = 0;
  long frame = 0;
  double yaw_ref = 0.0;
  for (long k = 0; k <= steps; ++k) {
    const double t = k * dt;
    const Eigen::Matrix3d R = quad.rotationNedFrd();
    // --- sensors at t
    if (k % 10 == 0) {
      SyntheticEvent e{SyntheticEvent::kImu, t, t};
      frames::Euler eu{quad.roll() + roll_bias + n.rp_white_deg * kDeg * gauss(rng),
                       quad.pitch() + pitch_bias + n.rp_white_deg * kDeg * gauss(rng),
                       quad.yaw() + n.yaw_drift_deg_min * kDeg / 60.0 * t + n.yaw_white_deg * kDeg * gauss(rng)};
      e.q_ned_frd = Eigen::Quaterniond(frames::eulerToMatrix(eu));
      accel_walk += n.accel_bias_walk * std::sqrt(0.01) * Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng));
      e.specific_force_frd = quad.specificForceFrd() + accel_bias0 + accel_walk +
                             n.accel_white * Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng));
      e.angular_velocity_frd =
          quad.angularVelocityFrd() + n.gyro_white * Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng));
      ev.push_back(e);
    }
    if (k % 20 == 0) {
      baro_walk += n.baro_walk_pa * std::sqrt(0.02) * gauss(rng);
      SyntheticEvent b{SyntheticEvent::kBaro, t, t};
      b.pressure = pressureAtHeightNed(quad.positionNed().z(), n.p0_pa) + baro_walk + n.baro_white_pa * gauss(rng);
      ev.push_back(b);
      SyntheticEvent g{SyntheticEvent::kTruth, t, t};
      g.position_ned = quad.positionNed();
      g.velocity_ned = quad.velocityNed();
      g.truth_q_ned_frd = Eigen::Quaterniond(R);
      ev.push_back(g);
    }
    // Camera frames at 30 Hz: flow = mean body velocity over the frame interval, stamped at its middle.
    const double t_frame = (frame + 1) / 30.0;
    if (t + 0.5 * dt >= t_frame) {
      const double t0 = frame / 30.0;
      const double stamp = 0.5 * (t0 + t_frame);
      const bool cut = plan.flow_cut_start >= 0.0 && stamp >= plan.flow_cut_start &&
                       stamp < plan.flow_cut_start + plan.flow_cut_length;
      if (flow_count > 0 && !cut) {
        SyntheticEvent f{SyntheticEvent::kFlow, t + n.flow_latency, stamp};
        f.flow_frd = flow_sum / static_cast<double>(flow_count) +
                     n.flow_white * Eigen::Vector2d(gauss(rng), gauss(rng));
        if (uni(rng) < n.flow_outlier_probability)
          f.flow_frd += n.flow_outlier * Eigen::Vector2d(gauss(rng) > 0 ? 1 : -1, gauss(rng) > 0 ? 1 : -1);
        if (n.flow_covariance) f.flow_covariance = Eigen::Matrix2d::Identity() * n.flow_white * n.flow_white;
        ev.push_back(f);
      }
      flow_sum.setZero();
      flow_count = 0;
      ++frame;
    }
    if (k == steps) break;
    // --- controller (NED): position + velocity tracking through the stick-to-acceleration gain
    Eigen::Vector2d p_ref(0, 0), dir(1, 0), v_ref(0, 0);
    if (plan.loop && t > plan.start_delay) {
      rectangle(plan, plan.speed * (t - plan.start_delay), &p_ref, &dir);
      v_ref = plan.speed * dir;
    }
    const Eigen::Vector2d p = quad.positionNed().head<2>(), v = quad.velocityNed().head<2>();
    Eigen::Vector2d v_cmd = v_ref + 0.8 * (p_ref - p);
    if (v_cmd.norm() > 1.0) v_cmd.normalize();
    const Eigen::Vector2d a_cmd = 1.5 * (v_cmd - v) + mp.h2_pole * v;
    const double yaw = quad.yaw();
    const Eigen::Vector2d fwd(std::cos(yaw), std::sin(yaw)), right(-std::sin(yaw), std::cos(yaw));
    model::StickInput u;
    u.lon = stick_per_accel * fwd.dot(a_cmd);
    u.lat = stick_per_accel * right.dot(a_cmd);
    const double z_err = quad.positionNed().z() + plan.height;  // > 0: too low
    u.col = 0.3 * z_err + 0.2 * quad.velocityNed().z();
    if (plan.loop && t > plan.start_delay) {
      const double want = std::atan2(dir.y(), dir.x());
      const double step = frames::wrapAngle(want - yaw_ref);
      yaw_ref = frames::wrapAngle(yaw_ref + std::max(-0.5 * dt, std::min(0.5 * dt, step)));  // 0.5 rad/s
    }
    u.ped = 1.5 / mp.h4_gain * frames::wrapAngle(yaw_ref - yaw);
    if (plan.push_at >= 0.0 && std::abs(t - plan.push_at) < 0.5 * dt)
      quad.applyVelocityKick(Eigen::Vector3d(0.0, 1.0, 0.0));
    quad.step(u);
    flow_sum += (quad.rotationNedFrd().transpose() * quad.velocityNed()).head<2>();
    ++flow_count;
  }
  std::stable_sort(ev.begin(), ev.end(),
                   [](const SyntheticEvent& a, const SyntheticEvent& b) { return a.arrival < b.arrival - 1e-9; });
  return ev;
}

void EstimatorScore::add(double t, const Eigen::Vector3d& est_position, const Eigen::Vector3d& est_velocity,
                         const Eigen::Vector3d& true_position, const Eigen::Vector3d& true_velocity) {
  if (have_last_) distance_ += (true_position - last_true_).head<2>().norm();
  last_true_ = true_position;
  have_last_ = true;
  const double dz = est_position.z() - true_position.z();
  const double dv2 = (est_velocity - true_velocity).head<2>().squaredNorm();
  const double dw = est_velocity.z() - true_velocity.z();
  const double dp = (est_position - true_position).head<2>().norm();
  sum_h2_ += dz * dz;
  sum_v2_ += dv2;
  sum_w2_ += dw * dw;
  sum_p2_ += dp * dp;
  ++n_;
  last_error_ = dp;
  if (distance_ >= 10.0) max_ratio_ = std::max(max_ratio_, dp / distance_);
  if (record_) vel_err_.emplace_back(t, std::sqrt(dv2));
}

double EstimatorScore::heightRmse() const { return n_ ? std::sqrt(sum_h2_ / n_) : 0.0; }
double EstimatorScore::velocityRmse() const { return n_ ? std::sqrt(sum_v2_ / n_) : 0.0; }
double EstimatorScore::verticalVelocityRmse() const { return n_ ? std::sqrt(sum_w2_ / n_) : 0.0; }
double EstimatorScore::ateRmse() const { return n_ ? std::sqrt(sum_p2_ / n_) : 0.0; }
double EstimatorScore::driftPercent() const { return 100.0 * max_ratio_; }

double EstimatorScore::maxVelocityError(double t0, double t1) const {
  double m = 0.0;
  for (const auto& e : vel_err_)
    if (e.first >= t0 && e.first <= t1) m = std::max(m, e.second);
  return m;
}

EstimatorScore replayFlight(const std::vector<SyntheticEvent>& events, StateEstimator& est, bool record,
                            std::vector<EstimatorOutput>* trace) {
  EstimatorScore score;
  score.record(record);
  bool have = false;
  EstimatorOutput last;
  for (const SyntheticEvent& e : events) {
    switch (e.type) {
      case SyntheticEvent::kImu: {
        ImuSample s;
        s.t = e.stamp;
        s.q_ned_frd = e.q_ned_frd;
        s.specific_force_frd = e.specific_force_frd;
        s.angular_velocity_frd = e.angular_velocity_frd;
        if (est.addImu(s).tick) {
          last = est.output();
          have = true;
          if (trace) trace->push_back(last);
        }
        break;
      }
      case SyntheticEvent::kBaro:
        est.addBaro(e.stamp, e.pressure);
        break;
      case SyntheticEvent::kFlow: {
        FlowSample f;
        f.t = e.stamp;
        f.velocity_frd = e.flow_frd;
        f.covariance = e.flow_covariance;
        est.addFlow(f);
        break;
      }
      case SyntheticEvent::kTruth:
        if (have && std::abs(last.t - e.stamp) < 1e-6)
          score.add(e.stamp, last.position_ned, last.velocity_ned, e.position_ned, e.velocity_ned);
        break;
    }
  }
  return score;
}

}  // namespace estimator
}  // namespace uav_indoor_nav
