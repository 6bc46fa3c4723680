// An identification flight for the tests, ROS-free: model::QuadrotorModel (the simulator's vehicle,
// 200 Hz, actuator delay as a stick queue) under the real outer-loop controller
// (controller::OuterLoopController, Table I gains, paper design model) holding the start position
// at 50 Hz, while one channel at a time gets a sweep then a PRBS added to its stick; the phases of
// /ident/status. Gusts (low-passed external acceleration) and sensor noise at DESIGN.md's floors
// (roll/pitch 0.1 deg, yaw 0.2 deg) plus 0.02 m/s on the velocity, seeded. Sweep 0.07-7 Hz, 80 s, and PRBS (0.2 s bits),
// 30 s, both 0.2 stick.
#pragma once

#include <cmath>
#include <deque>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "uav_indoor_nav/common/frames.h"
#include "uav_indoor_nav/controller/outer_loop_controller.h"
#include "uav_indoor_nav/ident/excitation.h"
#include "uav_indoor_nav/ident/identify.h"
#include "uav_indoor_nav/model/quadrotor_model.h"
#include "uav_indoor_nav/model/vehicle.h"

namespace ident_flight {

using namespace uav_indoor_nav;

struct FlightConfig {
  model::VehicleParams vehicle;
  std::vector<ident::StickChannel> channels{ident::StickChannel::kLat, ident::StickChannel::kLon,
                                            ident::StickChannel::kCol, ident::StickChannel::kPed};
  double settle_s = 3.0, sweep_s = 80.0, gap_s = 2.0, prbs_s = 30.0;  // per channel [s]
  double sweep_f0_hz = 0.07, sweep_f1_hz = 7.0;
  double amplitude = 0.2;  // sweep and PRBS [stick]
  double prbs_bit_s = 0.2;  // [s]: low enough for the velocity to answer (H2's VAF)
  double angle_sigma = 0.1 * M_PI / 180.0, yaw_sigma = 0.2 * M_PI / 180.0, velocity_sigma = 0.02;
  double gust_sigma = 0.05;  // [m/s^2], low-passed at 0.3 Hz
  unsigned seed = 1;
  // Stop the flight with "aborted: <reason>" this many seconds into the first sweep (< 0: never).
  double abort_after_s = -1.0;
};

// One 100 Hz sample (IMU) and, at every other one, a 50 Hz tick (controller, odom).
struct Sample {
  double t = 0.0;
  bool tick = false;           // a controller tick: stick, excitation and odom are valid
  model::StickInput stick;     // sent (controller + excitation, saturated)
  model::StickInput excitation;
  double roll = 0.0, pitch = 0.0, yaw = 0.0;  // NED/FRD Euler, measured [rad]
  Eigen::Vector3d rate_frd = Eigen::Vector3d::Zero();  // body rates [rad/s]
  Eigen::Vector3d position_ned = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_ned = Eigen::Vector3d::Zero();        // measured
  Eigen::Vector3d velocity_ned_truth = Eigen::Vector3d::Zero();  // truth
};

struct FlightLog {
  std::vector<Sample> samples;
  std::vector<std::pair<double, std::string>> status;  // (t, /ident/status text)
};

inline double channelValue(const model::StickInput& s, ident::StickChannel c) {
  switch (c) {
    case ident::StickChannel::kLat:
      return s.lat;
    case ident::StickChannel::kLon:
      return s.lon;
    case ident::StickChannel::kCol:
      return s.col;
    case ident::StickChannel::kPed:
      return s.ped;
  }
  return 0.0;
}
inline double& channelRef(model::StickInput& s, ident::StickChannel c) {
  return c == ident::StickChannel::kLat   ? s.lat
         : c == ident::StickChannel::kLon ? s.lon
         : c == ident::StickChannel::kCol ? s.col
                                          : s.ped;
}

inline FlightLog fly(const FlightConfig& fc) {
  constexpr double kDt = 0.005;
  model::QuadrotorModel m(fc.vehicle.model, kDt);
  const Eigen::Vector3d start(2.0, 3.0, -1.5);
  m.reset(start, 0.3);
  controller::ControllerParams cp;  // Table I on the paper's design model
  const controller::OuterLoopController ctl(cp);
  controller::VehicleState s0;
  s0.position = frames::nedToEnu(start);
  s0.yaw = frames::yawNedToEnu(0.3);
  const controller::ReferenceState ref = controller::ReferenceState::holdAt(s0);

  std::mt19937 rng(fc.seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  const long lag = std::lround(fc.vehicle.actuator_delay_s / kDt);
  std::deque<model::StickInput> queue(static_cast<size_t>(lag));
  Eigen::Vector3d gust = Eigen::Vector3d::Zero();
  const double gust_a = std::exp(-2.0 * M_PI * 0.3 * kDt);

  // The phases: settle, sweep, settle (gap), prbs per channel, then done.
  struct Phase {
    double t0, t1;
    std::string text;
    ident::StickChannel ch;
    int kind;  // 0 settle, 1 sweep, 2 prbs
  };
  std::vector<Phase> phases;
  double t = 0.0;
  phases.push_back({t, t + 2.0, "hold", ident::StickChannel::kLat, 0});
  t += 2.0;
  for (ident::StickChannel c : fc.channels) {
    const std::string name = ident::toString(c);
    phases.push_back({t, t + fc.settle_s, "settle " + name, c, 0});
    t += fc.settle_s;
    phases.push_back({t, t + fc.sweep_s, "sweep " + name, c, 1});
    t += fc.sweep_s;
    phases.push_back({t, t + fc.gap_s, "settle " + name, c, 0});
    t += fc.gap_s;
    phases.push_back({t, t + fc.prbs_s, "prbs " + name, c, 2});
    t += fc.prbs_s;
  }
  double t_end = t + 1.0;
  ident::SweepConfig sc;
  sc.f0_hz = fc.sweep_f0_hz;
  sc.f1_hz = fc.sweep_f1_hz;
  sc.amplitude = fc.amplitude;
  sc.duration_s = fc.sweep_s;
  sc.fade_s = std::min(2.0, 0.2 * fc.sweep_s);
  const ident::FrequencySweep sweep(sc);
  ident::PrbsConfig pc;
  pc.amplitude = fc.amplitude;
  pc.duration_s = fc.prbs_s;
  pc.bit_period_s = fc.prbs_bit_s;
  pc.seed = fc.seed + 7;
  const ident::Prbs prbs(pc);

  FlightLog log;
  size_t phase = 0;
  log.status.push_back({0.0, phases[0].text});
  bool aborted = false;
  model::StickInput u;  // held between ticks
  model::StickInput r;
  double yaw_meas = 0.0;
  for (long k = 0;; ++k) {
    const double tk = k * kDt;
    if (tk >= t_end) break;
    while (!aborted && phase + 1 < phases.size() && tk >= phases[phase].t1 - 1e-9) {
      ++phase;
      log.status.push_back({phases[phase].t0, phases[phase].text});
    }
    if (!aborted && phase + 1 == phases.size() && tk >= phases[phase].t1 - 1e-9 &&
        log.status.back().second != "done")
      log.status.push_back({tk, "done"});
    const Phase& ph = phases[phase];
    if (!aborted && fc.abort_after_s >= 0.0 && ph.kind == 1 && tk - ph.t0 >= fc.abort_after_s) {
      aborted = true;
      log.status.push_back({tk, "aborted: left the excursion box (test)"});
      t_end = tk + 2.0;
    }
    if (k % 2 == 0) {  // 100 Hz: IMU; every other: controller tick and odom
      Sample smp;
      smp.t = tk;
      smp.tick = k % 4 == 0;
      smp.roll = m.roll() + fc.angle_sigma * n01(rng);
      smp.pitch = m.pitch() + fc.angle_sigma * n01(rng);
      yaw_meas = m.yaw() + fc.yaw_sigma * n01(rng);
      smp.yaw = frames::wrapAngle(yaw_meas);
      smp.rate_frd = m.angularVelocityFrd();
      smp.position_ned = m.positionNed();
      smp.velocity_ned_truth = m.velocityNed();
      smp.velocity_ned = m.velocityNed() + fc.velocity_sigma * Eigen::Vector3d(n01(rng), n01(rng), n01(rng));
      if (smp.tick) {
        controller::VehicleState st;
        st.position = frames::nedToEnu(m.positionNed());
        st.velocity = frames::nedToEnu(smp.velocity_ned);
        st.yaw = frames::yawNedToEnu(smp.yaw);
        u = ctl.compute(st, ref).u;
        r = model::StickInput{};
        if (!aborted && ph.kind > 0) {
          const double v = ph.kind == 1 ? sweep.value(tk - ph.t0) : prbs.value(tk - ph.t0);
          channelRef(r, ph.ch) = v;
          channelRef(u, ph.ch) = std::max(-1.0, std::min(1.0, channelRef(u, ph.ch) + v));
        }
        smp.stick = u;
        smp.excitation = r;
      }
      log.samples.push_back(smp);
    }
    for (int i = 0; i < 3; ++i) gust[i] = gust_a * gust[i] + (1.0 - gust_a) * fc.gust_sigma * 14.0 * n01(rng);
    m.setExternalAccelerationNed(gust);
    queue.push_back(u);
    const model::StickInput applied = queue.front();
    queue.pop_front();
    m.step(applied);
  }
  return log;
}

// The record of one channel the way `identify` builds it from a bag, straight from the log (at
// the controller ticks; velocities measured, or truth).
inline ident::ChannelRecord recordOf(const FlightLog& log, ident::StickChannel c, bool truth = false) {
  ident::ChannelRecord rec;
  rec.channel = c;
  rec.sample_rate_hz = 50.0;
  const std::string name = ident::toString(c);
  double sweep0 = -1, sweep1 = -1, prbs0 = -1, prbs1 = -1;
  for (size_t i = 0; i + 1 < log.status.size(); ++i) {
    if (log.status[i].second == "sweep " + name) sweep0 = log.status[i].first, sweep1 = log.status[i + 1].first;
    if (log.status[i].second == "prbs " + name) prbs0 = log.status[i].first, prbs1 = log.status[i + 1].first;
  }
  rec.t0_s = sweep0;
  double yaw_unwrapped = 0.0, last_yaw = 0.0;
  bool first = true;
  for (const Sample& s : log.samples) {
    if (!s.tick || s.t < sweep0 - 1e-9 || s.t >= prbs1 - 1e-9) continue;
    const size_t k = rec.stick.size();
    if (std::abs(s.t - sweep0) < 1e-9) rec.sweep.begin = k;
    if (std::abs(s.t - sweep1) < 1e-9) rec.sweep.end = k;
    if (std::abs(s.t - prbs0) < 1e-9) rec.prbs.begin = k;
    rec.stick.push_back(channelValue(s.stick, c));
    rec.excitation.push_back(channelValue(s.excitation, c));
    yaw_unwrapped = first ? s.yaw : yaw_unwrapped + std::remainder(s.yaw - last_yaw, 2.0 * M_PI);
    first = false;
    last_yaw = s.yaw;
    const Eigen::Vector3d v = truth ? s.velocity_ned_truth : s.velocity_ned;
    const double fwd = std::cos(s.yaw) * v.x() + std::sin(s.yaw) * v.y(),
                 right = -std::sin(s.yaw) * v.x() + std::cos(s.yaw) * v.y();
    switch (c) {
      case ident::StickChannel::kLat:
        rec.output.push_back(s.roll);
        rec.velocity.push_back(right);
        break;
      case ident::StickChannel::kLon:
        rec.output.push_back(-s.pitch);
        rec.velocity.push_back(fwd);
        break;
      case ident::StickChannel::kCol:
        rec.output.push_back(v.z());
        break;
      case ident::StickChannel::kPed:
        rec.output.push_back(yaw_unwrapped);
        break;
    }
  }
  rec.prbs.end = rec.stick.size();
  return rec;
}

}  // namespace ident_flight
