#include "uav_indoor_nav/ident/identification.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace uav_indoor_nav {
namespace ident {

namespace {
Record slice(double dt, const std::vector<double>& u, const std::vector<double>& y, std::size_t b, std::size_t e) {
  Record r;
  r.dt = dt;
  r.u.assign(u.begin() + b, u.begin() + e);
  r.y.assign(y.begin() + b, y.begin() + e);
  return r;
}

// The same high-pass on input and output (y = H u still holds): takes out the slow content a
// measured input carries besides the dynamics (AHRS tilt error, drafts) below w_c [rad/s].
std::vector<double> highPass(const std::vector<double>& x, double dt, double wc) {
  const model::TransferFunction hp{{1.0, 0.0, 0.0}, {1.0, std::sqrt(2.0) * wc, wc * wc}};
  const model::StateSpace sd = model::discretizeZoh(model::toStateSpace(hp), dt);
  Eigen::VectorXd s = Eigen::VectorXd::Zero(sd.order());
  std::vector<double> y(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    y[i] = (sd.C * s)(0, 0) + sd.D(0, 0) * x[i];
    s = sd.A * s + sd.B * x[i];
  }
  return y;
}

PairResult identifyPair(const std::string& name, Structure s, bool delay, bool stick_input, const ChannelData& d,
                        const std::vector<double>& u, const std::vector<double>& y, const IdentifyConfig& c,
                        std::string& error) {
  PairResult p;
  p.name = name;
  p.frf = estimateFrequencyResponse(slice(d.dt, u, y, d.fit_begin, d.fit_end), c.frf);
  FitConfig fc;
  fc.structure = s;
  fc.fit_delay = delay;
  fc.min_coherence = c.min_coherence;
  const double mc = meanCoherence(p.frf);
  if (mc < c.min_mean_coherence) {
    std::ostringstream e;
    e << toString(d.channel) << " " << name << ": mean coherence^2 " << mc << " < " << c.min_mean_coherence
      << " over " << c.frf.f_min_hz << "-" << c.frf.f_max_hz << " Hz: the sweep is too short or too small for coherence";
    error = e.str();
    return p;
  }
  p.fit = fitTransferFunction(p.frf, fc);
  if (!p.fit.ok) {
    error = std::string(toString(d.channel)) + " " + name + ": " + p.fit.error;
    return p;
  }
  // Then the output error over the fit part, from the frequency-domain values.
  // Only for the stick as input: the output error assumes an exact input, and a measured angle
  // (AHRS noise, slow tilt error) would bias it, where the cross-spectral estimate is not.
  p.fit_frequency_domain = p.fit;
  if (stick_input) {
    refineInTimeDomain(p.fit, slice(d.dt, u, y, d.fit_begin, d.fit_end), delay);
  } else {
    const double wc = 2.0 * M_PI * c.frf.f_min_hz / 3.0;
    FitResult td = p.fit;
    refineInTimeDomain(td, slice(d.dt, highPass(u, d.dt, wc), highPass(y, d.dt, wc), d.fit_begin, d.fit_end), delay);
    // Kept only if its delay agrees with the frequency response's (within 3 of its 95 % interval
    // + 5 ms): angle -> velocity has no delay of its own, and an output error that needs one is
    // explaining slow disturbances (drafts, tilt error) through the model.
    const double ci = p.fit.ci95.back();
    if (td.time_domain && std::isfinite(ci) && std::abs(td.delay_s - p.fit.delay_s) <= 3.0 * ci + 0.005) {
      p.fit = td;
    } else if (td.time_domain) {
      std::ostringstream n;
      n << "time-domain refinement not kept (its delay " << td.delay_s << " s disagrees with the frequency response's "
        << p.fit.delay_s << " +- " << ci << " s)";
      p.note = n.str();
    }
  }
  Record whole;
  whole.dt = d.dt;
  whole.u = u;
  whole.y = y;
  p.vaf_percent = varianceAccountedFor(p.fit.tf, p.fit.delay_s, whole, d.val_begin, d.val_end);
  return p;
}
}  // namespace

ChannelResult identifyChannel(const ChannelData& d, const IdentifyConfig& c_in) {
  ChannelResult out;
  // A short sweep gets shorter windows (at least three of them), so fewer averages.
  IdentifyConfig c = c_in;
  if (d.fit_end > d.fit_begin) c.frf.min_window_s = std::min(c.frf.min_window_s, (d.fit_end - d.fit_begin) * d.dt / 3.0);
  out.channel = d.channel;
  const bool horizontal = d.channel == Channel::kLat || d.channel == Channel::kLon;
  const std::size_t n = d.stick.size();
  std::ostringstream e;
  if (n == 0 || d.response.size() != n || (horizontal && d.angle.size() != n))
    e << toString(d.channel) << ": the signals are empty or of unequal lengths";
  else if (!(d.fit_begin < d.fit_end && d.fit_end <= n && d.val_begin <= d.val_end && d.val_end <= n))
    e << toString(d.channel) << ": the fit and held-out parts are not inside the record";
  else if ((d.fit_end - d.fit_begin) * d.dt < c.min_fit_s)
    e << toString(d.channel) << ": the sweep lasted " << (d.fit_end - d.fit_begin) * d.dt << " s (need >= " << c.min_fit_s
      << " s): too short";
  else if ((d.fit_end - d.fit_begin) * d.dt < 2.0 * std::max(c.frf.min_window_s, c.frf.cycles_per_window / c.frf.f_max_hz))
    e << toString(d.channel) << ": the sweep is too short for the frequency-response windows";
  if (!e.str().empty()) {
    out.error = e.str();
    return out;
  }
  // No held-out PRBS (the excitation stopped before it): hold out the sweep's last 20 % instead.
  ChannelData dd = d;
  if (dd.val_end <= dd.val_begin) {
    dd.val_end = dd.fit_end;
    dd.fit_end = dd.fit_begin + (dd.fit_end - dd.fit_begin) * 4 / 5;
    dd.val_begin = dd.fit_end;
    out.held_out_note = "held out: the sweep's last 20 % (no PRBS part: the excitation stopped before it)";
  }
  std::string err;
  try {
    if (horizontal) {
      out.pairs.push_back(identifyPair("stick->angle", Structure::kFourthOrder, true, true, dd, dd.stick, d.angle, c, err));
      if (err.empty())
        out.pairs.push_back(identifyPair("angle->velocity", Structure::kFirstOrder, true, false, dd, dd.angle, dd.response, c, err));
    } else if (d.channel == Channel::kCol) {
      // H5 maps collective to DOWN velocity with a negative gain: fit collective -> climb rate
      // (positive gain) and flip the sign when writing the model.
      std::vector<double> climb(dd.response.size());
      for (std::size_t i = 0; i < climb.size(); ++i) climb[i] = -dd.response[i];
      out.pairs.push_back(identifyPair("stick->climb_rate", Structure::kFirstOrder, true, true, dd, dd.stick, climb, c, err));
    } else {
      out.pairs.push_back(identifyPair("stick->yaw", Structure::kIntegrator, true, true, dd, dd.stick, d.response, c, err));
    }
  } catch (const std::exception& ex) {
    err = std::string(toString(d.channel)) + ": " + ex.what();
  }
  out.error = err;
  return out;
}

H1Figures h1Figures(const model::TransferFunction& h1) {
  H1Figures f;
  const Eigen::VectorXcd p = model::toStateSpace(h1).poles();
  std::vector<double> reals;
  for (int i = 0; i < p.size(); ++i) {
    if (std::abs(p[i].imag()) > 1e-9) {
      f.wn = std::abs(p[i]);
      f.zeta = -p[i].real() / f.wn;
    } else {
      reals.push_back(-p[i].real());
    }
  }
  std::sort(reals.begin(), reals.end());
  if (reals.size() >= 2) {
    f.b = reals[0];
    f.a = reals[reals.size() - 1];
  }
  f.dc = h1.evaluate(0.0).real();
  return f;
}

model::VehicleParams toVehicle(const std::vector<ChannelResult>& results, std::vector<std::string>& missing,
                               double& delay_s) {
  model::VehicleParams v;
  v.name = "identified";
  delay_s = 0.0;
  bool h1 = false, h5 = false, h4 = false;
  auto use = [&](Channel ch) -> const ChannelResult* {
    for (const auto& r : results)
      if (r.channel == ch && r.ok()) return &r;
    return nullptr;
  };
  const ChannelResult* horiz = use(Channel::kLat);
  if (!horiz) horiz = use(Channel::kLon);
  if (horiz && horiz->pairs.size() == 2) {
    v.model.h1 = horiz->pairs[0].fit.tf;
    v.model.h2_gain = horiz->pairs[1].fit.value("k");
    v.model.h2_pole = horiz->pairs[1].fit.value("p");
    delay_s = std::max(delay_s, horiz->pairs[0].fit.delay_s);
    h1 = true;
  }
  if (const ChannelResult* r = use(Channel::kCol)) {
    v.model.h5_gain = -r->pairs[0].fit.value("k");
    v.model.h5_pole = r->pairs[0].fit.value("p");
    delay_s = std::max(delay_s, r->pairs[0].fit.delay_s);
    h5 = true;
  }
  if (const ChannelResult* r = use(Channel::kPed)) {
    v.model.h4_gain = r->pairs[0].fit.value("k");
    delay_s = std::max(delay_s, r->pairs[0].fit.delay_s);
    h4 = true;
  }
  missing.clear();
  if (!h1) missing.push_back("H1/H2 (lat or lon)");
  if (!h5) missing.push_back("H5 (col)");
  if (!h4) missing.push_back("H4 (ped)");
  return v;
}

std::vector<std::pair<std::string, double>> compareWithVehicle(const ChannelResult& r, const model::ModelParams& t) {
  std::vector<std::pair<std::string, double>> out;
  auto rel = [](double a, double b) { return std::abs(a / b - 1.0); };
  if (!r.ok()) return out;
  if (r.channel == Channel::kLat || r.channel == Channel::kLon) {
    const H1Figures f = h1Figures(r.pairs[0].fit.tf), g = h1Figures(t.h1);
    out.push_back({"h1_wn", rel(f.wn, g.wn)});
    out.push_back({"h1_zeta", rel(f.zeta, g.zeta)});
    out.push_back({"h1_fast_pole", rel(f.a, g.a)});
    out.push_back({"h1_slow_pole", rel(f.b, g.b)});
    out.push_back({"h1_dc_gain", rel(f.dc, g.dc)});
    out.push_back({"h2_pole", rel(r.pairs[1].fit.value("p"), t.h2_pole)});
    out.push_back({"h2_dc_gain", rel(r.pairs[1].fit.dc_gain, t.h2_gain / t.h2_pole)});
  } else if (r.channel == Channel::kCol) {
    out.push_back({"h5_pole", rel(r.pairs[0].fit.value("p"), t.h5_pole)});
    out.push_back({"h5_dc_gain", rel(r.pairs[0].fit.dc_gain, -t.h5_gain / t.h5_pole)});
  } else {
    out.push_back({"h4_gain", rel(r.pairs[0].fit.value("k"), t.h4_gain)});
  }
  return out;
}

}  // namespace ident
}  // namespace uav_indoor_nav
