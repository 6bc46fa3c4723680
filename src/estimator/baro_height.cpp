#include "uav_indoor_nav/estimator/baro_height.h"

#include <cmath>

namespace uav_indoor_nav {
namespace estimator {

namespace {
constexpr double kScale = 44307.0;   // [m] (paper eq. 13)
constexpr double kExponent = 0.1902;  // (paper eq. 13)
}  // namespace

double baroHeightNed(double pressure_pa, double p0_pa) {
  return -kScale * (1.0 - std::pow(pressure_pa / p0_pa, kExponent));  // eq. 13
}

double pressureAtHeightNed(double z_ned, double p0_pa) {
  return p0_pa * std::pow(1.0 + z_ned / kScale, 1.0 / kExponent);
}

void BaroReference::setP0(double p0_pa) {
  p0_ = p0_pa;
  fixed_ = true;
}

void BaroReference::restart() {
  fixed_ = false;
  count_ = 0;
  sum_ = 0.0;
}

void BaroReference::addSample(double pressure_pa) {
  if (fixed_ || count_ >= samples_) return;
  sum_ += pressure_pa;
  ++count_;
}

}  // namespace estimator
}  // namespace uav_indoor_nav
