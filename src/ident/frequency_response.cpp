#include "uav_indoor_nav/ident/frequency_response.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace uav_indoor_nav {
namespace ident {

namespace {
struct Trend {
  double mean = 0.0, slope = 0.0, mid = 0.0;
  double at(int i) const { return mean + slope * (i - mid); }
};
Trend trend(const std::vector<double>& x, int s0, int L) {
  Trend t;
  t.mid = 0.5 * (L - 1);
  double sxy = 0.0, sxx = 0.0;
  for (int i = 0; i < L; ++i) t.mean += x[s0 + i];
  t.mean /= L;
  for (int i = 0; i < L; ++i) {
    sxy += (i - t.mid) * (x[s0 + i] - t.mean);
    sxx += (i - t.mid) * (i - t.mid);
  }
  t.slope = sxx > 0.0 ? sxy / sxx : 0.0;
  return t;
}
}  // namespace

std::string FrfConfig::validate() const {
  std::ostringstream e;
  if (!(f_min_hz > 0.0 && f_max_hz > f_min_hz)) e << "frf: need 0 < f_min_hz < f_max_hz (got " << f_min_hz << ", " << f_max_hz << ")";
  else if (points < 2 || points > 1000) e << "frf: points = " << points << " out of range [2, 1000]";
  else if (!(cycles_per_window >= 1.0)) e << "frf: cycles_per_window = " << cycles_per_window << " must be >= 1";
  else if (!(min_window_s > 0.0)) e << "frf: min_window_s = " << min_window_s << " must be > 0";
  return e.str();
}

FrequencyResponse estimateFrequencyResponse(const Record& r, const FrfConfig& c) {
  const std::string err = c.validate();
  if (!err.empty()) throw std::invalid_argument(err);
  if (!(r.dt > 0.0) || !std::isfinite(r.dt)) throw std::invalid_argument("frf: sample time must be > 0");
  if (r.u.empty() || r.u.size() != r.y.size())
    throw std::invalid_argument("frf: input and output must be non-empty and of equal length (got " +
                                std::to_string(r.u.size()) + " and " + std::to_string(r.y.size()) + ")");
  for (std::size_t i = 0; i < r.u.size(); ++i)
    if (!std::isfinite(r.u[i]) || !std::isfinite(r.y[i]))
      throw std::invalid_argument("frf: non-finite sample at index " + std::to_string(i));
  const int n = static_cast<int>(r.u.size());
  const double record_s = n * r.dt;
  if (record_s < 2.0 * c.min_window_s)
    throw std::invalid_argument("frf: record of " + std::to_string(record_s) + " s is shorter than two windows of " +
                                std::to_string(c.min_window_s) + " s");
  FrequencyResponse out;
  for (int k = 0; k < c.points; ++k) {
    const double f = c.f_min_hz * std::pow(c.f_max_hz / c.f_min_hz, static_cast<double>(k) / (c.points - 1));
    const double w = 2.0 * M_PI * f;
    const double win_s = std::min(0.5 * record_s, std::max(c.min_window_s, c.cycles_per_window / f));
    const int L = std::max(8, static_cast<int>(win_s / r.dt));
    const int hop = std::max(1, L / 4);  // 75 % overlap
    // Blackman-Harris (sidelobes -92 dB) where its wide main lobe (+-4 bins) fits under f: the
    // low-frequency content (hold loop, slow sweep) must not leak into the higher bins.
    const bool use_bh = f * L * r.dt > 6.0;
    std::complex<double> suy = 0.0;
    double suu = 0.0, syy = 0.0;
    int windows = 0;
    for (int s0 = 0; s0 + L <= n; s0 += hop) {
      // Linear trend out of each window (a slow drift leaks into every bin otherwise).
      const Trend tu = trend(r.u, s0, L), ty = trend(r.y, s0, L);
      std::complex<double> U = 0.0, Y = 0.0;
      for (int i = 0; i < L; ++i) {
        const double x = 2.0 * M_PI * i / (L - 1);
        const double win = use_bh ? 0.35875 - 0.48829 * std::cos(x) + 0.14128 * std::cos(2 * x) - 0.01168 * std::cos(3 * x)
                                  : 0.5 - 0.5 * std::cos(x);
        const std::complex<double> e = std::polar(win, -w * i * r.dt);
        U += (r.u[s0 + i] - tu.at(i)) * e;
        Y += (r.y[s0 + i] - ty.at(i)) * e;
      }
      suy += std::conj(U) * Y;
      suu += std::norm(U);
      syy += std::norm(Y);
      ++windows;
    }
    out.w.push_back(w);
    out.windows.push_back(windows);
    if (suu > 0.0 && syy > 0.0) {
      out.H.push_back(suy / suu);
      out.coherence.push_back(std::min(1.0, std::norm(suy) / (suu * syy)));
    } else {
      out.H.push_back(std::complex<double>(std::nan(""), std::nan("")));
      out.coherence.push_back(0.0);
    }
  }
  return out;
}

double meanCoherence(const FrequencyResponse& f) {
  if (f.coherence.empty()) return 0.0;
  double s = 0.0;
  for (double g : f.coherence) s += g;
  return s / f.coherence.size();
}

}  // namespace ident
}  // namespace uav_indoor_nav
