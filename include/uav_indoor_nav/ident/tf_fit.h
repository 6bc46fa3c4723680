// Continuous transfer functions of the paper's structures (section III) fitted to a measured
// frequency response with Ceres, with 95 % intervals, and the time-domain check (VAF) on
// held-out data. ROS-free; errors are a one-line `error` in the result, nothing throws.
//
// The fit minimises sum_i W_i |ln H_model(j w_i) - ln H_meas(j w_i)|^2 over the points with
// coherence gamma^2 >= min_coherence: the complex log error, log-magnitude [neper] and wrapped
// phase [rad] with equal weight (1 dB ~ 6.6 deg). It treats a 0.01 and a 1 rad magnitude alike,
// which a 4th-order response over two decades (80 dB/decade roll-off) needs, and a lightly
// damped pair does not dominate it. W = gamma^2 / (1 - gamma^2) clipped to max_weight: the
// inverse variance of ln|H| from Welch averaging, up to a constant.
#pragma once

#include <complex>
#include <limits>
#include <string>
#include <vector>

#include "uav_indoor_nav/ident/frequency_response.h"
#include "uav_indoor_nav/model/state_space.h"

namespace uav_indoor_nav {
namespace ident {

/// The structures of the paper's models (model::ModelParams).
enum class TfStructure {
  kFirstOrder,   // K / (s + a): H2 angle -> velocity, H5 collective -> down velocity (K < 0)
  kIntegrator,   // K / s: H4 yaw stick -> yaw; K is the yaw-rate gain (ModelParams::h4_gain)
  kFourthOrder,  // K / ((s^2 + 2 zeta wn s + wn^2)(s + p_slow)(s + p_fast)): H1 stick -> angle
};
const char* toString(TfStructure s);

struct FitConfig {
  TfStructure structure = TfStructure::kFourthOrder;
  // Also fit a pure delay exp(-s tau), tau in [0, 0.2] s (an actuator delay). Without it the
  // poles absorb a delay: airframe_a's 15 ms moved H1's real poles by 40-50 % and zeta by 16 %
  // (wn and the DC gain stayed within 0.5 %, the VAF at 98 %).
  bool fit_delay = false;
  // u is a command held between samples (zero-order hold, as the stick is): the fit models the
  // sampled response of the hold into H(s) (half a sample of delay, and the aliases, which are
  // (wT)^2 / 12 on a first order: 0.8 % at fs / 20), and simulate() holds u. false: u is a
  // sampled continuous signal (e.g. the angle into H2), compared with H(jw) itself.
  bool input_held = true;
  double min_coherence = 0.6;  // points with gamma^2 below are unused, [0, 1)
  double max_weight = 50.0;    // clip of gamma^2 / (1 - gamma^2), > 0
  /// Empty when valid, else one line naming the bad parameter, its value and the allowed range.
  std::string check() const;
};

/// A fitted value with its 95 % interval: 1.96 sigma of the Ceres covariance, scaled by the
/// residual variance and by points / independent points (log-spaced points closer than two
/// resolution cells have correlated errors), mapped through exp for the log-parametrised
/// positive quantities (so asymmetric). It covers the noise, not the spectral estimate's own
/// bias (a few 0.1 %); NaN when the covariance is rank deficient.
struct Estimate {
  double value = std::numeric_limits<double>::quiet_NaN();
  double lo95 = std::numeric_limits<double>::quiet_NaN();
  double hi95 = std::numeric_limits<double>::quiet_NaN();
};

/// A fit. Only the estimates of the structure are set (the others stay NaN); poles are at
/// -pole, -slow_pole, -fast_pole and the pair -zeta wn +- j wn sqrt(1 - zeta^2).
struct TfFit {
  TfStructure structure = TfStructure::kFourthOrder;
  Estimate gain;               // K (units of output per input, times [1/s^order])
  Estimate pole;               // a, first order [1/s]
  Estimate natural_frequency;  // wn of the complex pair [rad/s]
  Estimate damping;            // zeta of the complex pair (> 1: two real poles)
  Estimate slow_pole;          // the smaller real pole [1/s] (fourth order)
  Estimate fast_pole;          // the larger real pole [1/s]
  Estimate delay;              // tau [s]; value 0 when not fitted
  double dc_gain = std::numeric_limits<double>::quiet_NaN();  // H(0); integrator: K (s H at 0)
  // dc_gain with its 95 % interval: ln|H(0)| is linear in the log parameters (ln K - ln a, or
  // ln K - 2 ln wn - ln p1 - ln p2), its variance from the full covariance (correlations in).
  Estimate dc;
  double cost = std::numeric_limits<double>::quiet_NaN();     // 0.5 sum W |log error|^2 at the optimum
  int points = 0;                                             // frequencies used (gamma^2 >= min_coherence)
  double sample_rate_hz = 0.0;                                // of the data, for simulate()
  bool input_held = true;
  std::string error;  // "" when ok
  bool ok() const { return error.empty(); }
  /// K / den(s) (the delay is separate), for model::toStateSpace.
  model::TransferFunction transferFunction() const;
  std::vector<std::complex<double>> poles() const;
};

/// Fits config.structure to fr. Log-parametrised (ln K with the sign of K a second start,
/// ln a, ln wn, ln zeta, ln p), so poles stay in the left half plane and gains keep their sign.
/// Starts: Levy's linear least squares on den(jw) H = K (exact for exact data), and for the
/// fourth order two shapes scaled by the -3 dB frequency; the lowest cost wins. Errors: bad
/// config, fr has an error, or fewer than max(3, 2 x parameters) coherent points.
TfFit fitTransferFunction(const FrequencyResponse& fr, const FitConfig& config);

/// Four poles named as the fourth-order fit names them: one stable complex pair (natural frequency
/// wn [rad/s], damping zeta) and two stable real poles as rates slow <= fast [1/s]. False (out
/// untouched) unless the poles are exactly that.
struct FourthOrderPoles {
  double wn = 0.0, zeta = 0.0, slow = 0.0, fast = 0.0;
};
bool splitFourthOrderPoles(const Eigen::VectorXcd& poles, FourthOrderPoles* out);

/// y[k] of tf with delay_s [s] driven by u sampled at sample_rate_hz, from rest (u = 0 before
/// the record). Exact ZOH discretisation (model::discretizeZoh); each step holds the mean of
/// the delayed input over it: u at k - delay fs when input_held, else at k + 1/2 - delay fs
/// (linear interpolation). Throws std::invalid_argument for an improper tf.
std::vector<double> simulate(const model::TransferFunction& tf, double delay_s, const std::vector<double>& u,
                             double sample_rate_hz, bool input_held);
/// The fitted model on u (same sample rate as the fit's data); empty when !fit.ok().
std::vector<double> simulate(const TfFit& fit, const std::vector<double>& u);

/// Variance accounted for, VAF = (1 - var(y - y_hat) / var(y)) x 100 [%]; NaN when the sizes
/// differ, are below 2, or y is constant.
double varianceAccountedFor(const std::vector<double>& y, const std::vector<double>& y_hat);

}  // namespace ident
}  // namespace uav_indoor_nav
