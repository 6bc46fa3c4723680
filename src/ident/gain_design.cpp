#include "uav_indoor_nav/ident/gain_design.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <stdexcept>

#include "uav_indoor_nav/model/state_space.h"

namespace uav_indoor_nav {
namespace ident {

namespace {
using Complex = std::complex<double>;
using controller::DesignLoop;
using controller::Gains;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr Channel kChannels[] = {Channel::kHorizontal, Channel::kHeave, Channel::kYaw};
constexpr int kPadeOrder = 3;

struct GainRef {
  const char* name;
  double Gains::*value;
};

/// The channel's gains, in the order the controller's loops use them.
std::vector<GainRef> gainsOf(Channel c) {
  switch (c) {
    case Channel::kHorizontal:
      return {{"f1", &Gains::f1}, {"f2", &Gains::f2}};
    case Channel::kHeave:
      return {{"f3", &Gains::f3}, {"f4", &Gains::f4}};
    case Channel::kYaw:
      break;
  }
  return {{"f5", &Gains::f5}};
}

const std::vector<Complex>& targetsOf(const DesignTargets& t, Channel c) {
  return c == Channel::kHorizontal ? t.horizontal : c == Channel::kHeave ? t.heave : t.yaw;
}

/// (n, n) Pade approximant of e^{-s delay}. In x = s delay: coefficient of x^k c_k in the
/// denominator, (-1)^k c_k in the numerator, c_k = (2n-k)! n! / ((2n)! k! (n-k)!); realised in x
/// and rescaled (A, B / delay), which keeps its entries near 1/delay instead of 1/delay^n.
model::StateSpace padeDelay(double delay_s) {
  const int n = kPadeOrder;
  model::TransferFunction tf{std::vector<double>(n + 1), std::vector<double>(n + 1)};
  double c = 1.0;
  for (int k = 0; k <= n; ++k) {
    tf.den[n - k] = c;
    tf.num[n - k] = k % 2 ? -c : c;
    c *= double(n - k) / ((2 * n - k) * (k + 1));
  }
  model::StateSpace ss = model::toStateSpace(tf);
  ss.A /= delay_s;
  ss.B /= delay_s;
  return ss;
}

/// The controller's loop of a channel (states as its gains see them), the delay's Pade
/// approximant in front of the plant input: states [Pade; plant].
DesignLoop channelLoop(Channel c, const Gains& gains, const model::ModelParams& m, DesignModel on,
                       double delay_s) {
  controller::ControllerParams p;
  p.gains = gains;
  p.model = m;
  const controller::OuterLoopController ctl(p);
  const DesignLoop l = c == Channel::kHeave        ? ctl.heaveDesignLoop()
                       : c == Channel::kYaw        ? ctl.yawDesignLoop()
                       : on == DesignModel::kPaper ? ctl.horizontalDesignLoop()
                                                   : ctl.horizontalFullModelLoop();
  if (!(delay_s > 0.0)) return l;
  // The plant's output is what the controller feeds back, F x; closing u = F x closes the loop.
  const model::StateSpace plant{l.A, l.B, l.F, Eigen::MatrixXd::Zero(1, 1)};
  const model::StateSpace s = model::series(padeDelay(delay_s), plant);
  return {s.A, s.B, s.C};
}

bool finiteGains(const Gains& g, Channel c) {
  for (const GainRef& r : gainsOf(c))
    if (!std::isfinite(g.*r.value)) return false;
  return true;
}

/// The root of f between lo and hi (f changes sign there), bisected on log w.
double bisect(const std::function<double(double)>& f, double lo, double hi) {
  const bool lo_negative = f(lo) < 0.0;
  for (int i = 0; i < 50; ++i) {
    const double mid = std::sqrt(lo * hi);
    ((f(mid) < 0.0) == lo_negative ? lo : hi) = mid;
  }
  return std::sqrt(lo * hi);
}

/// T(jw) of a loop without delay, times the exact delay.
Complex response(const DesignLoop& l, double delay_s, double omega) {
  const Complex jw(0.0, omega);
  const Eigen::MatrixXcd jwIA = jw * Eigen::MatrixXcd::Identity(l.A.rows(), l.A.cols()) - l.A.cast<Complex>();
  const Complex L = (l.F.cast<Complex>() * jwIA.partialPivLu().solve(l.B.cast<Complex>()))(0);
  return -L * std::exp(-jw * delay_s);
}

std::string formatPoles(const Eigen::VectorXcd& poles) {
  std::vector<Complex> p(poles.data(), poles.data() + poles.size());
  std::sort(p.begin(), p.end(), [](Complex a, Complex b) { return a.real() > b.real(); });  // slowest first
  std::string s;
  char buf[64];
  for (const Complex& z : p) {
    if (z.imag() < 0.0) continue;  // shown with its conjugate
    if (z.imag() > 0.0)
      std::snprintf(buf, sizeof buf, "%.3f+-%.3fi", z.real(), z.imag());
    else
      std::snprintf(buf, sizeof buf, "%.3f", z.real());
    s += (s.empty() ? "" : ", ") + std::string(buf);
  }
  return s;
}
/// More targets than gains (gain_design.h): a grid over log10 |f| in [-3, log10 kGainLimit] with
/// Table I's signs, candidates by mismatch until one meets the design margins, then a pattern
/// search that keeps them. Writes the channel's gains into g.
void nearestGains(Channel c, const std::vector<Complex>& targets, const model::ModelParams& m, DesignModel on,
                  double delay_s, Gains& g) {
  const std::vector<GainRef> gains = gainsOf(c);
  const size_t n = gains.size();
  const Gains table_i;
  std::vector<double> sign(n);
  for (size_t k = 0; k < n; ++k) sign[k] = table_i.*gains[k].value < 0.0 ? -1.0 : 1.0;
  auto withGains = [&](const std::vector<double>& lg) {
    Gains x = g;
    for (size_t k = 0; k < n; ++k) x.*gains[k].value = sign[k] * std::pow(10.0, lg[k]);
    return x;
  };
  // Mismatch of a stable loop, +inf otherwise.
  auto mismatch = [&](const std::vector<double>& lg) {
    const Eigen::VectorXcd p = closedLoopPoles(c, withGains(lg), m, on, delay_s);
    return p.real().maxCoeff() < 0.0 ? poleMismatch(p, targets) : kInf;
  };
  auto meetsMargins = [&](const std::vector<double>& lg) {
    const Margins mg = loopMargins(c, withGains(lg), m, delay_s);
    return std::abs(mg.gain_margin_db) >= kDesignGainMarginDb && mg.phase_margin_deg >= kDesignPhaseMarginDeg;
  };
  const double lo = -3.0, hi = std::log10(kGainLimit), step0 = (hi - lo) / 56.0;
  std::vector<std::pair<double, std::vector<double>>> grid;
  std::vector<int> idx(n, 0);
  for (;;) {
    std::vector<double> lg(n);
    for (size_t k = 0; k < n; ++k) lg[k] = lo + idx[k] * step0;
    const double e = mismatch(lg);
    if (std::isfinite(e)) grid.emplace_back(e, lg);
    size_t k = 0;
    while (k < n && ++idx[k] > 56) idx[k++] = 0;
    if (k == n) break;
  }
  std::sort(grid.begin(), grid.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  if (grid.empty()) {
    for (size_t k = 0; k < n; ++k) g.*gains[k].value = kNaN;  // nothing stable: refused
    return;
  }
  size_t start = 0;
  while (start < grid.size() && !meetsMargins(grid[start].second)) ++start;
  const bool keep_margins = start < grid.size();
  std::vector<double> best = grid[keep_margins ? start : 0].second;
  double best_e = grid[keep_margins ? start : 0].first;
  for (double step = step0; step > 1e-5;) {
    bool moved = false;
    for (size_t k = 0; k < n && !moved; ++k)
      for (double d : {-step, step}) {
        std::vector<double> lg = best;
        lg[k] = std::min(hi, lg[k] + d);
        const double e = mismatch(lg);
        if (e < best_e && (!keep_margins || meetsMargins(lg))) {
          best = lg;
          best_e = e;
          moved = true;
          break;
        }
      }
    if (!moved) step *= 0.5;
  }
  g = withGains(best);
}
/// Exact placement on the full model is kept when checkGains() would accept the channel.
bool exactKeepsMargins(Channel c, const Gains& g, const model::ModelParams& m, double delay_s) {
  if (!finiteGains(g, c)) return false;
  for (const GainRef& r : gainsOf(c))
    if (std::abs(g.*r.value) > kGainLimit) return false;
  if (!(closedLoopPoles(c, g, m, DesignModel::kFull, delay_s).real().maxCoeff() < 0.0)) return false;
  const Margins mg = loopMargins(c, g, m, delay_s);
  return std::abs(mg.gain_margin_db) >= kMinGainMarginDb && mg.phase_margin_deg >= kMinPhaseMarginDeg;
}
}  // namespace

DesignTargets fullModelTargets() {
  Eigen::VectorXcd p =
      closedLoopPoles(Channel::kHorizontal, Gains{}, model::ModelParams{}, DesignModel::kFull, 0.0);
  std::vector<Complex> v(p.data(), p.data() + p.size());
  std::sort(v.begin(), v.end(), [](Complex a, Complex b) { return std::abs(a) < std::abs(b); });
  DesignTargets t;
  t.horizontal.assign(v.begin(), v.begin() + 3);
  return t;
}

double poleMismatch(const Eigen::VectorXcd& poles, const std::vector<Complex>& targets) {
  double sum = 0.0;
  for (const Complex& t : targets) {
    double d = kInf;
    for (Eigen::Index i = 0; i < poles.size(); ++i) d = std::min(d, std::abs(poles[i] - t));
    sum += (d / std::abs(t)) * (d / std::abs(t));
  }
  return sum;
}

const char* toString(Channel c) {
  switch (c) {
    case Channel::kHorizontal:
      return "x/y";
    case Channel::kHeave:
      return "z";
    case Channel::kYaw:
      break;
  }
  return "yaw";
}

std::vector<Complex> polePair(double bandwidth, double damping) {
  if (!(bandwidth > 0.0) || !(damping > 0.0))
    throw std::invalid_argument("polePair: bandwidth and damping must be > 0");
  const double re = -damping * bandwidth;
  if (damping >= 1.0) {
    const double d = bandwidth * std::sqrt(damping * damping - 1.0);
    return {re + d, re - d};
  }
  const double im = bandwidth * std::sqrt(1.0 - damping * damping);
  return {{re, im}, {re, -im}};
}

namespace {
/// designGains (nearest: true) and placePoles (false).
Gains design(const model::ModelParams& m, const DesignTargets& targets, DesignModel on, double delay_s,
             bool nearest) {
  Gains g;
  for (Channel c : kChannels) {
    const std::vector<Complex>& t = targetsOf(targets, c);
    const std::vector<GainRef> gains = gainsOf(c);
    if (t.size() < gains.size() || (!nearest && t.size() != gains.size()))
      throw std::invalid_argument(std::string(nearest ? "designGains: " : "placePoles: ") + toString(c) +
                                  " needs " + (nearest ? "at least " : "") + std::to_string(gains.size()) +
                                  " target poles, got " + std::to_string(t.size()));
    for (const Complex& s : t) {
      auto conjugate = [&](Complex o) { return std::abs(o - std::conj(s)) <= 1e-9 * std::abs(s); };
      if (std::none_of(t.begin(), t.end(), conjugate))
        throw std::invalid_argument(std::string(nearest ? "designGains: " : "placePoles: ") + toString(c) +
                                  " target has no conjugate");
    }
    if (t.size() > gains.size()) {
      nearestGains(c, t, m, on, delay_s, g);
      continue;
    }
    // A and B do not depend on the gains, and F is linear in them: row k of S is the loop's F
    // with gain k = 1 and the others 0.
    const DesignLoop l = channelLoop(c, g, m, on, delay_s);
    Eigen::MatrixXcd S(gains.size(), l.A.rows());
    for (size_t k = 0; k < gains.size(); ++k) {
      Gains unit{0.0, 0.0, 0.0, 0.0, 0.0};
      unit.*gains[k].value = 1.0;
      S.row(k) = channelLoop(c, unit, m, on, delay_s).F.cast<Complex>();
    }
    // A target s is a closed-loop pole iff F (sI - A)^-1 B = 1: real and imaginary rows per target.
    const int n = l.A.rows(), rows = 2 * static_cast<int>(t.size());
    Eigen::MatrixXd M(rows, gains.size());
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(rows);
    for (size_t i = 0; i < t.size(); ++i) {
      const Eigen::MatrixXcd sIA = t[i] * Eigen::MatrixXcd::Identity(n, n) - l.A.cast<Complex>();
      const Eigen::VectorXcd row = S * sIA.partialPivLu().solve(l.B.cast<Complex>());
      M.row(2 * i) = row.real().transpose();
      M.row(2 * i + 1) = row.imag().transpose();
      rhs(2 * i) = 1.0;
    }
    const Eigen::VectorXd f = M.colPivHouseholderQr().solve(rhs);  // consistent: exact placement
    for (size_t k = 0; k < gains.size(); ++k) g.*gains[k].value = f(k);
    if (nearest && on == DesignModel::kFull && targets.fallback[static_cast<int>(c)] &&
        !exactKeepsMargins(c, g, m, delay_s))
      nearestGains(c, t, m, on, delay_s, g);
  }
  return g;
}
}  // namespace

Gains designGains(const model::ModelParams& m, const DesignTargets& targets, DesignModel on, double delay_s) {
  return design(m, targets, on, delay_s, true);
}

Gains placePoles(const model::ModelParams& m, const DesignTargets& targets, DesignModel on, double delay_s) {
  return design(m, targets, on, delay_s, false);
}

Eigen::VectorXcd closedLoopPoles(Channel c, const Gains& gains, const model::ModelParams& m, DesignModel on,
                                 double delay_s) {
  return channelLoop(c, gains, m, on, delay_s).closedLoop().eigenvalues();
}

Complex loopResponse(Channel c, const Gains& gains, const model::ModelParams& m, double delay_s,
                     double omega) {
  return response(channelLoop(c, gains, m, DesignModel::kFull, 0.0), delay_s, omega);
}

Margins loopMargins(Channel c, const Gains& gains, const model::ModelParams& m, double delay_s) {
  const DesignLoop l = channelLoop(c, gains, m, DesignModel::kFull, 0.0);
  auto T = [&](double w) { return response(l, delay_s, w); };
  Margins r{kInf, kNaN, kInf, kNaN};
  const int per_decade = 400, points = 6 * per_decade + 1;
  auto omega = [&](int i) { return std::pow(10.0, -3.0 + double(i) / per_decade); };
  Complex prev = T(omega(0));
  for (int i = 1; i < points; ++i) {
    const Complex next = T(omega(i));
    const double lo = omega(i - 1), hi = omega(i);
    if (prev.real() < 0.0 && next.real() < 0.0 &&
        (prev.imag() < 0.0) != (next.imag() < 0.0)) {  // arg T = 180 deg
      const double w = bisect([&](double x) { return T(x).imag(); }, lo, hi);
      const double gm = -20.0 * std::log10(std::abs(T(w)));
      if (std::abs(gm) < std::abs(r.gain_margin_db)) {
        r.gain_margin_db = gm;
        r.phase_crossover_rad_s = w;
      }
    }
    if ((std::abs(prev) < 1.0) != (std::abs(next) < 1.0)) {  // |T| = 1
      const double w = bisect([&](double x) { return std::log(std::abs(T(x))); }, lo, hi);
      double pm = 180.0 + std::arg(T(w)) * 180.0 / M_PI;
      if (pm > 180.0) pm -= 360.0;
      if (std::abs(pm) < std::abs(r.phase_margin_deg)) {
        r.phase_margin_deg = pm;
        r.gain_crossover_rad_s = w;
      }
    }
    prev = next;
  }
  return r;
}

GainAnalysis analyzeGains(const Gains& gains, const model::ModelParams& m, double delay_s) {
  GainAnalysis a{gains, delay_s, {}};
  for (Channel c : kChannels) {
    if (!finiteGains(gains, c)) {
      a.channels.push_back({c, Eigen::VectorXcd(), {kNaN, kNaN, kNaN, kNaN}});
      continue;
    }
    a.channels.push_back(
        {c, closedLoopPoles(c, gains, m, DesignModel::kFull, delay_s), loopMargins(c, gains, m, delay_s)});
  }
  return a;
}

GainCheck checkGains(const GainAnalysis& a) {
  char line[256];
  const double delay_ms = 1e3 * a.delay_s;
  auto refuse = [&](const ChannelAnalysis& ch, const char* what) {
    return GainCheck{false, std::string("gains refused: ") + toString(ch.channel) + " " + what};
  };
  std::string summary;
  for (const ChannelAnalysis& ch : a.channels) {
    for (const GainRef& r : gainsOf(ch.channel)) {
      const double f = a.gains.*r.value;
      if (!std::isfinite(f)) {
        std::snprintf(line, sizeof line, "gain %s = %g is not finite", r.name, f);
        return refuse(ch, line);
      }
      if (std::abs(f) > kGainLimit) {
        std::snprintf(line, sizeof line,
                      "gain %s = %g is outside the controller's range [%g, %g] (cfg/Controller.cfg)", r.name,
                      f, -kGainLimit, kGainLimit);
        return refuse(ch, line);
      }
    }
    Eigen::Index slowest = 0;
    const double max_real = ch.poles.real().maxCoeff(&slowest);
    if (!(max_real < 0.0)) {
      std::snprintf(line, sizeof line, "closed loop is unstable (pole %.3f%+.3fi, delay %.0f ms)", max_real,
                    ch.poles[slowest].imag(), delay_ms);
      return refuse(ch, line);
    }
    const Margins& mg = ch.margins;
    if (!(std::abs(mg.gain_margin_db) >= kMinGainMarginDb)) {
      std::snprintf(line, sizeof line, "gain margin %.2f dB, under %.0f dB (at %.3f rad/s, delay %.0f ms)",
                    mg.gain_margin_db, kMinGainMarginDb, mg.phase_crossover_rad_s, delay_ms);
      return refuse(ch, line);
    }
    if (!(mg.phase_margin_deg >= kMinPhaseMarginDeg)) {
      std::snprintf(line, sizeof line, "phase margin %.1f deg, under %.0f deg (at %.3f rad/s, delay %.0f ms)",
                    mg.phase_margin_deg, kMinPhaseMarginDeg, mg.gain_crossover_rad_s, delay_ms);
      return refuse(ch, line);
    }
    std::snprintf(line, sizeof line, "%s%s %.1f dB / %.1f deg", summary.empty() ? "" : ", ",
                  toString(ch.channel), mg.gain_margin_db, mg.phase_margin_deg);
    summary += line;
  }
  std::snprintf(line, sizeof line, " (delay %.0f ms)", delay_ms);
  return {true, "gains accepted: margins " + summary + line};
}

std::string gainsYaml(const GainAnalysis& a) {
  const GainCheck check = checkGains(a);
  if (!check.ok) throw std::invalid_argument(check.message);
  char line[512];
  std::string out =
      "# Outer-loop controller gains (cfg/Controller.cfg), from uav_indoor_nav::ident::gainsYaml.\n"
      "# Load into the controller nodelet's private namespace: <rosparam command=\"load\" file=\"...\"/>.\n";
  std::snprintf(line, sizeof line, "# Full identified model, actuator delay %.1f ms:\n", 1e3 * a.delay_s);
  out += line;
  for (const ChannelAnalysis& ch : a.channels) {
    const Margins& mg = ch.margins;
    std::snprintf(
        line, sizeof line,
        "#   %s: gain margin %.2f dB at %.3f rad/s, phase margin %.1f deg at %.3f rad/s; poles %s\n",
        toString(ch.channel), mg.gain_margin_db, mg.phase_crossover_rad_s, mg.phase_margin_deg,
        mg.gain_crossover_rad_s, formatPoles(ch.poles).c_str());
    out += line;
  }
  // Fixed point: rosparam's YAML reader (PyYAML) reads an exponent without a '.' as a string.
  for (Channel c : kChannels)
    for (const GainRef& r : gainsOf(c)) {
      std::snprintf(line, sizeof line, "%s: %.8f\n", r.name, a.gains.*r.value);
      out += line;
    }
  return out;
}

}  // namespace ident
}  // namespace uav_indoor_nav
