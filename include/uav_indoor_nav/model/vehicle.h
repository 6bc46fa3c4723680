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

}  // namespace model
}  // namespace uav_indoor_nav
