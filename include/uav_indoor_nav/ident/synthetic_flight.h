// An identification flight on the exact model, without ROS or sensors (tests, quick figures):
// the vehicle (model::QuadrotorModel with the vehicle file's numbers, actuator delay and
// quadratic drag) holds its start under the outer-loop controller while one channel gets the
// excitation; the recorded signals may get white noise and a measurement delay. ROS-free.
#pragma once

#include <cstdint>

#include "uav_indoor_nav/controller/outer_loop_controller.h"
#include "uav_indoor_nav/ident/excitation.h"
#include "uav_indoor_nav/ident/identification.h"
#include "uav_indoor_nav/model/vehicle.h"

namespace uav_indoor_nav {
namespace ident {

struct SyntheticFlightConfig {
  model::VehicleParams vehicle;
  ExcitationConfig excitation;
  controller::Gains hold_gains;       // the hold controller (Table I by default)
  double control_period_s = 0.02;     // controller and recording step [s]
  double physics_dt_s = 0.001;        // [s]
  double angle_noise_rad = 0.0;       // white noise on the recorded angle [rad]
  double velocity_noise_mps = 0.0;    // on the recorded velocity [m/s]
  double yaw_noise_rad = 0.0;         // on the recorded yaw [rad]
  double measurement_delay_s = 0.0;   // recorded state this late (sensor latency) [s]
  bool hold_on_measured = true;       // the hold controller sees the noisy, late state
  std::uint32_t seed = 1;
};

/// Flies the excitation from start to end; the fit and held-out parts are marked.
ChannelData syntheticIdentificationFlight(const SyntheticFlightConfig& c);

}  // namespace ident
}  // namespace uav_indoor_nav
