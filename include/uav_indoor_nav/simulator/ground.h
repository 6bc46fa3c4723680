// The floor as the vehicle meets it, ROS-free: ground contact (the body cannot sink below
// the floor; standing on it, it is level and at rest) and the barometer's ground effect (rotor
// wash raises the static pressure near the floor, so the baro reads low there).
#pragma once

namespace uav_indoor_nav {
namespace simulator {

struct GroundConfig {
  double contact_height_m = 0.1;  // body centre above the floor when standing on it (legs)
  double effect_pa = 3.0;         // extra static pressure at the floor with the rotors turning
  double effect_height_m = 0.8;   // it decays as (1 - height / this)^2, none above (~ a rotor span)
  double rotors_idle_col = -0.95; // collective at or below this: rotors idle, no ground effect
};

/// True if the body centre at `height_up` [m] is at or below its standing height.
bool inGroundContact(double height_up, const GroundConfig& g);
/// Extra pressure [Pa] the barometer reads at `height_up` [m] (0 with the rotors idle).
double groundEffectPa(double height_up, double collective, const GroundConfig& g);

}  // namespace simulator
}  // namespace uav_indoor_nav
