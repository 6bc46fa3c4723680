// Excitation for system identification (the paper's section III identified H1..H5 from flight
// records): an exponential frequency sweep and a PRBS, each a function of time from t = 0, to
// be added to the trim stick of one channel, and the box that stops an identification flight
// before it wanders off. ROS-free; times in seconds, amplitudes in stick units.
#pragma once

#include <Eigen/Core>

#include <string>
#include <vector>

namespace uav_indoor_nav {
namespace ident {

struct SweepConfig {
  double f0_hz = 0.1;        // start frequency, 0 < f0 < f1 [Hz]
  double f1_hz = 5.0;        // end frequency, f1 <= 50 [Hz]
  double amplitude = 0.2;    // peak value, (0, 1] (stick units)
  double duration_s = 90.0;  // (0, 3600] [s]
  double fade_s = 2.0;       // raised-cosine fade in and out, [0, duration / 2) [s]
  /// Empty when valid, else one line naming the bad parameter, its value and the allowed range.
  std::string check() const;
};

/// Exponential (logarithmic) chirp: the instantaneous frequency f(t) = f0 (f1/f0)^(t/T) spends
/// the same time in every octave; phase(t) = 2 pi f0 T (k^(t/T) - 1) / ln k, k = f1/f0.
class FrequencySweep {
 public:
  /// Throws std::invalid_argument with config.check()'s line when the config is bad.
  explicit FrequencySweep(const SweepConfig& config);
  /// A fade(t) sin(phase(t)); 0 outside [0, duration].
  double value(double t) const;
  /// Instantaneous frequency f(t) [Hz] (t clamped to [0, duration]).
  double frequency(double t) const;
  double duration() const { return c_.duration_s; }

 private:
  SweepConfig c_;
  double log_k_;  // ln(f1 / f0)
};

struct PrbsConfig {
  double bit_period_s = 0.05;  // time each level is held, (0, 10] [s]; flat power up to ~0.44 / bit period
  double amplitude = 0.1;      // the levels are +-amplitude, (0, 1] (stick units)
  double duration_s = 90.0;    // (0, 3600] [s]
  unsigned seed = 1;           // picks the register's start state (hashed), any value
  /// Empty when valid, else one line naming the bad parameter, its value and the allowed range.
  std::string check() const;
};

/// Maximum-length pseudo-random binary sequence from a 15-bit Fibonacci shift register
/// (x^15 + x^14 + 1, period 32767 bits), one bit per bit period.
class Prbs {
 public:
  /// Throws std::invalid_argument with config.check()'s line when the config is bad.
  explicit Prbs(const PrbsConfig& config);
  /// +-amplitude for t in [0, duration), else 0.
  double value(double t) const;
  double duration() const { return c_.duration_s; }

 private:
  PrbsConfig c_;
  std::vector<bool> bits_;
};

/// The space an identification flight may use: start position +- half sizes per axis (any one
/// frame, e.g. odom ENU). The flight side stops the excitation and hovers once outside().
class ExcursionBox {
 public:
  /// Throws std::invalid_argument unless start is finite and every half size is finite and > 0 [m].
  ExcursionBox(const Eigen::Vector3d& start_m, const Eigen::Vector3d& half_size_m);
  /// True when position is outside the box (on the boundary is inside) or not finite.
  bool outside(const Eigen::Vector3d& position_m) const;

 private:
  Eigen::Vector3d start_, half_;
};

}  // namespace ident
}  // namespace uav_indoor_nav
