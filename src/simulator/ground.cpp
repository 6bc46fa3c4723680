#include "uav_indoor_nav/simulator/ground.h"

#include <algorithm>
#include <cmath>

namespace uav_indoor_nav {
namespace simulator {

bool inGroundContact(double height_up, const GroundConfig& g) { return !(height_up > g.contact_height_m); }

double groundEffectPa(double height_up, double collective, const GroundConfig& g) {
  if (collective <= g.rotors_idle_col || !(g.effect_scale_m > 0.0)) return 0.0;
  return g.effect_pa * std::exp(-std::max(0.0, height_up) / g.effect_scale_m);
}

}  // namespace simulator
}  // namespace uav_indoor_nav
