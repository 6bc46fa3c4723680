#include "uav_indoor_nav/ident/tf_fit.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <cmath>
#include <utility>

namespace uav_indoor_nav {
namespace ident {

namespace {
using Complex = std::complex<double>;
constexpr double kMaxDelay = 0.2;  // [s], as model::VehicleParams::actuator_delay_s

// Parameter vector x: ln|K|, then ln a (first order) or ln wn, ln zeta, ln p_slow, ln p_fast
// (fourth order), then tau when fitted.
int shapeParams(TfStructure s) {
  return s == TfStructure::kFirstOrder ? 1 : s == TfStructure::kFourthOrder ? 4 : 0;
}

// One frequency: W^(1/2) ln(H_model / H_meas), real part (log-magnitude) and imaginary part
// (phase, wrapped by atan2). H_model = K sum_k c_k e^{-j nu_k tau} / den(j nu_k): with a held
// input the aliases nu_k = w + k ws, |k| <= 2, with c_k = (1 - e^{-jwT}) / (j nu_k T), which is
// the sampled response of a zero-order hold into the model (the truncated aliases leave
// ~1e-4 at fs / 20); otherwise the one term nu = w, c = 1.
struct LogError {
  TfStructure structure;
  bool fit_delay;
  double gain_sign;                               // +-1: K = gain_sign e^{x[0]}
  std::vector<std::pair<double, Complex>> terms;  // (nu_k [rad/s], c_k)
  Complex h;                                      // measured
  double sqrt_weight;

