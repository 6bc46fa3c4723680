// Gain design for the outer-loop controller (paper IV-C, Table I) on an identified model: the
// gains F1..F5 that place the closed-loop poles at targets, their closed-loop poles and stability
// margins on the full model with an actuator delay, the refusal of fragile gains, and the gains
// file the controller loads. ROS-free.
//
// Channels and gains are the controller's (controller/outer_loop_controller.h): x/y (F1, F2) on
// position and velocity, z (F3, F4) on height and climb rate (up positive), yaw F5 on NED yaw;
// u = F x, so a loop's closed-loop matrix is A + B F (controller::DesignLoop).
//
// Pole placement: F is linear in the channel's gains and a target s is a closed-loop pole iff
// F (sI - A)^-1 B = 1 (determinant lemma), one complex equation per target. With as many targets
// as gains (x/y and z two, yaw one) they are placed exactly by a linear solve.
//   DesignModel::kPaper: H3 (x/y), H5, H4, as the paper designed Table I: every pole is placed.
//   DesignModel::kFull:  H1*H2 (x/y, 6 states), H5, H4. The targets are the dominant poles: they
//     are placed, H1's four poles (x/y) and the delay's Pade poles follow where the feedback
//     moves them; analyzeGains() reports them and checkGains() refuses an unstable result.
// With more targets than gains (the full-model default for x/y: the three slow poles Table I gives
// on the paper's full model) no gains place them all: the design takes the gains whose closed loop
// comes nearest (sum over the targets of the squared distance to the nearest closed-loop pole,
// relative to the target's magnitude) among those whose loop is stable with margins of at least
// kDesignGainMarginDb / kDesignPhaseMarginDeg on the full model with the delay (a grid over
// log |f| with the signs of Table I's gains, then a pattern search). The same search replaces an
// exact full-model placement whose gains checkGains() would refuse (light's z: 5.7 dB).
// An actuator delay (delay_s) sits in front of the plant input in either model: for poles as its
// (3,3) Pade approximant, for the margins exactly (e^{-j w delay}).
#pragma once

#include <complex>
#include <string>
#include <vector>

#include "uav_indoor_nav/controller/outer_loop_controller.h"
#include "uav_indoor_nav/model/quadrotor_model.h"

