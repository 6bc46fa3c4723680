#include "uav_indoor_nav/simulator/ground.h"

#include <algorithm>
#include <cmath>

namespace uav_indoor_nav {
namespace simulator {

bool inGroundContact(double height_up, const GroundConfig& g) { return !(height_up > g.contact_height_m); }

double groundEffectPa(double height_up, double collective, const GroundConfig& g) {
  if (collective <= g.rotors_idle_col || !(g.effect_height_m > 0.0) || height_up >= g.effect_height_m) return 0.0;
  const double r = 1.0 - std::max(0.0, height_up) / g.effect_height_m;
  return g.effect_pa * r * r;
}

}  // namespace simulator
}  // namespace uav_indoor_nav
