// A simulated airframe (config/vehicles/<name>.yaml): the paper's transfer-function structure
// per channel (H1 stick -> angle, H2 angle -> velocity, H4 yaw, H5 heave) with its own numbers,
// plus an actuator delay and quadratic drag. The controller is designed on ModelParams{} (the
// paper's fit); the simulator flies a VehicleParams, so the two may differ as a real airframe
// differs from its identified model. ROS-free.
#pragma once

#include <string>

#include "uav_indoor_nav/model/quadrotor_model.h"

namespace uav_indoor_nav {
namespace model {

struct VehicleParams {
  std::string name = "paper";
  ModelParams model;               // the transfer functions
  double actuator_delay_s = 0.0;   // [s] stick -> rotors (ESC + motor spin-up), 0..0.2
  double drag_quadratic_per_m = 0.0;  // [1/m] horizontal a = -c |v_air| v_air, 0..2
};

/// Reads a vehicle YAML: name, h1_num, h1_den (4th order), h2_gain, h2_pole_per_s, h4_gain,
/// h5_gain, h5_pole_per_s, actuator_delay_s, drag_quadratic_per_m (missing keys keep the
/// paper's values). Throws std::runtime_error with one line naming the file and the bad key.
VehicleParams readVehicle(const std::string& yaml_path);
/// Horizontal acceleration of the air on the airframe, NED [m/s^2] (z = 0): a draft of air
/// velocity w through the model's linear drag (H2's pole) and the quadratic drag of the air
/// speed, a = p2 w - c |v - w| (v - w); v the vehicle's velocity (NED), w the draft (NED).
Eigen::Vector3d airAccelerationNed(const VehicleParams& vehicle, const Eigen::Vector3d& velocity_ned,
                                   const Eigen::Vector3d& draft_ned);

}  // namespace model
}  // namespace uav_indoor_nav
