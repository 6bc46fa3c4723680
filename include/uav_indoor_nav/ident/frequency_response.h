// Frequency response of one channel from a flight record (the paper's section III: the
// identified H1..H5 were fitted to such responses). Welch's H1 estimator on uniformly sampled
// input u and output y, with the coherence that says where it can be trusted, and the
// resampling of jittered bag stamps onto the uniform grid it needs. ROS-free.
//
// Errors: the functions here never throw; a result carries `error` (empty when ok, else one
// line naming the bad input and its value), as a scan status carries its reason.
#pragma once

#include <complex>
#include <string>
#include <vector>

namespace uav_indoor_nav {
namespace ident {

struct SpectralConfig {
  double sample_rate_hz = 100.0;  // fs of u and y, (0, 10000] [Hz]
  int segment_samples = 2048;     // Welch segment length L, >= 16; needs >= 2 L samples
  // Segment overlap, [0.5, 0.9]. At 0.75 the squared Hann windows sum to a constant, so on a
  // sweep the output's lag behind the input does not bias H (at 0.5: ~2 % on H1, 20 s segments).
  double overlap = 0.75;
  // Estimate on first differences of u and y (H unchanged): for an output that drifts (K/s:
  // yaw; velocity over H2's 0.095 1/s pole), whose low-frequency power otherwise leaks into the
  // lowest points through the window's side lobes without lowering their coherence.
  bool difference = false;
  double f_min_hz = 0.1;  // band, 2 fs / L <= f_min < f_max < fs / 2 [Hz]
  double f_max_hz = 5.0;
  int points = 60;  // log-spaced frequencies in [f_min, f_max], >= 2
  /// Empty when valid, else one line naming the bad parameter, its value and the allowed range.
  std::string check() const;
};

/// H(f) = Syu(f) / Suu(f) and gamma^2(f) = |Syu|^2 / (Suu Syy) on log-spaced frequencies; with
/// an instrument r (the closed-loop overload below) H = Sry / Sru and gamma^2 = |Sry|^2 / (Srr Syy).
struct FrequencyResponse {
  std::vector<double> f_hz;             // the frequencies [Hz], ascending
  std::vector<std::complex<double>> h;  // output per input unit, at f_hz
  std::vector<double> coherence;        // gamma^2 in [0, 1], at f_hz (u -> y; r -> y with an instrument)
  // With an instrument only: |Sru|^2 / (Srr Suu), how much of the input the instrument explains
  // (low where the feedback, not the excitation, drives u). Empty otherwise.
  std::vector<double> input_coherence;
  double sample_rate_hz = 0.0;          // fs of the data [Hz]
  int segments = 0;                     // Welch segments averaged
  double resolution_hz = 0.0;           // fs / L: estimates closer than ~2 of it are correlated
  std::string error;                    // "" when ok
  bool ok() const { return error.empty(); }
};

/// Welch's estimate: segments of L samples spread evenly over the whole record (so a sweep's
/// ends are used) with at least config.overlap, each with its least-squares line removed (a
/// drifting integrator output would leak into every frequency) and a Hann window, then a
/// direct DFT at each log-spaced frequency (equal density per decade for the fit; no FFT
/// bins). Where the input has no power (Suu below 1e-12 of its band maximum) h = 0 and
/// coherence = 0. Errors: bad config, sizes differ, fewer than 2 L samples, a non-finite
/// sample, a constant input or no input power in the band. Sweep a little beyond the band:
/// within a few segment resolutions (1/L s) of a sweep's ends the estimate is biased.
FrequencyResponse estimateFrequencyResponse(const std::vector<double>& u, const std::vector<double>& y,
                                            const SpectralConfig& config);

/// Closed loop: the excitation r injected at the input (u = controller + r) is the instrument,
/// H = Sry / Sru. Noise that the feedback carries into u is correlated with u but not with r, so
/// Syu / Suu tends to -1 / controller where that noise dominates, while Sry / Sru stays unbiased.
/// Same Welch segments, detrending, window and differencing as above; coherence is r -> y and
/// input_coherence r -> u. Where Sru is below 1e-12 of its band maximum h = 0 and both coherences
/// are 0. Errors as above, with r in place of u for the power checks, and sizes of r, u, y.
FrequencyResponse estimateFrequencyResponse(const std::vector<double>& r, const std::vector<double>& u,
                                            const std::vector<double>& y, const SpectralConfig& config);

/// Samples on a uniform grid: values[k] at t0_s + k / sample_rate_hz.
struct UniformSeries {
  double t0_s = 0.0;
  double sample_rate_hz = 0.0;
  std::vector<double> values;
  std::string error;  // "" when ok
  bool ok() const { return error.empty(); }
};

/// Linear interpolation of (t_s[i], v[i]) (stamps strictly increasing, e.g. a bag's header
/// stamps with jitter) onto t_start_s + k / sample_rate_hz for every grid time <= t_end_s.
/// Errors: sizes differ, fewer than 2 samples, non-finite sample or stamp, stamps not
/// increasing, [t_start, t_end] not inside the stamps, sample_rate_hz or max_gap_s not > 0, or
/// a grid time between two stamps further apart than max_gap_s (nothing is invented across a
/// dropout). Resample u and y on the same [t_start, t_end] to pair them.
UniformSeries resampleUniform(const std::vector<double>& t_s, const std::vector<double>& v, double t_start_s,
                              double t_end_s, double sample_rate_hz, double max_gap_s);

}  // namespace ident
}  // namespace uav_indoor_nav
