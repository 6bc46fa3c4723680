// Fits of the paper's model structures to a frequency response, with Ceres (ROS-free):
//   fourth order (H1, stick -> angle): g wn^2 a b / ((s^2 + 2 zeta wn s + wn^2)(s + a)(s + b)) e^{-s tau}
//   first order (H2 angle -> velocity, H5 collective -> down velocity): k / (s + p) e^{-s tau}
//   integrator (H4, yaw stick -> yaw): k / s e^{-s tau}
// The cost is the log-ratio of fit and data, ln|H_fit/H| and the phase difference, each weighted
// by the coherence's variance of the estimate, var = (1 - coherence^2) / (2 n coherence^2), so the
// parameters' covariance (Ceres) gives confidence intervals. Points under min_coherence are left out.
// Then a time-domain check on held-out data: variance accounted for (VAF).
#pragma once

#include <string>
#include <vector>

#include "uav_indoor_nav/ident/frequency_response.h"
#include "uav_indoor_nav/model/state_space.h"

namespace uav_indoor_nav {
namespace ident {

enum class Structure { kFourthOrder, kFirstOrder, kIntegrator };
const char* toString(Structure s);

struct FitConfig {
  Structure structure = Structure::kFirstOrder;
  bool fit_delay = true;           // fit a pure delay tau in [0, max_delay_s]
  double max_delay_s = 0.3;
  double min_coherence = 0.6;      // coherence^2 below this: the point is not used
  int min_points = 8;              // fewer usable points: the fit is refused
  /// Start values (the paper's model): fourth order {g, wn, zeta, a, b}, first order {k, p},
  /// integrator {k}; the delay starts at 0.02 s. Empty: the paper's H1 / H2 / H4.
  std::vector<double> initial;
};

struct FitResult {
  bool ok = false;
  std::string error;                 // one line when !ok
  Structure structure = Structure::kFirstOrder;
  std::vector<std::string> names;    // parameter names (g, wn, zeta, a, b | k, p | k) + tau
  std::vector<double> values;        // fitted values
  std::vector<double> ci95;          // +- half-width of the 95 % interval (NaN if unknown)
  double delay_s = 0.0;
  model::TransferFunction tf;        // without the delay
  double dc_gain = 0.0, dc_gain_ci95 = 0.0;  // H(0) (infinite for the integrator: its k)
  int points_used = 0;
  double cost = 0.0;                 // Ceres' final cost (0.5 sum r^2)
  double mean_coherence = 0.0;       // over the points used
  bool time_domain = false;          // refined in the time domain (refineInTimeDomain)
  double max_pole_rad_s = 0.0;       // fourth order: frequencies kept below this (3 x the band's top)
  /// Value and interval of the named parameter (NaN if absent).
  double value(const std::string& name) const;
  double interval(const std::string& name) const;
};

FitResult fitTransferFunction(const FrequencyResponse& frf, const FitConfig& config);

/// Fitted (or any) model with a delay at w [rad/s].
std::complex<double> evaluateWithDelay(const model::TransferFunction& tf, double delay_s, double w);

/// Time-domain check: the model (tf, delay) driven by r.u is compared with r.y over samples
/// [begin, end). The model starts from rest at sample 0; its initial state at `begin` and a
/// constant input offset (trim, sensor bias) are estimated by least squares on the compared
/// samples; no model parameter is touched. Returns 100 (1 - var(y - y_model) / var(y)) [%].
/// Refines a frequency-domain fit in the time domain (output error over the whole record r,
/// with the same initial-state and offset projection as the VAF), with Ceres from the fit's
/// values: the frequency-response estimate's window errors at the band's ends go; the intervals
/// then come from the output error's Jacobian and residual variance (optimistic when the
/// residual is coloured). False (fit unchanged) if it does not improve the output error.
bool refineInTimeDomain(FitResult& fit, const Record& r, bool fit_delay, double max_delay_s = 0.3);

double varianceAccountedFor(const model::TransferFunction& tf, double delay_s, const Record& r, std::size_t begin,
                            std::size_t end);

}  // namespace ident
}  // namespace uav_indoor_nav
