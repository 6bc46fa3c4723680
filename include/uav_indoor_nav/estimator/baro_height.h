// Barometer height (paper eq. 13) and the reference pressure P0 taken at rest before take-off.
// ROS-free.
#pragma once

#include <cstddef>

namespace uav_indoor_nav {
namespace estimator {

/// Paper eq. 13: z = -44307 [1 - (P/P0)^0.1902], NED z [m] (negative above the P0 level).
/// pressure_pa, p0_pa: static pressure and reference pressure [Pa], both > 0.
double baroHeightNed(double pressure_pa, double p0_pa);

/// Inverse of eq. 13: the pressure [Pa] at NED z [m] given P0 (used by simulated logs and tests).
double pressureAtHeightNed(double z_ned, double p0_pa);

/// P0 as the mean of the first `samples` pressures at rest (or fixed by the user).
/// Until `samples` pressures have been seen, p0() is the running mean so far.
class BaroReference {
 public:
  explicit BaroReference(std::size_t samples = 25) : samples_(samples == 0 ? 1 : samples) {}
  /// Fixes P0 [Pa] (> 0); no averaging afterwards.
  void setP0(double p0_pa);
  /// Starts averaging again from the next sample (e.g. on the ground before take-off).
  void restart();
  /// Offers one pressure [Pa]; used for the mean only while still calibrating.
  void addSample(double pressure_pa);
  bool valid() const { return count_ > 0 || fixed_; }
  bool calibrated() const { return fixed_ || count_ >= samples_; }
  double p0() const { return fixed_ ? p0_ : (count_ > 0 ? sum_ / static_cast<double>(count_) : 0.0); }

 private:
  std::size_t samples_;
  std::size_t count_ = 0;
  double sum_ = 0.0;
  double p0_ = 0.0;
  bool fixed_ = false;
};

}  // namespace estimator
}  // namespace uav_indoor_nav
