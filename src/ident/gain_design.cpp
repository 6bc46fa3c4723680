#include "uav_indoor_nav/ident/gain_design.h"

#include <cmath>
#include <fstream>
#include <iomanip>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "uav_indoor_nav/model/state_space.h"

namespace uav_indoor_nav {
namespace ident {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
using cd = std::complex<double>;

// s^2 + a1 s + a0 from two poles (a real pair or a complex-conjugate pair).
void quadratic(const std::complex<double> p[2], double& a1, double& a0) {
  a1 = -(p[0] + p[1]).real();
  a0 = (p[0] * p[1]).real();
}

Eigen::VectorXcd eig(const Eigen::MatrixXd& A) { return Eigen::EigenSolver<Eigen::MatrixXd>(A).eigenvalues(); }

using Poly = std::vector<double>;  // descending powers of s
Poly mul(const Poly& a, const Poly& b) {
  Poly c(a.size() + b.size() - 1, 0.0);
  for (std::size_t i = 0; i < a.size(); ++i)
    for (std::size_t j = 0; j < b.size(); ++j) c[i + j] += a[i] * b[j];
  return c;
}
Poly sub(Poly a, Poly b) {
  while (a.size() < b.size()) a.insert(a.begin(), 0.0);
  while (b.size() < a.size()) b.insert(b.begin(), 0.0);
  for (std::size_t i = 0; i < a.size(); ++i) a[i] -= b[i];
  return a;
}
Eigen::VectorXcd roots(Poly p) {
  while (p.size() > 1 && std::abs(p.front()) < 1e-300) p.erase(p.begin());
  const int n = static_cast<int>(p.size()) - 1;
  if (n < 1) return Eigen::VectorXcd();
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(n, n);
  for (int j = 0; j < n; ++j) C(0, j) = -p[j + 1] / p[0];
  for (int i = 1; i < n; ++i) C(i, i - 1) = 1.0;
  return eig(C);
}
// Second-order Pade approximation of e^{-s tau}: num, den.
void pade2(double tau, Poly& num, Poly& den) {
  num = {tau * tau / 12.0, -tau / 2.0, 1.0};
  den = {tau * tau / 12.0, tau / 2.0, 1.0};
  if (tau <= 0.0) num = den = {1.0};
}

// The plants as seen by each loop's gains (regulation, u = F x): output per stick N/D.
struct Plant {
  Poly num, den;
  std::complex<double> at(std::complex<double> s) const {
    auto ev = [s](const Poly& c) {
      std::complex<double> v = 0.0;
      for (double k : c) v = v * s + k;
      return v;
    };
    return ev(num) / ev(den);
  }
};
Plant horizontalPlant(const model::ModelParams& m) {  // position per stick: H1 H2 / s
  return {mul(m.h1.num, {m.h2_gain}), mul(mul(m.h1.den, {1.0, m.h2_pole}), {1.0, 0.0})};
}
Plant heavePlant(const model::ModelParams& m) { return {{-m.h5_gain}, {1.0, m.h5_pole, 0.0}}; }  // height (up)
Plant yawPlant(const model::ModelParams& m) { return {{m.h4_gain}, {1.0, 0.0}}; }                 // NED yaw

// Closed-loop poles of 1 - C(s) P(s) e^{-s tau} = 0 with C = c0 + c1 s (Pade for the delay).
Eigen::VectorXcd closedLoopPoles(const Plant& p, double c0, double c1, double tau) {
  Poly pn, pd;
  pade2(tau, pn, pd);
  return roots(sub(mul(p.den, pd), mul(mul({c1, c0}, p.num), pn)));
}


std::string poleList(const Eigen::VectorXcd& p) {
  std::ostringstream o;
  o << std::fixed << std::setprecision(3);
  for (int i = 0; i < p.size(); ++i) {
    if (p[i].imag() < -1e-9) continue;  // the conjugate is printed with its pair
    if (o.tellp() > 0) o << ", ";
    o << p[i].real();
    if (p[i].imag() > 1e-9) o << " +- " << p[i].imag() << "i";
  }
  return o.str();
}
}  // namespace

DesignTargets DesignTargets::paper() {
  DesignTargets t;
  t.xy[0] = -1.280;
  t.xy[1] = -1.273;
  t.z[0] = cd(-0.660, 0.494);
  t.z[1] = cd(-0.660, -0.494);
  t.yaw = -1.667;
  return t;
}

DesignTargets DesignTargets::fromBandwidth(double w, double zeta) {
  if (!(w > 0.0 && w <= 20.0)) throw std::invalid_argument("design: bandwidth " + std::to_string(w) + " rad/s out of range (0, 20]");
  if (!(zeta > 0.0 && zeta <= 2.0)) throw std::invalid_argument("design: damping " + std::to_string(zeta) + " out of range (0, 2]");
  DesignTargets t;
  const cd root = std::sqrt(cd(zeta * zeta - 1.0, 0.0));
  t.xy[0] = t.z[0] = w * (-zeta + root);
  t.xy[1] = t.z[1] = w * (-zeta - root);
  t.yaw = -w;
  return t;
}

Margins loopMargins(const std::function<std::complex<double>(double w)>& L) {
  Margins m;
  m.gain_margin_db = kInf;
  m.phase_margin_deg = kInf;
  const int n = 8000;
  double prev_w = 0.0, prev_mag = 0.0, prev_ph = 0.0;
  for (int i = 0; i < n; ++i) {
    const double w = 1e-3 * std::pow(1e6, static_cast<double>(i) / (n - 1));
    const cd l = L(w);
    const double mag = std::abs(l);
    double ph = std::arg(l) * 180.0 / M_PI;
    if (i > 0) ph += 360.0 * std::round((prev_ph - ph) / 360.0);  // unwrap
    if (i > 0) {
      if ((prev_mag - 1.0) * (mag - 1.0) <= 0.0 && prev_mag != mag) {  // gain crossover
        const double f = (1.0 - prev_mag) / (mag - prev_mag);
        const double phc = prev_ph + f * (ph - prev_ph);
        double pm = 180.0 + phc;
        pm -= 360.0 * std::floor((pm + 180.0) / 360.0);  // into [-180, 180)
        if (pm < m.phase_margin_deg) {
          m.phase_margin_deg = pm;
          m.crossover_rad_s = prev_w + f * (w - prev_w);
        }
      }
      // Phase crossings of -180 + k 360.
      const double k = std::floor((prev_ph + 180.0) / 360.0), k2 = std::floor((ph + 180.0) / 360.0);
      if (k != k2) {
        const double target = -180.0 + 360.0 * std::max(k, k2);
        const double f = (target - prev_ph) / (ph - prev_ph);
        const double magc = prev_mag + f * (mag - prev_mag);
        const double gm = -20.0 * std::log10(magc);
        if (gm < m.gain_margin_db) {
          m.gain_margin_db = gm;
          m.phase_crossover_rad_s = prev_w + f * (w - prev_w);
        }
      }
    }
    prev_w = w;
    prev_mag = mag;
    prev_ph = ph;
  }
  return m;
}

GainDesign analyseGains(const controller::Gains& g, const model::ModelParams& m, double delay_s,
                        double min_gm_db, double min_pm_deg) {
  GainDesign d;
  d.gains = g;
  controller::ControllerParams cp;
  cp.gains = g;
  cp.model = m;
  const controller::OuterLoopController c(cp);
  const cd j(0.0, 1.0);
  auto delay = [&](double w) { return std::polar(1.0, -w * delay_s); };
  d.xy.name = "x/y";
  d.xy.design_poles = eig(c.horizontalDesignLoop().closedLoop());
  d.xy.full_poles = closedLoopPoles(horizontalPlant(m), g.f1, g.f2, delay_s);
  d.xy.margins = loopMargins([&](double w) {
    const cd s = j * w;
    return -(g.f1 + g.f2 * s) / s * m.h1.evaluate(s) * m.h2_gain / (s + m.h2_pole) * delay(w);
  });
  d.z.name = "z";
  d.z.design_poles = eig(c.heaveDesignLoop().closedLoop());
  d.z.full_poles = closedLoopPoles(heavePlant(m), g.f3, g.f4, delay_s);
  d.z.margins = loopMargins([&](double w) {
    const cd s = j * w;
    return -(g.f3 + g.f4 * s) / s * (-m.h5_gain) / (s + m.h5_pole) * delay(w);
  });
  d.yaw.name = "yaw";
  d.yaw.design_poles = eig(c.yawDesignLoop().closedLoop());
  d.yaw.full_poles = closedLoopPoles(yawPlant(m), g.f5, 0.0, delay_s);
  d.yaw.margins = loopMargins([&](double w) { return -g.f5 * m.h4_gain / (j * w) * delay(w); });
  for (const LoopReport* l : {&d.xy, &d.z, &d.yaw}) {
    std::ostringstream e;
    e << std::fixed << std::setprecision(1);
    if (!(l->margins.gain_margin_db >= min_gm_db))
      e << "margins fail: the " << l->name << " loop has a gain margin of " << l->margins.gain_margin_db << " dB (need >= "
        << min_gm_db << " dB)";
    else if (!(l->margins.phase_margin_deg >= min_pm_deg))
      e << "margins fail: the " << l->name << " loop has a phase margin of " << l->margins.phase_margin_deg
        << " deg (need >= " << min_pm_deg << " deg)";
    for (int i = 0; i < l->full_poles.size() && e.str().empty(); ++i)
      if (!(l->full_poles[i].real() < 0.0)) e << "margins fail: the " << l->name << " loop is unstable on the full model";
    if (!e.str().empty()) {
      d.margin_failure = e.str();
      break;
    }
  }
  return d;
}

GainDesign designGains(const model::ModelParams& m, double delay_s, const DesignTargets& t, double min_gm_db,
                       double min_pm_deg) {
  // The paper's way. x/y on H3 = k3/(s + p2), p' = v:  s^2 + (p2 - k3 f2) s - k3 f1.
  controller::Gains g;
  const double k3 = model::designH3(m).num[0];
  double a1, a0;
  quadratic(t.xy, a1, a0);
  g.f2 = (m.h2_pole - a1) / k3;
  g.f1 = -a0 / k3;
  // z on the climb rate c' = -p5 c + k5 u, k5 = -h5_gain:  s^2 + (p5 - k5 f4) s - k5 f3.
  quadratic(t.z, a1, a0);
  const double k5 = -m.h5_gain;
  g.f4 = (m.h5_pole - a1) / k5;
  g.f3 = -a0 / k5;
  // yaw on H4 = k4/s:  s - k4 f5.
  g.f5 = t.yaw / m.h4_gain;
  return analyseGains(g, m, delay_s, min_gm_db, min_pm_deg);
}

std::string describe(const GainDesign& d) {
  std::ostringstream o;
  o << std::setprecision(4) << "gains F = (" << d.gains.f1 << ", " << d.gains.f2 << ", " << d.gains.f3 << ", " << d.gains.f4
    << ", " << d.gains.f5 << ")\n";
  for (const LoopReport* l : {&d.xy, &d.z, &d.yaw}) {
    o << std::fixed << std::setprecision(1);
    o << l->name << ": closed-loop poles on the design model " << poleList(l->design_poles) << "; on the full model with the delay "
      << poleList(l->full_poles) << "; gain margin " << l->margins.gain_margin_db << " dB";
    if (std::isfinite(l->margins.gain_margin_db)) o << " at " << std::setprecision(2) << l->margins.phase_crossover_rad_s << " rad/s";
    o << std::setprecision(1) << ", phase margin " << l->margins.phase_margin_deg << " deg";
    if (std::isfinite(l->margins.phase_margin_deg)) o << " at " << std::setprecision(2) << l->margins.crossover_rad_s << " rad/s";
    o << "\n";
  }
  return o.str();
}

void writeGainsFile(const std::string& path, const std::string& name, const GainDesign& d, const model::ModelParams& m,
                    const std::string& comment) {
  std::ofstream f(path);
  if (!f) throw std::runtime_error("cannot write the gains file " + path);
  f << std::setprecision(10);
  f << "# Controller gains (controller_gains:=" << path << "), written by design_gains.\n";
  std::istringstream lines(comment + "\n" + describe(d));
  for (std::string line; std::getline(lines, line);)
    if (!line.empty()) f << "# " << line << "\n";
  f << "name: " << name << "\n";
  f << "f1: " << d.gains.f1 << "    # horizontal position [stick/m]\n";
  f << "f2: " << d.gains.f2 << "    # horizontal velocity [stick/(m/s)]\n";
  f << "f3: " << d.gains.f3 << "    # height, up positive [stick/m]\n";
  f << "f4: " << d.gains.f4 << "    # climb rate, up positive [stick/(m/s)]\n";
  f << "f5: " << d.gains.f5 << "    # NED yaw [stick/rad]\n";
  f << "# The design model (vehicle-file keys), used by the feed-forward.\n";
  f << "h1_num: [" << m.h1.num[0] << "]\n";
  f << "h1_den: [";
  for (std::size_t i = 0; i < m.h1.den.size(); ++i) f << (i ? ", " : "") << m.h1.den[i];
  f << "]\n";
  f << "h2_gain: " << m.h2_gain << "\nh2_pole_per_s: " << m.h2_pole << "\nh4_gain: " << m.h4_gain
    << "\nh5_gain: " << m.h5_gain << "\nh5_pole_per_s: " << m.h5_pole << "\n";
  if (!f) throw std::runtime_error("cannot write the gains file " + path);
}

}  // namespace ident
}  // namespace uav_indoor_nav