namespace uav_indoor_nav {
namespace ident {

enum class Channel { kHorizontal, kHeave, kYaw };
/// "x/y", "z", "yaw".
const char* toString(Channel c);

/// The loops the targets are placed on (see above).
enum class DesignModel {
  kPaper,  // H3, H5, H4: the paper's design models
  kFull,   // H1*H2, H5, H4: the identified model as the simulator flies it
};

/// Closed-loop pole targets [1/s], conjugate pairs complete: at least as many as the channel has
/// gains (two for x/y and z, one for yaw). Defaults: the poles Table I gives on the design models
/// (docs/DESIGN.md); fullModelTargets() for the full model.
struct DesignTargets {
  std::vector<std::complex<double>> horizontal{-1.280, -1.273};
  std::vector<std::complex<double>> heave{{-0.660, 0.494}, {-0.660, -0.494}};
  std::vector<std::complex<double>> yaw{-1.667};
  /// Per channel (x/y, z, yaw): a full-model exact placement that checkGains() would refuse is
  /// replaced by the nearest gains within the design margins (true), or kept, to be refused (false:
  /// what the commands do for targets the user chose).
  bool fallback[3] = {true, true, true};
};

/// The targets the full-model design takes by default: x/y the three slowest closed-loop poles of
/// Table I on the paper's full model (-0.849, -1.029 +- 2.434i; its H1 poles stay near H1's),
/// z and yaw as DesignTargets{} (their full models are their design models).
DesignTargets fullModelTargets();

/// Sum over targets of (|t - nearest pole| / |t|)^2: 0 when every target is a pole.
double poleMismatch(const Eigen::VectorXcd& poles, const std::vector<std::complex<double>>& targets);

/// The two poles of s^2 + 2 zeta w s + w^2: w the bandwidth (natural frequency) [rad/s] > 0,
/// zeta the damping ratio > 0 (a real pair from zeta >= 1). Yaw's one pole is {-w}.
std::vector<std::complex<double>> polePair(double bandwidth, double damping);

/// Gains placing `targets` on the loops of `on` built from `model` (its H1, H2, H4, H5) with the
/// actuator delay `delay_s` [s] >= 0; more targets than gains: the nearest gains within the design
/// margins (above), or, if no stable gains meet them, the nearest stable ones (checkGains() then
/// names the margin that fails). Throws std::invalid_argument for too few targets or an incomplete
/// conjugate pair. The result may be non-finite (a target on an open-loop pole): checkGains()
/// refuses it.
controller::Gains designGains(const model::ModelParams& model, const DesignTargets& targets = {},
                              DesignModel on = DesignModel::kPaper, double delay_s = 0.0);

/// Exact placement only, as many targets as gains, whatever the margins (designGains without its
/// fallbacks). Throws std::invalid_argument like designGains, also for more targets than gains.
controller::Gains placePoles(const model::ModelParams& model, const DesignTargets& targets,
                             DesignModel on = DesignModel::kPaper, double delay_s = 0.0);

/// Closed-loop poles of one channel under `gains` on `on`'s loop, with the delay's Pade poles.
Eigen::VectorXcd closedLoopPoles(Channel c, const controller::Gains& gains, const model::ModelParams& model,
                                 DesignModel on = DesignModel::kPaper, double delay_s = 0.0);

/// Loop transfer T(jw) = -F (jwI - A)^-1 B e^{-jw delay} of one channel on the full model, broken
/// at the plant input (negative-feedback sign: the closed loop is 1 + T = 0); w [rad/s].
std::complex<double> loopResponse(Channel c, const controller::Gains& gains, const model::ModelParams& model,
                                  double delay_s, double omega);

/// Stability margins of one loop from its exact frequency response, crossovers searched over
/// 1e-3..1e3 rad/s (400 points a decade, refined by bisection). With several crossovers, the one
/// nearest instability: the gain margin closest to 0 dB (negative: a gain DEcrease of that much
/// destabilises), the phase margin smallest in magnitude. None: +inf and crossover NaN.
struct Margins {
  double gain_margin_db;         // -20 log10 |T| where T is real negative
  double phase_crossover_rad_s;  // where the gain margin is taken
  double phase_margin_deg;       // 180 + arg T, in (-180, 180], where |T| = 1
  double gain_crossover_rad_s;   // where the phase margin is taken
};
Margins loopMargins(Channel c, const controller::Gains& gains, const model::ModelParams& model,
                    double delay_s = 0.0);

struct ChannelAnalysis {
  Channel channel;
  Eigen::VectorXcd poles;  // closed loop on the full model with the delay (empty: gains not finite)
  Margins margins;
};

/// Gains analysed on the full identified model with the actuator delay.
struct GainAnalysis {
  controller::Gains gains;
  double delay_s = 0.0;
  std::vector<ChannelAnalysis> channels;  // x/y, z, yaw
};
GainAnalysis analyzeGains(const controller::Gains& gains, const model::ModelParams& model,
                          double delay_s = 0.0);

/// Refusal thresholds, and the gains' range in cfg/Controller.cfg (dynamic_reconfigure clamps
/// a loaded value outside it without a word).
constexpr double kMinGainMarginDb = 6.0;
constexpr double kMinPhaseMarginDeg = 35.0;
constexpr double kGainLimit = 5.0;
/// What the nearest-poles design keeps (a cushion over the refusal thresholds, for the model's
/// identification error).
constexpr double kDesignGainMarginDb = 6.5;
constexpr double kDesignPhaseMarginDeg = 36.0;

/// ok, with a one-line summary of the margins; or refused, with one line naming the channel and
/// what failed, checked per channel in this order: gains finite, within +-kGainLimit, closed
/// loop stable, |gain margin| >= 6 dB, phase margin >= 35 deg.
struct GainCheck {
  bool ok = false;
  std::string message;
};
GainCheck checkGains(const GainAnalysis& analysis);

/// The gains file for the controller nodelet: keys f1..f5, its dynamic_reconfigure parameters
/// (cfg/Controller.cfg), in fixed point, after comments with the delay, margins and poles, e.g.
///   #   x/y: gain margin 16.99 dB at 5.144 rad/s, phase margin 51.9 deg at 1.113 rad/s; poles ...
///   f1: -0.08749511
///   ...
///   f5: -0.53569473
/// Loaded into the node's private namespace before it starts (`<rosparam command="load"
/// file="$(arg controller_gains)"/>` inside its <node>), the reconfigure server starts from them.
/// Throws std::invalid_argument with checkGains()'s line if the gains are refused.
std::string gainsYaml(const GainAnalysis& analysis);

}  // namespace ident
}  // namespace uav_indoor_nav