  template <typename T>
  bool operator()(T const* const* p, T* r) const {
    const T* x = p[0];
    auto mul = [](const T& a, const T& b, const T& c, const T& d, T* re, T* im) {  // (a + jb)(c + jd)
      *re = a * c - b * d;
      *im = a * d + b * c;
    };
    T sum_re(0.0), sum_im(0.0);
    for (const auto& [nu, c] : terms) {
      T den_re(0.0), den_im(nu);  // integrator: j nu
      if (structure == TfStructure::kFirstOrder) den_re = exp(x[1]);
      if (structure == TfStructure::kFourthOrder) {
        const T wn = exp(x[1]), zeta = exp(x[2]);
        T re, im;
        mul(wn * wn - nu * nu, 2.0 * zeta * wn * nu, exp(x[3]), T(nu), &re, &im);
        mul(re, im, exp(x[4]), T(nu), &den_re, &den_im);
      }
      T num_re(c.real()), num_im(c.imag());
      if (fit_delay) {
        const T phase = -nu * x[1 + shapeParams(structure)];
        mul(T(c.real()), T(c.imag()), cos(phase), sin(phase), &num_re, &num_im);
      }
      const T m = den_re * den_re + den_im * den_im;
      sum_re += (num_re * den_re + num_im * den_im) / m;
      sum_im += (num_im * den_re - num_re * den_im) / m;
    }
    const T ratio_re = gain_sign * (sum_re * h.real() + sum_im * h.imag());  // sign S conj(h)
    const T ratio_im = gain_sign * (sum_im * h.real() - sum_re * h.imag());
    r[0] = sqrt_weight * (x[0] + 0.5 * log(sum_re * sum_re + sum_im * sum_im) - std::log(std::abs(h)));
    r[1] = sqrt_weight * atan2(ratio_im, ratio_re);
    return true;
  }
};

struct Point {
  double w, sqrt_weight;
  Complex h;   // measured
  Complex hc;  // the hold's direct term taken out (continuous-time, for the starts)
  std::vector<std::pair<double, Complex>> terms;
};

// The problem for one start x (sign of K fixed); bounds keep exp() and tau sane.
void buildProblem(ceres::Problem& problem, std::vector<double>& x, const std::vector<Point>& pts,
                  const FitConfig& c, double gain_sign) {
  for (const Point& q : pts) {
    auto* f = new ceres::DynamicAutoDiffCostFunction<LogError>(
        new LogError{c.structure, c.fit_delay, gain_sign, q.terms, q.h, q.sqrt_weight});
    f->AddParameterBlock(static_cast<int>(x.size()));
    f->SetNumResiduals(2);
    problem.AddResidualBlock(f, nullptr, x.data());
  }
  const int n = static_cast<int>(x.size());
  for (int i = 0; i < n; ++i) {
    // ln|K| in [-30, 30]; zeta in [0.01, 10]; poles and wn in [1e-4, 1e4] 1/s; tau in [0, 0.2] s.
    double lo = std::log(1e-4), hi = std::log(1e4);
    if (i == 0) lo = -30.0, hi = 30.0;
    if (c.structure == TfStructure::kFourthOrder && i == 2) lo = std::log(0.01), hi = std::log(10.0);
    if (c.fit_delay && i == n - 1) lo = 0.0, hi = kMaxDelay;
    problem.SetParameterLowerBound(x.data(), i, lo);
    problem.SetParameterUpperBound(x.data(), i, hi);
  }
}

// Levy's linear least squares: (jw)^n H + sum_i d_i (jw)^i H = K per point, each row divided by
// |(jw)^n H| (relative error) and weighted; returns [d_0 .. d_{n-1}, K]. Frequencies are
// scaled by their geometric mean for conditioning.
Eigen::VectorXd levy(const std::vector<Point>& pts, int n) {
  double w0 = 0.0;
  for (const Point& q : pts) w0 += std::log(q.w);
  w0 = std::exp(w0 / pts.size());
  Eigen::MatrixXd A(2 * pts.size(), n + 1);
  Eigen::VectorXd b(2 * pts.size());
  for (size_t k = 0; k < pts.size(); ++k) {
    const Complex s(0.0, pts[k].w / w0), sn_h = std::pow(s, n) * pts[k].hc;
    const double scale = pts[k].sqrt_weight / std::abs(sn_h);
    for (int i = 0; i < n; ++i) {
      const Complex v = std::pow(s, i) * pts[k].hc * scale;
      A(2 * k, i) = v.real();
      A(2 * k + 1, i) = v.imag();
    }
    A(2 * k, n) = -scale;
    A(2 * k + 1, n) = 0.0;
    b(2 * k) = -(sn_h * scale).real();
    b(2 * k + 1) = -(sn_h * scale).imag();
  }
  Eigen::VectorXd sol = A.colPivHouseholderQr().solve(b);
  for (int i = 0; i < n; ++i) sol(i) *= std::pow(w0, n - i);  // back to rad/s
  sol(n) *= std::pow(w0, n);
  return sol;
}

// |den(jw)| of the shape parameters (not logs): a; or wn, zeta, p_slow, p_fast.
double denMagnitude(TfStructure s, const std::vector<double>& shape, double w) {
  if (s == TfStructure::kIntegrator) return w;
  if (s == TfStructure::kFirstOrder) return std::hypot(shape[0], w);
  const double wn = shape[0], z = shape[1];
  return std::hypot(wn * wn - w * w, 2.0 * z * wn * w) * std::hypot(shape[2], w) * std::hypot(shape[3], w);
}

// Shape starts: Levy's (when its roots have the structure's form) and, for the fourth order,
// two shapes around the -3 dB frequency wb of the data.
std::vector<std::vector<double>> shapeStarts(TfStructure s, const std::vector<Point>& pts) {
  std::vector<std::vector<double>> starts;
  double wb = pts.back().w;
  for (const Point& q : pts)
    if (std::abs(q.hc) < std::abs(pts.front().hc) / std::sqrt(2.0)) {
      wb = q.w;
      break;
    }
  if (s == TfStructure::kIntegrator) return {{}};
  if (s == TfStructure::kFirstOrder) {
    const Eigen::VectorXd d = levy(pts, 1);
    if (d(0) > 0.0 && std::isfinite(d(0))) starts.push_back({d(0)});
    starts.push_back({wb});
    return starts;
  }
  const Eigen::VectorXd d = levy(pts, 4);
  Eigen::MatrixXd companion = Eigen::MatrixXd::Zero(4, 4);
  for (int i = 0; i < 4; ++i) companion(0, i) = -d(3 - i);
  companion.bottomLeftCorner(3, 3).setIdentity();
  FourthOrderPoles q;
  if (companion.allFinite() && splitFourthOrderPoles(companion.eigenvalues(), &q))
    starts.push_back({q.wn, q.zeta, q.slow, q.fast});
  starts.push_back({4.0 * wb, 0.5, wb, 4.0 * wb});
  starts.push_back({2.0 * wb, 0.3, wb, 8.0 * wb});
  return starts;
}

// value and 95 % interval of exp(x) (log-parametrised) or x (linear), from its variance.
Estimate estimate(double x, double var, bool log_param, double sign = 1.0) {
  const double h = std::isfinite(var) && var >= 0.0 ? 1.96 * std::sqrt(var) : std::nan("");
  if (!log_param) return {x, x - h, x + h};
  const double a = sign * std::exp(x - h), b = sign * std::exp(x + h);
  return {sign * std::exp(x), std::min(a, b), std::max(a, b)};
}
}  // namespace

const char* toString(TfStructure s) {
  switch (s) {
    case TfStructure::kFirstOrder:
      return "first order K/(s+a)";
    case TfStructure::kIntegrator:
      return "integrator K/s";
    case TfStructure::kFourthOrder:
      return "fourth order K/((s^2+2 zeta wn s+wn^2)(s+p1)(s+p2))";
  }
  return "?";
}

std::string FitConfig::check() const {
  if (!(min_coherence >= 0.0 && min_coherence < 1.0))
    return "min_coherence = " + std::to_string(min_coherence) + " outside [0, 1)";
  if (!(max_weight > 0.0 && std::isfinite(max_weight)))
    return "max_weight = " + std::to_string(max_weight) + " must be finite and > 0";
  return "";
}

TfFit fitTransferFunction(const FrequencyResponse& fr, const FitConfig& c) {
  TfFit fit;
  fit.structure = c.structure;
  fit.sample_rate_hz = fr.sample_rate_hz;
  fit.input_held = c.input_held;
  fit.error = c.check();
  if (!fit.error.empty()) return fit;
  if (!fr.ok()) {
    fit.error = "frequency response: " + fr.error;
    return fit;
  }
  // Coherent points with their alias terms (LogError).
  std::vector<Point> pts;
  const double T = 1.0 / fr.sample_rate_hz, ws = 2.0 * M_PI * fr.sample_rate_hz;
  for (size_t k = 0; k < fr.f_hz.size(); ++k) {
    const double g2 = fr.coherence[k], w = 2.0 * M_PI * fr.f_hz[k];
    if (!(g2 >= c.min_coherence) || std::abs(fr.h[k]) == 0.0) continue;
    Point q{w, std::sqrt(std::min(g2 / (1.0 - g2), c.max_weight)), fr.h[k], fr.h[k], {{w, 1.0}}};
    if (c.input_held) {
      const Complex hold_step = 1.0 - std::polar(1.0, -w * T);
      q.terms.clear();
      for (int a = -2; a <= 2; ++a)
        q.terms.push_back({w + a * ws, hold_step / Complex(0.0, (w + a * ws) * T)});
      q.hc = q.h / q.terms[2].second;
    }
    pts.push_back(q);
  }
  fit.points = static_cast<int>(pts.size());
  const int n_shape = shapeParams(c.structure), n = 1 + n_shape + (c.fit_delay ? 1 : 0);
  const int needed = std::max(3, 2 * n);
  if (fit.points < needed) {
    fit.error = "only " + std::to_string(fit.points) + " of " + std::to_string(fr.f_hz.size()) +
                " points have coherence >= " + std::to_string(c.min_coherence) + "; the " +
                toString(c.structure) + (c.fit_delay ? " with delay" : "") + " needs " +
                std::to_string(needed);
    return fit;
  }

  // Multi-start: every shape start with either sign of K, K matched to the lowest point.
  ceres::Solver::Options opt;
  opt.linear_solver_type = ceres::DENSE_QR;
  opt.logging_type = ceres::SILENT;
  opt.max_num_iterations = 200;
  opt.function_tolerance = opt.parameter_tolerance = 1e-12;
  std::vector<double> best;
  double best_cost = std::numeric_limits<double>::infinity(), best_sign = 1.0;
  for (const std::vector<double>& shape : shapeStarts(c.structure, pts)) {
    for (double gain_sign : {1.0, -1.0}) {
      std::vector<double> x{
          std::log(std::abs(pts.front().hc) * denMagnitude(c.structure, shape, pts.front().w))};
      for (double v : shape) x.push_back(std::log(v));
      if (c.fit_delay) x.push_back(0.0);
      ceres::Problem problem;
      buildProblem(problem, x, pts, c, gain_sign);
      ceres::Solver::Summary summary;
      ceres::Solve(opt, &problem, &summary);
      if (summary.IsSolutionUsable() && summary.final_cost < best_cost) {
        best_cost = summary.final_cost;
        best = x;
        best_sign = gain_sign;
      }
    }
  }
  if (best.empty()) {
    fit.error = "no start converged";
    return fit;
  }

  // Covariance at the optimum, scaled by the residual variance 2 cost / (residuals - parameters)
  // and by points / independent points: points closer than two resolution cells (the Hann
  // kernel) have correlated errors and count as the fraction spacing / (2 fs / L) of a point.
  double independent = 0.0;
  for (size_t i = 0; i < pts.size(); ++i) {
    const double spacing =
        (i + 1 < pts.size() ? pts[i + 1].w - pts[i].w : pts[i].w - pts[i - 1].w) / (2.0 * M_PI);
    independent += std::min(1.0, spacing / (2.0 * fr.resolution_hz));
  }
  std::vector<double> var(n, std::nan(""));
  std::vector<double> cov_full;  // n x n, row major, scaled as var
  {
    ceres::Problem problem;
    buildProblem(problem, best, pts, c, best_sign);
    ceres::Covariance::Options co;
    co.algorithm_type = ceres::DENSE_SVD;
    ceres::Covariance cov(co);
    std::vector<std::pair<const double*, const double*>> blocks{{best.data(), best.data()}};
    std::vector<double> m(n * n);
    if (cov.Compute(blocks, &problem) && cov.GetCovarianceBlock(best.data(), best.data(), m.data())) {
      const double s2 = 2.0 * best_cost / std::max(1, 2 * fit.points - n) * fit.points / independent;
      for (int i = 0; i < n; ++i) var[i] = s2 * m[i * n + i];
      for (double& v : m) v *= s2;
      cov_full = m;
    }
  }
  fit.cost = best_cost;
  fit.gain = estimate(best[0], var[0], true, best_sign);
  fit.delay = c.fit_delay ? estimate(best[n - 1], var[n - 1], false) : Estimate{0.0, 0.0, 0.0};
  switch (c.structure) {
    case TfStructure::kIntegrator:
      fit.dc_gain = fit.gain.value;
      break;
    case TfStructure::kFirstOrder:
      fit.pole = estimate(best[1], var[1], true);
      fit.dc_gain = fit.gain.value / fit.pole.value;
      break;
    case TfStructure::kFourthOrder:
      fit.natural_frequency = estimate(best[1], var[1], true);
      fit.damping = estimate(best[2], var[2], true);
      fit.slow_pole = estimate(best[3], var[3], true);
      fit.fast_pole = estimate(best[4], var[4], true);
      if (fit.slow_pole.value > fit.fast_pole.value) std::swap(fit.slow_pole, fit.fast_pole);
      fit.dc_gain = fit.gain.value / (fit.natural_frequency.value * fit.natural_frequency.value *
                                      fit.slow_pole.value * fit.fast_pole.value);
      break;
  }
  // ln|H(0)| = g . x over the log parameters (the delay does not enter).
  std::vector<double> g(n, 0.0);
  g[0] = 1.0;
  if (c.structure == TfStructure::kFirstOrder) g[1] = -1.0;
  if (c.structure == TfStructure::kFourthOrder) g[1] = -2.0, g[3] = -1.0, g[4] = -1.0;
  double ln_dc = 0.0, var_dc = cov_full.empty() ? std::nan("") : 0.0;
  for (int i = 0; i < n; ++i) {
    ln_dc += g[i] * best[i];
    for (int j = 0; j < n && !cov_full.empty(); ++j) var_dc += g[i] * g[j] * cov_full[i * n + j];
  }
  fit.dc = estimate(ln_dc, var_dc, true, best_sign);
  return fit;
}

model::TransferFunction TfFit::transferFunction() const {
  switch (structure) {
    case TfStructure::kIntegrator:
      return {{gain.value}, {1.0, 0.0}};
    case TfStructure::kFirstOrder:
      return {{gain.value}, {1.0, pole.value}};
    case TfStructure::kFourthOrder: {
      const double wn = natural_frequency.value, z = damping.value, p1 = slow_pole.value,
                   p2 = fast_pole.value;
      // (s^2 + 2 z wn s + wn^2)(s^2 + (p1 + p2) s + p1 p2)
      const double a1 = 2.0 * z * wn, a0 = wn * wn, b1 = p1 + p2, b0 = p1 * p2;
      return {{gain.value}, {1.0, a1 + b1, a0 + a1 * b1 + b0, a0 * b1 + a1 * b0, a0 * b0}};
    }
  }
  return {};
}

std::vector<std::complex<double>> TfFit::poles() const {
  switch (structure) {
    case TfStructure::kIntegrator:
      return {0.0};
    case TfStructure::kFirstOrder:
      return {-pole.value};
    case TfStructure::kFourthOrder: {
      const double wn = natural_frequency.value, z = damping.value;
      const Complex root = std::sqrt(Complex(z * z - 1.0));  // j sqrt(1 - z^2) when underdamped
      return {wn * (-z + root), wn * (-z - root), -slow_pole.value, -fast_pole.value};
    }
  }
  return {};
}

std::vector<double> simulate(const model::TransferFunction& tf, double delay_s, const std::vector<double>& u,
                             double fs, bool input_held) {
  const model::StateSpace d = model::discretizeZoh(model::toStateSpace(tf), 1.0 / fs);
  // u at fractional sample index s, linear between samples: 0 before the record (at rest), the
  // last value after it.
  auto at = [&](double s) {
    if (u.empty() || s <= -1.0) return 0.0;
    if (s < 0.0) return (1.0 + s) * u[0];
    const auto i = static_cast<size_t>(s);
    if (i + 1 >= u.size()) return u.back();
    const double a = s - static_cast<double>(i);
    return (1.0 - a) * u[i] + a * u[i + 1];
  };
  const double lag = delay_s * fs, mid = input_held ? 0.0 : 0.5;
  Eigen::VectorXd x = Eigen::VectorXd::Zero(d.order());
  std::vector<double> y(u.size());
  for (size_t k = 0; k < u.size(); ++k) {
    y[k] = (d.C * x)(0) + d.D(0, 0) * at(k - lag);
    x = d.A * x + d.B.col(0) * at(k + mid - lag);
  }
  return y;
}

std::vector<double> simulate(const TfFit& fit, const std::vector<double>& u) {
  if (!fit.ok()) return {};
  return simulate(fit.transferFunction(), fit.delay.value, u, fit.sample_rate_hz, fit.input_held);
}

double varianceAccountedFor(const std::vector<double>& y, const std::vector<double>& y_hat) {
  if (y.size() != y_hat.size() || y.size() < 2) return std::nan("");
  auto variance = [](const std::vector<double>& v) {
    double m = 0.0, s = 0.0;
    for (double a : v) m += a;
    m /= v.size();
    for (double a : v) s += (a - m) * (a - m);
    return s / v.size();
  };
  std::vector<double> e(y.size());
  for (size_t i = 0; i < y.size(); ++i) e[i] = y[i] - y_hat[i];
  const double vy = variance(y);
  if (!(vy > 0.0)) return std::nan("");
  return 100.0 * (1.0 - variance(e) / vy);
}

bool splitFourthOrderPoles(const Eigen::VectorXcd& poles, FourthOrderPoles* out) {
  if (poles.size() != 4) return false;
  std::vector<double> real_poles;
  Complex pair = 0.0;
  for (int i = 0; i < 4; ++i) {
    if (std::abs(poles[i].imag()) < 1e-9 * std::abs(poles[i]))
      real_poles.push_back(-poles[i].real());
    else if (poles[i].imag() > 0.0)
      pair = poles[i];
  }
  if (!(real_poles.size() == 2 && pair.real() < 0.0 && real_poles[0] > 0.0 && real_poles[1] > 0.0)) return false;
  out->wn = std::abs(pair);
  out->zeta = -pair.real() / out->wn;
  out->slow = std::min(real_poles[0], real_poles[1]);
  out->fast = std::max(real_poles[0], real_poles[1]);
  return true;
}

}  // namespace ident
}  // namespace uav_indoor_nav
