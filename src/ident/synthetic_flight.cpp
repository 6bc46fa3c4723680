#include "uav_indoor_nav/ident/synthetic_flight.h"

#include <cmath>
#include <deque>
#include <random>

#include "uav_indoor_nav/common/frames.h"

namespace uav_indoor_nav {
namespace ident {

ChannelData syntheticIdentificationFlight(const SyntheticFlightConfig& c) {
  const model::VehicleParams& v = c.vehicle;
  model::QuadrotorModel m(v.model, c.physics_dt_s);
  m.reset(Eigen::Vector3d(0.0, 0.0, -1.5), 0.0);
  controller::ControllerParams cp;
  cp.gains = c.hold_gains;
  const controller::OuterLoopController ctl(cp);
  Excitation ex(c.excitation);
  std::mt19937 rng(c.seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  const int every = std::max(1, static_cast<int>(std::lround(c.control_period_s / c.physics_dt_s)));
  const int actuator_steps = static_cast<int>(std::lround(v.actuator_delay_s / c.physics_dt_s));
  const int meas_ticks = static_cast<int>(std::lround(c.measurement_delay_s / c.control_period_s));
  const double total = ex.totalDuration();
  const int ticks = static_cast<int>(std::lround(total / c.control_period_s));

  struct Measured {
    controller::VehicleState state;
    double angle = 0.0, response = 0.0;
  };
  std::deque<Measured> meas;  // measurement latency
  std::deque<model::StickInput> fifo(actuator_steps, model::StickInput{});
  ChannelData d;
  d.channel = c.excitation.channel;
  d.dt = c.control_period_s;
  const bool horizontal = d.channel == Channel::kLat || d.channel == Channel::kLon;
  double yaw_unwrapped = 0.0, last_yaw = 0.0;
  controller::VehicleState start;
  start.position = frames::nedToEnu(m.positionNed());
  start.yaw = frames::yawNedToEnu(m.yaw());
  ex.start(0.0, start.position, start.yaw);
  const controller::ReferenceState hold = controller::ReferenceState::holdAt(start);
  Phase last_phase = Phase::kWaiting;
  for (int k = 0; k < ticks; ++k) {
    const double t = k * c.control_period_s;
    // Truth, then what the sensors say.
    Measured now;
    now.state.position = frames::nedToEnu(m.positionNed());
    now.state.velocity = frames::nedToEnu(m.velocityNed());
    now.state.yaw = frames::yawNedToEnu(m.yaw());
    const double psi = m.yaw();
    yaw_unwrapped += std::remainder(psi - last_yaw, 2.0 * M_PI);
    last_yaw = psi;
    const Eigen::Vector3d vn = m.velocityNed();
    if (d.channel == Channel::kLat) {
      now.angle = m.roll();
      now.response = -std::sin(psi) * vn.x() + std::cos(psi) * vn.y();
    } else if (d.channel == Channel::kLon) {
      now.angle = -m.pitch();
      now.response = std::cos(psi) * vn.x() + std::sin(psi) * vn.y();
    } else if (d.channel == Channel::kCol) {
      now.response = vn.z();
    } else {
      now.response = yaw_unwrapped;
    }
    now.angle += c.angle_noise_rad * n01(rng);
    now.response += (d.channel == Channel::kPed ? c.yaw_noise_rad : c.velocity_noise_mps) * n01(rng);
    if (c.hold_on_measured) {
      for (int i = 0; i < 3; ++i) now.state.velocity[i] += c.velocity_noise_mps * n01(rng);
      now.state.yaw += c.yaw_noise_rad * n01(rng);
    }
    meas.push_back(now);
    while (static_cast<int>(meas.size()) > meas_ticks + 1) meas.pop_front();
    const Measured& seen = meas.front();
    const controller::VehicleState& s = c.hold_on_measured ? seen.state : now.state;
    model::StickInput u = ctl.compute(s, hold).u;
    const double e = ex.update(t, seen.state.position, seen.state.yaw);
    double* ch = d.channel == Channel::kLat ? &u.lat : d.channel == Channel::kLon ? &u.lon
                 : d.channel == Channel::kCol ? &u.col : &u.ped;
    *ch = std::max(-1.0, std::min(1.0, *ch + e));
    // Record: the stick commanded now, the (late) measurements.
    d.stick.push_back(*ch);
    if (horizontal) d.angle.push_back(seen.angle);
    d.response.push_back(seen.response);
    const Phase ph = ex.phase();
    const std::size_t i = d.stick.size() - 1;
    if (ph == Phase::kFit && last_phase != Phase::kFit) d.fit_begin = i;
    if (ph != Phase::kFit && last_phase == Phase::kFit) d.fit_end = i;
    if (ph == Phase::kValidation && last_phase != Phase::kValidation) d.val_begin = i;
    if (ph != Phase::kValidation && last_phase == Phase::kValidation) d.val_end = i;
    last_phase = ph;
    for (int j = 0; j < every; ++j) {
      if (v.drag_quadratic_per_m > 0.0) {
        Eigen::Vector3d vv = m.velocityNed();
        vv.z() = 0.0;
        m.setExternalAccelerationNed(-v.drag_quadratic_per_m * vv.norm() * vv);
      }
      fifo.push_back(u);
      const model::StickInput applied = fifo.front();
      fifo.pop_front();
      m.step(applied);
    }
  }
  const std::size_t n = d.stick.size();
  if (last_phase == Phase::kFit) d.fit_end = n;
  if (last_phase == Phase::kValidation) d.val_end = n;
  return d;
}

}  // namespace ident
}  // namespace uav_indoor_nav
