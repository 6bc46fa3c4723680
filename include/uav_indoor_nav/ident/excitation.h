// Excitation for identification flights (docs/identification.md), ROS-free.
// One channel at a time gets, on top of the hold controller's stick, a frequency sweep (or a
// PRBS) for the fit, then a PRBS held out for the time-domain check. The generator stops for
// good (and the vehicle just holds) when the vehicle leaves a box around where it started.
#pragma once

#include <Eigen/Dense>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

namespace uav_indoor_nav {
namespace ident {

/// The stick channels of the paper (ControlInput): lateral, longitudinal, collective, pedal.
enum class Channel { kLat, kLon, kCol, kPed };
const char* toString(Channel c);
/// "lat" | "lon" | "col" | "ped"; false if `name` is none of them.
bool parseChannel(const std::string& name, Channel& out);

enum class Phase { kWaiting, kFit, kValidation, kDone, kStopped };
const char* toString(Phase p);

struct ExcitationConfig {
  Channel channel = Channel::kLat;
  std::string kind = "sweep";     // fit signal: sweep | prbs
  double f_min_hz = 0.1;          // sweep start [Hz], (0, f_max_hz)
  double f_max_hz = 5.0;          // sweep end [Hz], <= 20
  double amplitude = 0.08;        // stick amplitude, (0, max_amplitude]
  double max_amplitude = 0.3;     // enforced limit of the excitation's stick, (0, 1]
  double fit_duration_s = 90.0;   // sweep (or PRBS) length [s], >= 5
  double validation_s = 20.0;     // held-out PRBS after it [s], >= 0
  double prbs_bit_s = 0.1;        // PRBS bit time [s], (0, 2]
  double fade_s = 2.0;            // amplitude ramp at the ends of the sweep [s], >= 0
  double settle_s = 2.0;          // hover this long in mission before exciting [s], >= 0
  double box_half_m = 2.5;        // stop if the vehicle is farther than this horizontally [m], > 0
  double box_half_height_m = 0.6; // or vertically [m], > 0
  double max_yaw_excursion_rad = 1.2;  // or yawed more than this from the start [rad], > 0
  std::uint32_t seed = 1;         // PRBS seed
  /// Empty if valid, else one line naming the first bad parameter.
  std::string validate() const;
};

/// The sweep of the fit: two periods at f_min (at most 30 % of the time), then CIFER's schedule
/// (more time at the low frequencies) w = w0 + K (w1 - w0), K = C2 (exp(C1 t' / T') - 1), C1 = 4,
/// C2 = 1 / (e^4 - 1), t' and T' counted from the end of the two periods.
double sweepSignal(const ExcitationConfig& c, double t);
/// Instantaneous sweep frequency [Hz] at t (for the docs and tests).
double sweepFrequencyHz(const ExcitationConfig& c, double t);

class Excitation {
 public:
  explicit Excitation(const ExcitationConfig& config);  // throws std::invalid_argument
  /// Starts at time t [s] with the vehicle at `position` [m] (any world frame) and `yaw` [rad].
  void start(double t, const Eigen::Vector3d& position, double yaw);
  /// The excitation stick to add on the channel at time t, given the vehicle's state; 0 when
  /// waiting, done or stopped. Times must not go backwards (an older t returns the last value).
  double update(double t, const Eigen::Vector3d& position, double yaw);
  Phase phase() const { return phase_; }
  bool started() const { return started_; }
  /// Why the excitation stopped (empty unless phase() == kStopped).
  const std::string& stopReason() const { return stop_reason_; }
  const ExcitationConfig& config() const { return c_; }
  /// Sim seconds from start to the end of the held-out part.
  double totalDuration() const { return c_.settle_s + c_.fit_duration_s + c_.validation_s; }

 private:
  double prbs(double t_local, double bit_s);

  ExcitationConfig c_;
  bool started_ = false;
  double t0_ = 0.0, last_t_ = -1e300, last_value_ = 0.0;
  Eigen::Vector3d p0_ = Eigen::Vector3d::Zero();
  double yaw0_ = 0.0;
  Phase phase_ = Phase::kWaiting;
  std::string stop_reason_;
  std::mt19937 rng_;
  long bit_index_ = -1;
  double bit_value_ = 1.0;
};

}  // namespace ident
}  // namespace uav_indoor_nav
