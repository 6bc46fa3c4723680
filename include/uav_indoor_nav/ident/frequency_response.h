// Frequency responses with coherence from uniformly sampled input/output records (ROS-free).
// Each frequency gets its own window length (a few periods long, as CIFER's multi-window
// estimates do): Hann windows overlapping by 75 %, each detrended, auto- and cross-spectra averaged over them,
//   H = S_uy / S_uu,  coherence^2 = |S_uy|^2 / (S_uu S_yy).
#pragma once

#include <complex>
#include <string>
#include <vector>

namespace uav_indoor_nav {
namespace ident {

/// Input u and output y sampled every dt [s]; the same length.
struct Record {
  double dt = 0.01;
  std::vector<double> u, y;
};

struct FrfConfig {
  double f_min_hz = 0.1, f_max_hz = 5.0;  // band of the estimate [Hz]
  int points = 60;                        // log-spaced frequencies
  double cycles_per_window = 8.0;         // window length = cycles / f ...
  double min_window_s = 20.0;             // ... but at least this [s] and at most half the record
  std::string validate() const;
};

struct FrequencyResponse {
  std::vector<double> w;                   // [rad/s]
  std::vector<std::complex<double>> H;     // y/u at w
  std::vector<double> coherence;           // coherence^2 in [0, 1]
  std::vector<int> windows;                // number of averaged windows at w
  std::size_t size() const { return w.size(); }
};

/// Throws std::invalid_argument with one line if the record is empty, of unequal lengths,
/// not finite, or shorter than two of the shortest windows.
FrequencyResponse estimateFrequencyResponse(const Record& r, const FrfConfig& c);

/// Mean coherence^2 over the estimate's frequencies.
double meanCoherence(const FrequencyResponse& f);

}  // namespace ident
}  // namespace uav_indoor_nav
