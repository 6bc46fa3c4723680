// The flight side of an identification flight (the paper's identification step, issue 14): from
// a steady hover, one stick channel at a time gets a frequency sweep and then a PRBS ADDED to the
// controller's stick (the controller keeps its position hold on every channel; the offline
// `identify` tool uses the excitation as instrument variable, so the closed loop does no harm).
// It enforces the amplitude limits (each excitation <= max_amplitude, the sum saturated to
// [-1, 1]) and an excursion box around the start plus a tilt limit: leaving either aborts the
// session for good (excitation zero; the position hold brings the vehicle back).
//
// Phases and the status line of each (exactly these strings, published on ident/status):
//   hold                waiting: ready (the flight manager in mission) for start_settle_s and
//                       |velocity| <= max_hover_speed_mps
//   settle <ch>         before and after <ch>'s excitation: at least settle_s, then until
//                       |velocity| <= max_hover_speed_mps (abort after settle_timeout_s)
//   sweep <ch>          FrequencySweep on <ch> (the offline tool fits on it)
//   prbs <ch>           Prbs on <ch> (held-out data for the tool's check)
//   done                every channel flown; no more excitation
//   aborted: <reason>   box (...), tilt (...), state not finite, settle timeout (...), time went
//                       back, or what abort() was given; no more excitation
// <ch> is lat | lon | col | ped. ROS-free; times in seconds (any clock, e.g. sim time),
// positions in one world frame (odom ENU), sticks in ControlInput units.
#pragma once

#include <Eigen/Core>

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "uav_indoor_nav/ident/excitation.h"
#include "uav_indoor_nav/ident/stick_channel.h"

namespace uav_indoor_nav {
namespace ident {

using Sticks = std::array<double, kStickChannels>;  // lat, lon, col, ped [-1, 1]

/// One channel's excitation: the sweep, then the PRBS (each from its own t = 0).
struct ChannelPlan {
  SweepConfig sweep;
  PrbsConfig prbs;
};

/// Defaults chosen on the paper's models in closed loop with the Table I gains (docs/identify.md):
/// lat/lon 0.1-5 Hz at 0.1 (the hold keeps the position within ~0.3 m and the tilt under ~6 deg
/// on 'paper'; 'light' resonates at 0.7 Hz: 0.12 gave 24.5 deg there, 0.1 ~20, under the 25 deg limit),
/// col 0.2-3 Hz at 0.08 (z moves ~3 m per stick unit at 0.2 Hz: ~0.25 m in a 0.5 m box), ped
/// 0.1-5 Hz at 0.12 (yaw within ~14 deg). Sweeps 80 s, PRBS 25 s (0.05 s bits; col 0.1 s).
ChannelPlan defaultPlan(StickChannel c);

struct SessionConfig {
  std::vector<StickChannel> channels{StickChannel::kLat, StickChannel::kLon, StickChannel::kCol,
                                     StickChannel::kPed};  // flown in this order, 1..8 entries
  std::array<ChannelPlan, kStickChannels> plan{defaultPlan(StickChannel::kLat), defaultPlan(StickChannel::kLon),
                                               defaultPlan(StickChannel::kCol), defaultPlan(StickChannel::kPed)};
  double start_settle_s = 5.0;       // ready and steady this long before the first channel, [0, 600] [s]
  double settle_s = 5.0;             // settle before and after each channel, at least, [0, 60] [s]
  double settle_timeout_s = 30.0;    // a settle still moving after this aborts, [settle_s, 600] [s]
  double max_hover_speed_mps = 0.2;  // |velocity| counted as steady, (0, 2] [m/s]
  double max_amplitude = 0.3;        // cap on |excitation| of any channel, (0, 1] (stick units)
  double box_horizontal_m = 1.5;     // excursion box half size in x and y, (0, 50] [m]
  double box_vertical_m = 0.5;       // excursion box half size in z, (0, 10] [m]
  double max_tilt_deg = 25.0;        // roll/pitch tilt limit, (0, 80] [deg]
  double max_channel_s = 120.0;      // 2 settle_s + sweep + PRBS of a channel must fit, (0, 3600] [s]
  // Tilt governor: while the tilt is above soft_tilt_fraction x max_tilt_deg the excitation is
  // scaled down (by (soft / tilt) per 0.1 s, not below min_excitation_gain), and back up to 1
  // with the time constant excitation_recover_s once it is below: a resonance the plan did not
  // foresee is flown through at a smaller amplitude instead of aborting on the tilt limit. The
  // scaled excitation is the one published (the fit's instrument). soft_tilt_fraction 1: off.
  double soft_tilt_fraction = 0.7;   // (0, 1]
  double min_excitation_gain = 0.2;  // [0, 1]
  double excitation_recover_s = 5.0; // (0, 600] [s]
  /// Empty when valid, else one line naming the bad parameter (e.g. "col.sweep.amplitude"), its
  /// value and the allowed range.
  std::string check() const;
  /// Sim seconds from the first ready sample to done when every settle takes settle_s.
  double plannedDuration() const;
};

/// What the session is given at each stick message.
struct SessionSample {
  double t = 0.0;                                      // [s]
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // [m] world
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  // [m/s] world
  double tilt_rad = 0.0;                               // angle between body z and world z [rad]
  bool ready = true;                                   // e.g. the flight manager is in mission
};

struct SessionStep {
  Sticks sticks{};       // to send: stick + excitation, each saturated to [-1, 1]
  Sticks excitation{};   // the injected part: the active channel's excitation, others 0
  bool status_changed = false;  // status() differs from the one before this step
  bool saturated = false;       // the sum was clipped to [-1, 1]
  bool stick_not_finite = false;  // the stick had a NaN/inf: passed through unchanged, no excitation
  double excitation_gain = 1.0;   // the tilt governor's scale on the excitation (sweep and PRBS; else 1)
};

enum class Phase { kHold, kSettleBefore, kSweep, kPrbs, kSettleAfter, kDone, kAborted };

class IdentifySession {
 public:
  /// Throws std::invalid_argument with config.check()'s line when the config is bad.
  explicit IdentifySession(const SessionConfig& config);

