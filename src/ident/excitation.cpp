#include "uav_indoor_nav/ident/excitation.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>

namespace uav_indoor_nav {
namespace ident {

namespace {
// "" when lo < v <= hi, else "<name> = v outside (lo, hi]".
std::string inRange(const char* name, double v, double lo, double hi) {
  if (std::isfinite(v) && v > lo && v <= hi) return "";
  return std::string(name) + " = " + std::to_string(v) + " outside (" + std::to_string(lo) + ", " +
         std::to_string(hi) + "]";
}
}  // namespace

std::string SweepConfig::check() const {
  for (const std::string& e : {inRange("f1_hz", f1_hz, 0.0, 50.0), inRange("amplitude", amplitude, 0.0, 1.0),
                               inRange("duration_s", duration_s, 0.0, 3600.0)})
    if (!e.empty()) return e;
  if (!(f0_hz > 0.0 && f0_hz < f1_hz))
    return "f0_hz = " + std::to_string(f0_hz) + " outside (0, f1_hz = " + std::to_string(f1_hz) + ")";
  if (!(fade_s >= 0.0 && fade_s < 0.5 * duration_s))
    return "fade_s = " + std::to_string(fade_s) +
           " outside [0, duration_s / 2 = " + std::to_string(0.5 * duration_s) + ")";
  return "";
}

FrequencySweep::FrequencySweep(const SweepConfig& config) : c_(config) {
  const std::string e = c_.check();
  if (!e.empty()) throw std::invalid_argument("FrequencySweep: " + e);
  log_k_ = std::log(c_.f1_hz / c_.f0_hz);
}

double FrequencySweep::frequency(double t) const {
  return c_.f0_hz * std::exp(log_k_ * std::clamp(t, 0.0, c_.duration_s) / c_.duration_s);
}

double FrequencySweep::value(double t) const {
  if (!(t >= 0.0 && t <= c_.duration_s)) return 0.0;
  const double T = c_.duration_s;
  const double phase = 2.0 * M_PI * c_.f0_hz * T / log_k_ * std::expm1(log_k_ * t / T);
  // Raised-cosine fade: 0 at both ends, 1 from fade_s to T - fade_s.
  const double edge = std::min(t, T - t);
  const double fade =
      (c_.fade_s > 0.0 && edge < c_.fade_s) ? 0.5 * (1.0 - std::cos(M_PI * edge / c_.fade_s)) : 1.0;
  return c_.amplitude * fade * std::sin(phase);
}

std::string PrbsConfig::check() const {
  for (const std::string& e :
       {inRange("bit_period_s", bit_period_s, 0.0, 10.0), inRange("amplitude", amplitude, 0.0, 1.0),
        inRange("duration_s", duration_s, 0.0, 3600.0)})
    if (!e.empty()) return e;
  return "";
}

Prbs::Prbs(const PrbsConfig& config) : c_(config) {
  const std::string e = c_.check();
  if (!e.empty()) throw std::invalid_argument("Prbs: " + e);
  // Start state: the seed through murmur3's finaliser, so neighbouring seeds start far apart on
  // the cycle and none starts on a sparse state (from which a trinomial register emits long
  // runs of zeros).
  uint32_t h = c_.seed + 0x9e3779b9u;
  h = (h ^ (h >> 16)) * 0x85ebca6bu;
  h = (h ^ (h >> 13)) * 0xc2b2ae35u;
  unsigned state = (h ^ (h >> 16)) % 0x7fffu + 1u;  // 15 bits, never 0
  const auto n = static_cast<size_t>(std::ceil(c_.duration_s / c_.bit_period_s));
  bits_.resize(n);
  for (size_t i = 0; i < n; ++i) {
    const unsigned bit = ((state >> 14) ^ (state >> 13)) & 1u;  // taps 15 and 14
    state = ((state << 1) | bit) & 0x7fffu;
    bits_[i] = bit != 0u;
  }
}

double Prbs::value(double t) const {
  if (!(t >= 0.0 && t < c_.duration_s)) return 0.0;
  const auto i = std::min(static_cast<size_t>(t / c_.bit_period_s), bits_.size() - 1);
  return bits_[i] ? c_.amplitude : -c_.amplitude;
}

ExcursionBox::ExcursionBox(const Eigen::Vector3d& start_m, const Eigen::Vector3d& half_size_m)
    : start_(start_m), half_(half_size_m) {
  if (!start_.allFinite()) throw std::invalid_argument("ExcursionBox: start position is not finite");
  for (int i = 0; i < 3; ++i)
    if (!(std::isfinite(half_[i]) && half_[i] > 0.0))
      throw std::invalid_argument("ExcursionBox: half size " + std::to_string(i) + " = " +
                                  std::to_string(half_[i]) + " m must be finite and > 0");
}

bool ExcursionBox::outside(const Eigen::Vector3d& position_m) const {
  for (int i = 0; i < 3; ++i)
    if (!(std::abs(position_m[i] - start_[i]) <= half_[i])) return true;  // NaN: outside
  return false;
}

}  // namespace ident
}  // namespace uav_indoor_nav
