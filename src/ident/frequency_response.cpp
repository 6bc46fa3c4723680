#include "uav_indoor_nav/ident/frequency_response.h"

#include <algorithm>
#include <cmath>

namespace uav_indoor_nav {
namespace ident {

namespace {
using Complex = std::complex<double>;

std::string firstNonFinite(const std::vector<double>& v, const char* name) {
  for (size_t i = 0; i < v.size(); ++i)
    if (!std::isfinite(v[i])) return std::string(name) + "[" + std::to_string(i) + "] is not finite";
  return "";
}

// x[n] minus its least-squares line, times the periodic Hann window 0.5 (1 - cos(2 pi n / L)).
std::vector<double> detrendedHann(const double* x, int L) {
  const double c = 0.5 * (L - 1);
  double mean = 0.0, sxx = 0.0, sxy = 0.0;
  for (int n = 0; n < L; ++n) mean += x[n];
  mean /= L;
  for (int n = 0; n < L; ++n) {
    sxx += (n - c) * (n - c);
    sxy += (n - c) * x[n];
  }
  const double slope = sxy / sxx;
  std::vector<double> out(L);
  for (int n = 0; n < L; ++n)
    out[n] = (x[n] - mean - slope * (n - c)) * 0.5 * (1.0 - std::cos(2.0 * M_PI * n / L));
  return out;
}

// X(f) = sum_n x[n] e^{-j 2 pi f n / fs}, with a rotating phasor.
Complex dft(const std::vector<double>& x, double f_hz, double fs) {
  const Complex step = std::polar(1.0, -2.0 * M_PI * f_hz / fs);
  Complex z = 1.0, sum = 0.0;
  for (double v : x) {
    sum += v * z;
    z *= step;
  }
  return sum;
}
}  // namespace

std::string SpectralConfig::check() const {
  if (!(std::isfinite(sample_rate_hz) && sample_rate_hz > 0.0 && sample_rate_hz <= 10000.0))
    return "sample_rate_hz = " + std::to_string(sample_rate_hz) + " outside (0, 10000]";
  if (segment_samples < 16) return "segment_samples = " + std::to_string(segment_samples) + " below 16";
  if (points < 2) return "points = " + std::to_string(points) + " below 2";
  if (!(overlap >= 0.5 && overlap <= 0.9))
    return "overlap = " + std::to_string(overlap) + " outside [0.5, 0.9]";
  const double nyquist = 0.5 * sample_rate_hz, lowest = 2.0 * sample_rate_hz / segment_samples;
  if (!(f_max_hz < nyquist))
    return "f_max_hz = " + std::to_string(f_max_hz) + " not below fs / 2 = " + std::to_string(nyquist);
  // Two DFT bins: the Hann window's main lobe, so the removed line does not bias the lowest point.
  if (!(f_min_hz >= lowest && f_min_hz < f_max_hz))
    return "f_min_hz = " + std::to_string(f_min_hz) +
           " outside [2 fs / segment_samples = " + std::to_string(lowest) +
           ", f_max_hz = " + std::to_string(f_max_hz) + ")";
  return "";
}

namespace {
// Welch's estimate of u -> y; with r (not null) the instrument-variable estimate Sry / Sru.
FrequencyResponse welch(const std::vector<double>* r_rec, const std::vector<double>& u_rec,
                        const std::vector<double>& y_rec, const SpectralConfig& c) {
  FrequencyResponse r;
  r.sample_rate_hz = c.sample_rate_hz;
  r.resolution_hz = c.sample_rate_hz / c.segment_samples;
  r.error = c.check();
  if (!r.error.empty()) return r;
  const int L = c.segment_samples;
  if (u_rec.size() != y_rec.size() || (r_rec && r_rec->size() != u_rec.size())) {
    r.error = (r_rec ? "r has " + std::to_string(r_rec->size()) + " samples, " : std::string()) + "u has " +
              std::to_string(u_rec.size()) + " samples, y " + std::to_string(y_rec.size());
    return r;
  }
  if (u_rec.size() < 2u * L) {
    r.error = "only " + std::to_string(u_rec.size()) +
              " samples, need 2 x segment_samples = " + std::to_string(2 * L) +
              " (coherence needs several segments)";
    return r;
  }
  r.error = firstNonFinite(u_rec, "u");
  if (r.error.empty()) r.error = firstNonFinite(y_rec, "y");
  if (r.error.empty() && r_rec) r.error = firstNonFinite(*r_rec, "r");
  if (!r.error.empty()) return r;
  // The signal whose power the estimate needs: the input, or the instrument.
  const std::vector<double>& x_rec = r_rec ? *r_rec : u_rec;
  const char* x_name = r_rec ? "r" : "u";
  if (std::all_of(x_rec.begin(), x_rec.end(), [&](double v) { return v == x_rec.front(); })) {
    r.error = std::string(x_name) + " is constant (no " + (r_rec ? "excitation" : "input power") + ")";
    return r;
  }
  // First differences: the same filter 1 - z^-1 on r, u and y leaves H and gamma^2 as they are.
  auto differenced = [&](const std::vector<double>& v) {
    std::vector<double> d;
    for (size_t k = 1; k < v.size(); ++k) d.push_back(v[k] - v[k - 1]);
    return d;
  };
  const std::vector<double> du = c.difference ? differenced(u_rec) : std::vector<double>(),
                            dy = c.difference ? differenced(y_rec) : std::vector<double>(),
                            dr = c.difference && r_rec ? differenced(*r_rec) : std::vector<double>();
  const std::vector<double>& u = c.difference ? du : u_rec;
  const std::vector<double>& y = c.difference ? dy : y_rec;
  const std::vector<double>& x = !r_rec ? u : c.difference ? dr : *r_rec;

  const int m = c.points;
  for (int k = 0; k < m; ++k)
    r.f_hz.push_back(c.f_min_hz * std::pow(c.f_max_hz / c.f_min_hz, static_cast<double>(k) / (m - 1)));
  // x is u (H1 estimator) or r (instrument): H = Sxy / Sxu.
  std::vector<double> suu(m, 0.0), syy(m, 0.0), sxx(m, 0.0);
  std::vector<Complex> sxy(m, 0.0), sxu(m, 0.0);
  // Segments spread evenly from the first sample to the last, overlapping by >= config.overlap.
  const size_t span = u.size() - L;
  const double hop = (1.0 - c.overlap) * L;
  r.segments = static_cast<int>(std::ceil(span / hop)) + 1;
  for (int i = 0; i < r.segments; ++i) {
    const size_t start = span * i / (r.segments - 1);
    const std::vector<double> us = detrendedHann(u.data() + start, L),
                              ys = detrendedHann(y.data() + start, L),
                              xs = r_rec ? detrendedHann(x.data() + start, L) : std::vector<double>();
    for (int k = 0; k < m; ++k) {
      const Complex U = dft(us, r.f_hz[k], c.sample_rate_hz), Y = dft(ys, r.f_hz[k], c.sample_rate_hz);
      const Complex X = r_rec ? dft(xs, r.f_hz[k], c.sample_rate_hz) : U;
      suu[k] += std::norm(U);
      syy[k] += std::norm(Y);
      sxx[k] += std::norm(X);
      sxy[k] += std::conj(X) * Y;
      sxu[k] += std::conj(X) * U;
    }
  }
  // A sine in the band gives max Sxx ~ segments L^2 var(x) / 8, white noise ~ / L; a ramp or an
  // out-of-band input only rounding error.
  double mean = 0.0, var = 0.0;
  for (double v : x) mean += v / x.size();
  for (double v : x) var += (v - mean) * (v - mean) / x.size();
  const double sxx_max = *std::max_element(sxx.begin(), sxx.end());
  if (!(sxx_max > 1e-10 * r.segments * static_cast<double>(L) * L * var)) {
    r.error = std::string(x_name) + " has no power in [" + std::to_string(c.f_min_hz) + ", " +
              std::to_string(c.f_max_hz) + "] Hz";
    return r;
  }
  r.h.assign(m, 0.0);
  r.coherence.assign(m, 0.0);
  if (r_rec) r.input_coherence.assign(m, 0.0);
  double sxu_max = 0.0;
  for (int k = 0; k < m; ++k) sxu_max = std::max(sxu_max, std::abs(sxu[k]));
  for (int k = 0; k < m; ++k) {
    if (!r_rec && suu[k] <= 1e-12 * sxx_max) continue;
    if (r_rec && !(sxx[k] > 1e-12 * sxx_max && std::abs(sxu[k]) > 1e-12 * sxu_max)) continue;
    r.h[k] = sxy[k] / sxu[k];
    if (syy[k] > 0.0) r.coherence[k] = std::min(1.0, std::norm(sxy[k]) / (sxx[k] * syy[k]));
    if (r_rec && suu[k] > 0.0) r.input_coherence[k] = std::min(1.0, std::norm(sxu[k]) / (sxx[k] * suu[k]));
  }
  return r;
}
}  // namespace

FrequencyResponse estimateFrequencyResponse(const std::vector<double>& u, const std::vector<double>& y,
                                            const SpectralConfig& c) {
  return welch(nullptr, u, y, c);
}

FrequencyResponse estimateFrequencyResponse(const std::vector<double>& r, const std::vector<double>& u,
                                            const std::vector<double>& y, const SpectralConfig& c) {
  return welch(&r, u, y, c);
}

UniformSeries resampleUniform(const std::vector<double>& t, const std::vector<double>& v, double t_start,
                              double t_end, double fs, double max_gap_s) {
  UniformSeries r;
  r.t0_s = t_start;
  r.sample_rate_hz = fs;
  auto fail = [&](const std::string& e) {
    r.error = e;
    r.values.clear();
    return r;
  };
  if (t.size() != v.size())
    return fail("stamps have " + std::to_string(t.size()) + " entries, values " + std::to_string(v.size()));
  if (t.size() < 2) return fail("fewer than 2 samples");
  if (!(std::isfinite(fs) && fs > 0.0))
    return fail("sample_rate_hz = " + std::to_string(fs) + " must be > 0");
  if (!(max_gap_s > 0.0)) return fail("max_gap_s = " + std::to_string(max_gap_s) + " must be > 0");
  std::string e = firstNonFinite(t, "t");
  if (e.empty()) e = firstNonFinite(v, "v");
  if (!e.empty()) return fail(e);
  for (size_t i = 1; i < t.size(); ++i)
    if (!(t[i] > t[i - 1]))
      return fail("stamps not increasing at t[" + std::to_string(i) + "] = " + std::to_string(t[i]));
  if (!(t_start >= t.front() && t_end <= t.back() && t_start <= t_end))
    return fail("interval [" + std::to_string(t_start) + ", " + std::to_string(t_end) +
                "] s not inside the stamps [" + std::to_string(t.front()) + ", " + std::to_string(t.back()) +
                "] s");
  size_t i = 1;  // t[i - 1] <= tk <= t[i]
  for (long k = 0;; ++k) {
    const double tk = t_start + k / fs;
    if (tk > t_end) break;
    while (i + 1 < t.size() && t[i] < tk) ++i;
    const double gap = t[i] - t[i - 1];
    if (gap > max_gap_s)
      return fail("gap of " + std::to_string(gap) + " s at t = " + std::to_string(t[i - 1]) +
                  " s exceeds max_gap_s = " + std::to_string(max_gap_s));
    const double a = (tk - t[i - 1]) / gap;
    r.values.push_back((1.0 - a) * v[i - 1] + a * v[i]);
  }
  return r;
}

}  // namespace ident
}  // namespace uav_indoor_nav
