#include "uav_indoor_nav/ident/transfer_function_fit.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

namespace uav_indoor_nav {
namespace ident {

const char* toString(Structure s) {
  switch (s) {
    case Structure::kFourthOrder: return "fourth_order";
    case Structure::kFirstOrder: return "first_order";
    case Structure::kIntegrator: return "integrator";
  }
  return "?";
}

double FitResult::value(const std::string& name) const {
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return values[i];
  return std::nan("");
}

double FitResult::interval(const std::string& name) const {
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return ci95[i];
  return std::nan("");
}

namespace {

inline double plain(double v) { return v; }
template <typename J>
inline double plain(const J& v) { return v.a; }

int parameterCount(Structure s) { return s == Structure::kFourthOrder ? 5 : (s == Structure::kFirstOrder ? 2 : 1); }

// Log-magnitude and phase of the structure (without the delay) at w.
template <typename T>
void logResponse(Structure s, const T* p, double w, T& lnmag, T& phase) {
  using std::atan2;
  using std::log;
  if (s == Structure::kFourthOrder) {
    const T &g = p[0], &wn = p[1], &z = p[2], &a = p[3], &b = p[4];
    const T re2 = wn * wn - T(w * w), im2 = T(2.0 * w) * z * wn;
    lnmag = log(g) + T(2.0) * log(wn) + log(a) + log(b) - T(0.5) * log(re2 * re2 + im2 * im2) -
            T(0.5) * log(a * a + T(w * w)) - T(0.5) * log(b * b + T(w * w));
    phase = -atan2(im2, re2) - atan2(T(w), a) - atan2(T(w), b);
  } else if (s == Structure::kFirstOrder) {
    lnmag = log(p[0]) - T(0.5) * log(p[1] * p[1] + T(w * w));
    phase = -atan2(T(w), p[1]);
  } else {
    lnmag = log(p[0]) - T(std::log(w));
    phase = T(-M_PI / 2.0);
  }
}

struct LogRatioResidual {
  Structure s;
  double w, lnmag, phase, sigma;  // measured log-magnitude, unwrapped phase, std of each
  bool with_delay;
  template <typename T>
  bool operator()(const T* p, const T* tau, T* r) const {
    T lm, ph;
    logResponse(s, p, w, lm, ph);
    if (with_delay) ph -= tau[0] * T(w);
    T dp = ph - T(phase);
    dp -= T(2.0 * M_PI * std::round(plain(dp) / (2.0 * M_PI)));
    r[0] = (lm - T(lnmag)) / T(sigma);
    r[1] = dp / T(sigma);
    return true;
  }
};

std::vector<double> polyMul(const std::vector<double>& a, const std::vector<double>& b) {
  std::vector<double> c(a.size() + b.size() - 1, 0.0);
  for (std::size_t i = 0; i < a.size(); ++i)
    for (std::size_t j = 0; j < b.size(); ++j) c[i + j] += a[i] * b[j];
  return c;
}

model::TransferFunction toTf(Structure s, const double* p) {
  if (s == Structure::kFourthOrder) {
    const double g = p[0], wn = p[1], z = p[2], a = p[3], b = p[4];
    std::vector<double> den = polyMul(polyMul({1.0, 2.0 * z * wn, wn * wn}, {1.0, a}), {1.0, b});
    return {{g * wn * wn * a * b}, den};
  }
  if (s == Structure::kFirstOrder) return {{p[0]}, {1.0, p[1]}};
  return {{p[0]}, {1.0, 0.0}};
}

struct Attempt {
  std::vector<double> p;
  std::vector<double> tau = {0.02};  // a vector: its buffer survives moves (Ceres keeps its address)
  double cost = std::numeric_limits<double>::infinity();
  std::unique_ptr<ceres::Problem> problem;
};

}  // namespace

std::complex<double> evaluateWithDelay(const model::TransferFunction& tf, double delay_s, double w) {
  return tf.evaluate(std::complex<double>(0.0, w)) * std::polar(1.0, -w * delay_s);
}

FitResult fitTransferFunction(const FrequencyResponse& frf, const FitConfig& c) {
  FitResult out;
  out.structure = c.structure;
  const int np = parameterCount(c.structure);
  // Usable points: finite, coherent enough; phase unwrapped along frequency.
  struct Point {
    double w, lnmag, phase, sigma, coh;
  };
  std::vector<Point> pts;
  double prev_phase = 0.0;
  bool have_prev = false;
  for (std::size_t i = 0; i < frf.size(); ++i) {
    const std::complex<double> h = frf.H[i];
    if (!std::isfinite(h.real()) || !std::isfinite(h.imag()) || std::abs(h) <= 0.0) continue;
    double ph = std::arg(h);
    if (have_prev) ph += 2.0 * M_PI * std::round((prev_phase - ph) / (2.0 * M_PI));
    prev_phase = ph;
    have_prev = true;
    if (frf.coherence[i] < c.min_coherence) continue;
    const double g2 = std::min(frf.coherence[i], 0.999);
    const double var = (1.0 - g2) / (2.0 * std::max(1, frf.windows[i]) * g2);
    pts.push_back({frf.w[i], std::log(std::abs(h)), ph, std::sqrt(var), frf.coherence[i]});
  }
  out.points_used = static_cast<int>(pts.size());
  if (out.points_used < std::max(c.min_points, np + 2)) {
    out.error = "only " + std::to_string(out.points_used) + " of " + std::to_string(frf.size()) +
                " frequencies have coherence^2 >= " + std::to_string(c.min_coherence) +
                " (need " + std::to_string(std::max(c.min_points, np + 2)) +
                "): the sweep is too short or too small for coherence";
    return out;
  }
  for (const auto& q : pts) out.mean_coherence += q.coh / pts.size();
  // The phase of the data may sit a whole turn off the model's: align on the first point.
  std::vector<double> init = c.initial;
  if (init.empty()) {
    if (c.structure == Structure::kFourthOrder) init = {9688.0 / 15750.0, 16.3, 0.251, 15.74, 3.743};
    else if (c.structure == Structure::kFirstOrder) init = {8.661, 0.09508};
    else init = {3.372};
  }
  if (static_cast<int>(init.size()) != np) {
    out.error = "initial values: need " + std::to_string(np) + " for " + toString(c.structure);
    return out;
  }
  {
    double lm, ph;
    logResponse(c.structure, init.data(), pts.front().w, lm, ph);
    const double turns = std::round((pts.front().phase - ph) / (2.0 * M_PI));
    for (auto& q : pts) q.phase -= 2.0 * M_PI * turns;
  }
  // Gain start from the data: shift the log-gain so the mean log-magnitude matches.
  {
    double d = 0.0;
    for (const auto& q : pts) {
      double lm, ph;
      logResponse(c.structure, init.data(), q.w, lm, ph);
      d += (q.lnmag - lm) / pts.size();
    }
    init[0] *= std::exp(d);
  }
  // Multi-start over a frequency scale of the dynamics (the fourth order has local minima).
  std::vector<double> scales = {1.0};
  if (c.structure == Structure::kFourthOrder) scales = {1.0, 0.7, 1.4, 0.5, 2.0};
  else if (c.structure == Structure::kFirstOrder) scales = {1.0, 0.3, 3.0};
  Attempt best;
  for (double sc : scales) {
    Attempt a;
    a.p = init;
    if (c.structure == Structure::kFourthOrder) {
      a.p[1] *= sc;
      a.p[3] *= sc;
      a.p[4] *= sc;
    } else if (c.structure == Structure::kFirstOrder) {
      a.p[1] *= sc;
      a.p[0] *= sc > 1.0 ? sc : 1.0;
    }
    a.tau[0] = c.fit_delay ? std::min(0.02, c.max_delay_s) : 0.0;
    a.problem.reset(new ceres::Problem);
    for (const auto& q : pts) {
      auto* r = new LogRatioResidual{c.structure, q.w, q.lnmag, q.phase, q.sigma, c.fit_delay};
      ceres::CostFunction* cost = nullptr;
      if (np == 5) cost = new ceres::AutoDiffCostFunction<LogRatioResidual, 2, 5, 1>(r);
      else if (np == 2) cost = new ceres::AutoDiffCostFunction<LogRatioResidual, 2, 2, 1>(r);
      else cost = new ceres::AutoDiffCostFunction<LogRatioResidual, 2, 1, 1>(r);
      a.problem->AddResidualBlock(cost, nullptr, a.p.data(), a.tau.data());
    }
    for (int i = 0; i < np; ++i) a.problem->SetParameterLowerBound(a.p.data(), i, 1e-6);
    if (c.structure == Structure::kFourthOrder) {
      // Poles far above the band are not identifiable (the delay would absorb them): keep the
      // frequencies within 3 x the highest frequency used.
      a.problem->SetParameterUpperBound(a.p.data(), 2, 5.0);
      for (int i : {1, 3, 4}) {
        a.problem->SetParameterUpperBound(a.p.data(), i, 3.0 * pts.back().w);
        a.p[i] = std::min(a.p[i], 2.9 * pts.back().w);
      }
    }
    if (c.fit_delay) {
      a.problem->SetParameterLowerBound(a.tau.data(), 0, 0.0);
      a.problem->SetParameterUpperBound(a.tau.data(), 0, c.max_delay_s);
    } else {
      a.problem->SetParameterBlockConstant(a.tau.data());
    }
    ceres::Solver::Options opt;
    opt.max_num_iterations = 200;
    opt.linear_solver_type = ceres::DENSE_QR;
    opt.function_tolerance = 1e-12;
    opt.parameter_tolerance = 1e-12;
    opt.num_threads = 1;
    ceres::Solver::Summary sum;
    ceres::Solve(opt, a.problem.get(), &sum);
    a.cost = sum.final_cost;
    if (std::isfinite(a.cost) && a.cost < best.cost) best = std::move(a);
  }
  if (!std::isfinite(best.cost)) {
    out.error = "the fit did not converge";
    return out;
  }
  // Covariance of the parameters; scaled by the reduced chi^2 when the data scatter more than
  // the coherence says (unmodelled dynamics, non-linearity).
  const int nres = 2 * static_cast<int>(pts.size());
  const int nfree = np + (c.fit_delay ? 1 : 0);
  const double chi2_red = 2.0 * best.cost / std::max(1, nres - nfree);
  const double scale = std::max(1.0, chi2_red);
  std::vector<double> ci(np + 1, std::nan(""));
  Eigen::MatrixXd cov = Eigen::MatrixXd::Constant(np + 1, np + 1, std::nan(""));
  {
    ceres::Covariance::Options co;
    co.algorithm_type = ceres::DENSE_SVD;
    co.null_space_rank = -1;
    ceres::Covariance covariance(co);
    std::vector<std::pair<const double*, const double*>> blocks = {{best.p.data(), best.p.data()}};
    if (c.fit_delay) {
      blocks.push_back({best.tau.data(), best.tau.data()});
      blocks.push_back({best.p.data(), best.tau.data()});
    }
    if (covariance.Compute(blocks, best.problem.get())) {
      Eigen::MatrixXd cpp(np, np);
      covariance.GetCovarianceBlock(best.p.data(), best.p.data(), cpp.data());  // row-major, symmetric
      cov.topLeftCorner(np, np) = cpp * scale;
      for (int i = 0; i < np; ++i) ci[i] = 1.96 * std::sqrt(std::max(0.0, cov(i, i)));
      if (c.fit_delay) {
        double ctt = 0.0;
        covariance.GetCovarianceBlock(best.tau.data(), best.tau.data(), &ctt);
        ci[np] = 1.96 * std::sqrt(std::max(0.0, ctt * scale));
      }
    }
  }
  if (c.structure == Structure::kFourthOrder) {
    out.names = {"g", "wn", "zeta", "a", "b"};
    if (best.p[3] < best.p[4]) {  // a: the faster real pole
      std::swap(best.p[3], best.p[4]);
      std::swap(ci[3], ci[4]);
    }
  } else if (c.structure == Structure::kFirstOrder) {
    out.names = {"k", "p"};
  } else {
    out.names = {"k"};
  }
  out.names.push_back("tau");
  out.values = best.p;
  out.values.push_back(best.tau[0]);
  out.max_pole_rad_s = 3.0 * pts.back().w;
  out.ci95 = ci;
  if (!c.fit_delay) out.ci95.back() = 0.0;
  out.delay_s = best.tau[0];
  out.tf = toTf(c.structure, best.p.data());
  out.cost = best.cost;
  if (c.structure == Structure::kFourthOrder) {
    out.dc_gain = best.p[0];
    out.dc_gain_ci95 = ci[0];
  } else if (c.structure == Structure::kFirstOrder) {
    // DC gain k/p: delta method.
    const double k = best.p[0], p = best.p[1];
    out.dc_gain = k / p;
    Eigen::Vector2d J(1.0 / p, -k / (p * p));
    const double v = J.dot(cov.topLeftCorner(2, 2) * J);
    out.dc_gain_ci95 = std::isfinite(v) ? 1.96 * std::sqrt(std::max(0.0, v)) : std::nan("");
  } else {
    out.dc_gain = best.p[0];
    out.dc_gain_ci95 = ci[0];
  }
  out.ok = true;
  return out;
}

namespace {
// The model driven by r.u over [begin, end) from rest, plus its free response from an initial
// state and a constant input offset, both fitted by least squares: returns y - y_model.
Eigen::VectorXd projectedError(const model::TransferFunction& tf, double delay_s, const Record& r, std::size_t begin,
                               std::size_t end) {
  const model::StateSpace sc = model::toStateSpace(tf);
  const model::StateSpace sd = model::discretizeZoh(sc, r.dt);
  const int n = sd.order();
  // The fitted delay holds the half sample of the zero-order hold the discrete model already has.
  // The rest, for a held input (the stick): exact, x+ = A x + B1 u[k-d0-1] + B2 u[k-d0] with the
  // switch a fraction f into the step; negative (a smooth input, not held): interpolated.
  const double pure = delay_s / r.dt - 0.5;
  const long d0 = static_cast<long>(std::floor(pure));
  const double f = pure - d0;
  Eigen::MatrixXd B1 = Eigen::MatrixXd::Zero(n, 1), B2 = sd.B;
  const bool held = pure >= 0.0 && f > 1e-9;
  if (held) {
    const model::StateSpace late = model::discretizeZoh(sc, (1.0 - f) * r.dt);
    B1 = late.A * model::discretizeZoh(sc, f * r.dt).B;
    B2 = late.B;
  }
  const long last = static_cast<long>(r.u.size()) - 1;
  auto at = [&](long j) { return r.u[std::max(0L, std::min(last, j))]; };
  const int m = static_cast<int>(end - begin);
  Eigen::MatrixXd Phi(m, n + 1);
  Eigen::VectorXd forced(m), y(m);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(n), xo = Eigen::VectorXd::Zero(n);
  Eigen::MatrixXd X = Eigen::MatrixXd::Identity(n, n);
  for (int k = 0; k < m; ++k) {
    const long i = static_cast<long>(begin) + k;
    forced(k) = (sd.C * x)(0, 0);  // the structures are strictly proper
    Phi.block(k, 0, 1, n) = sd.C * X;
    Phi(k, n) = (sd.C * xo)(0, 0);
    y(k) = r.y[i];
    if (held) {
      x = sd.A * x + B1 * at(i - d0 - 1) + B2 * at(i - d0);
    } else {
      const double u = (1.0 - f) * at(i - d0) + f * at(i - d0 - 1);
      x = sd.A * x + sd.B * u;
    }
    X = sd.A * X;
    xo = sd.A * xo + B1 + B2;
  }
  const Eigen::VectorXd theta = Phi.colPivHouseholderQr().solve(y - forced);
  return y - forced - Phi * theta;
}

// Output error of the structure's parameters over the fit part, for the time-domain refinement.
struct OutputError {
  Structure s;
  const Record* r;
  int np;
  bool operator()(const double* const* params, double* residual) const {
    for (int i = 0; i < np; ++i)
      if (!(params[0][i] > 0.0)) return false;
    const Eigen::VectorXd e = projectedError(toTf(s, params[0]), params[1][0], *r, 0, r->u.size());
    for (int i = 0; i < e.size(); ++i) residual[i] = e(i);
    return e.allFinite();
  }
};
}  // namespace

double varianceAccountedFor(const model::TransferFunction& tf, double delay_s, const Record& r, std::size_t begin,
                            std::size_t end) {
  end = std::min(end, r.u.size());
  if (begin >= end || end - begin < 10 || r.y.size() != r.u.size()) return std::nan("");
  const Eigen::VectorXd e = projectedError(tf, delay_s, r, begin, end);
  Eigen::VectorXd y(end - begin);
  for (std::size_t i = begin; i < end; ++i) y(i - begin) = r.y[i];
  auto var = [](const Eigen::VectorXd& v) { return (v.array() - v.mean()).square().mean(); };
  const double vy = var(y);
  if (!(vy > 0.0)) return std::nan("");
  return 100.0 * (1.0 - var(e) / vy);
}

bool refineInTimeDomain(FitResult& fit, const Record& r, bool fit_delay, double max_delay_s) {
  if (!fit.ok) return false;
  const int np = static_cast<int>(fit.values.size()) - 1;
  std::vector<double> p(fit.values.begin(), fit.values.begin() + np);
  std::vector<double> tau = {fit.delay_s};
  ceres::Problem problem;
  auto* cost = new ceres::DynamicNumericDiffCostFunction<OutputError, ceres::CENTRAL>(
      new OutputError{fit.structure, &r, np});
  cost->AddParameterBlock(np);
  cost->AddParameterBlock(1);
  cost->SetNumResiduals(static_cast<int>(r.u.size()));
  problem.AddResidualBlock(cost, nullptr, p.data(), tau.data());
  for (int i = 0; i < np; ++i) problem.SetParameterLowerBound(p.data(), i, 1e-6);
  if (fit.structure == Structure::kFourthOrder && fit.max_pole_rad_s > 0.0)
    for (int i : {1, 3, 4}) problem.SetParameterUpperBound(p.data(), i, std::max(p[i] * 1.001, fit.max_pole_rad_s));
  if (fit_delay) {
    problem.SetParameterLowerBound(tau.data(), 0, 0.0);
    problem.SetParameterUpperBound(tau.data(), 0, max_delay_s);
  } else {
    problem.SetParameterBlockConstant(tau.data());
  }
  ceres::Solver::Options opt;
  opt.max_num_iterations = 50;
  opt.linear_solver_type = ceres::DENSE_QR;
  opt.num_threads = 1;
  ceres::Solver::Summary sum;
  ceres::Solve(opt, &problem, &sum);
  if (!std::isfinite(sum.final_cost) || sum.final_cost > sum.initial_cost) return false;
  // Covariance: (J^T J)^-1 times the residual variance.
  const int nfree = np + (fit_delay ? 1 : 0);
  const double sigma2 = 2.0 * sum.final_cost / std::max<long>(1, static_cast<long>(r.u.size()) - nfree);
  std::vector<double> ci(np + 1, std::nan(""));
  ceres::Covariance::Options co;
  co.algorithm_type = ceres::DENSE_SVD;
  co.null_space_rank = -1;
  ceres::Covariance covariance(co);
  std::vector<std::pair<const double*, const double*>> blocks = {{p.data(), p.data()}};
  if (fit_delay) blocks.push_back({tau.data(), tau.data()});
  Eigen::MatrixXd cpp = Eigen::MatrixXd::Constant(np, np, std::nan(""));
  if (covariance.Compute(blocks, &problem)) {
    covariance.GetCovarianceBlock(p.data(), p.data(), cpp.data());
    cpp *= sigma2;
    for (int i = 0; i < np; ++i) ci[i] = 1.96 * std::sqrt(std::max(0.0, cpp(i, i)));
    if (fit_delay) {
      double ctt = 0.0;
      covariance.GetCovarianceBlock(tau.data(), tau.data(), &ctt);
      ci[np] = 1.96 * std::sqrt(std::max(0.0, ctt * sigma2));
    } else {
      ci[np] = 0.0;
    }
  }
  if (fit.structure == Structure::kFourthOrder && p[3] < p[4]) {
    std::swap(p[3], p[4]);
    std::swap(ci[3], ci[4]);
  }
  fit.values = p;
  fit.values.push_back(tau[0]);
  fit.ci95 = ci;
  fit.delay_s = tau[0];
  fit.tf = toTf(fit.structure, p.data());
  if (fit.structure == Structure::kFirstOrder) {
    fit.dc_gain = p[0] / p[1];
    Eigen::Vector2d J(1.0 / p[1], -p[0] / (p[1] * p[1]));
    const double v = J.dot(cpp.topLeftCorner(2, 2) * J);
    fit.dc_gain_ci95 = std::isfinite(v) ? 1.96 * std::sqrt(std::max(0.0, v)) : std::nan("");
  } else {
    fit.dc_gain = p[0];
    fit.dc_gain_ci95 = ci[0];
  }
  fit.time_domain = true;
  return true;
}

}  // namespace ident
}  // namespace uav_indoor_nav