  /// One stick message: advance the phases to sample.t, check the limits, add the excitation.
  SessionStep step(const SessionSample& sample, const Sticks& stick);
  /// Stops the session for good (status "aborted: <reason>"); no-op once done or aborted.
  /// True when the status changed.
  bool abort(const std::string& reason);

  Phase phase() const { return phase_; }
  /// The channel being flown (meaningful in settle/sweep/prbs).
  StickChannel channel() const;
  /// The status line (see the file comment).
  std::string status() const;
  bool finished() const { return phase_ == Phase::kDone || phase_ == Phase::kAborted; }
  /// The box centre (the position when the first settle began); valid once out of hold.
  const Eigen::Vector3d& start() const { return start_; }
  const SessionConfig& config() const { return c_; }
  /// The smallest tilt-governor gain of the channel being flown (1: never scaled).
  double minExcitationGain() const { return min_gain_; }

 private:
  void enter(Phase p, double t0);
  void nextChannelOrDone(double t0);
  bool checkLimits(const SessionSample& s);  // false: aborted

  SessionConfig c_;
  Phase phase_ = Phase::kHold;
  size_t index_ = 0;          // into c_.channels
  double phase_t0_ = 0.0;     // when the current phase began [s]
  double ready_since_ = -1.0; // hold: first ready sample of the current ready stretch, < 0 none
  double last_t_ = 0.0;
  bool have_t_ = false;
  std::string reason_;
  Eigen::Vector3d start_ = Eigen::Vector3d::Zero();
  std::unique_ptr<ExcursionBox> box_;
  std::unique_ptr<FrequencySweep> sweep_;
  std::unique_ptr<Prbs> prbs_;
  double gain_ = 1.0, min_gain_ = 1.0;  // tilt governor: now, and the channel's smallest
};

}  // namespace ident
}  // namespace uav_indoor_nav
