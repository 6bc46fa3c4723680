#include "uav_indoor_nav/ident/identify.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>

namespace uav_indoor_nav {
namespace ident {

namespace {
using Complex = std::complex<double>;

std::string fmt(const char* f, double a) {
  char b[64];
  std::snprintf(b, sizeof b, f, a);
  return b;
}

std::vector<double> slice(const std::vector<double>& v, size_t a, size_t b) {
  return std::vector<double>(v.begin() + a, v.begin() + b);
}

double mean(const std::vector<double>& v) {
  double m = 0.0;
  for (double x : v) m += x / v.size();
  return m;
}

// The fit's response as the data sees it: H(jw) e^{-jw tau}, times the hold's main term
// (1 - e^{-jwT}) / (jwT) for a held input.
Complex fitResponse(const TfFit& f, double f_hz) {
  const double w = 2.0 * M_PI * f_hz;
  Complex h = f.transferFunction().evaluate(Complex(0.0, w)) * std::polar(1.0, -w * f.delay.value);
  if (f.input_held) {
    const double T = 1.0 / f.sample_rate_hz;
    h *= (1.0 - std::polar(1.0, -w * T)) / Complex(0.0, w * T);
  }
  return h;
}

struct Pair {
  const char* name;
  std::string input, output;
  TfStructure structure;
  bool held, difference, delay, velocity;
};

// Frequency response on the sweep window, fit, VAF on the PRBS window. Returns "" or the error.
std::string identifyPair(const ChannelRecord& rec, const IdentifyConfig& c, const Pair& p, Identified* id) {
  id->name = p.name;
  id->input = p.input;
  id->output = p.output;
  const std::vector<double>& in = p.velocity ? rec.output : rec.stick;
  const std::vector<double>& out = p.velocity ? rec.velocity : rec.output;
  const std::string what = std::string(toString(rec.channel)) + ": " + p.name + " (" + p.input + " -> " +
                           p.output + "): ";
  const double fs = rec.sample_rate_hz, sweep_s = rec.sweep.size() / fs;
  const double segment_s = std::min(p.velocity ? c.velocity_segment_s : c.segment_s, sweep_s / 2.5);
  SpectralConfig sc;
  sc.sample_rate_hz = fs;
  sc.segment_samples = static_cast<int>(std::lround(segment_s * fs));
  sc.difference = p.difference;
  sc.points = c.points;
  sc.f_min_hz = std::max(c.f_min_hz, (p.velocity ? 2.0 : c.min_bins) * fs / sc.segment_samples * (1.0 + 1e-9));
  sc.f_max_hz = std::min(p.velocity ? c.velocity_f_max_hz : c.f_max_hz, 0.45 * fs);
  if (!(sc.f_min_hz < sc.f_max_hz))
    return what + "the sweep's " + fmt("%.1f", sweep_s) + " s leave no band (lowest frequency " +
           fmt("%.3f", sc.f_min_hz) + " Hz is above " + fmt("%.3f", sc.f_max_hz) + " Hz)";
  const size_t a = rec.sweep.begin, b = rec.sweep.end;
  id->response = estimateFrequencyResponse(slice(rec.excitation, a, b), slice(in, a, b), slice(out, a, b), sc);
  if (!id->response.ok()) return what + "sweep window: " + id->response.error;
  FitConfig fc;
  fc.structure = p.structure;
  fc.fit_delay = p.delay;
  fc.input_held = p.held;
  fc.min_coherence = c.min_coherence;
  id->fit = fitTransferFunction(id->response, fc);
  if (!id->fit.ok()) {
    std::string e = what + id->fit.error;
    if (id->fit.error.find("points have coherence") != std::string::npos)
      e += " (excitation too small for the noise, or the sweep too short)";
    return e;
  }
  // VAF on the PRBS window: the fit driven by the measured input, de-meaned over the simulated
  // span, from a warm-up before the window (none for the integrator: its state is an offset).
  const size_t warm = p.structure == TfStructure::kIntegrator
                          ? 0
                          : std::min(rec.prbs.begin, static_cast<size_t>(std::lround(c.vaf_warmup_s * fs)));
  const size_t s0 = rec.prbs.begin - warm;
  std::vector<double> u = slice(in, s0, rec.prbs.end);
  const double u0 = mean(u);
  for (double& v : u) v -= u0;
  const std::vector<double> y_sim = simulate(id->fit, u);
  id->prbs_measured = slice(out, rec.prbs.begin, rec.prbs.end);
  id->prbs_simulated.assign(y_sim.begin() + warm, y_sim.end());
  id->prbs_t0_s = rec.t0_s + rec.prbs.begin / fs;
  id->vaf_percent = varianceAccountedFor(id->prbs_measured, id->prbs_simulated);
  if (!std::isfinite(id->vaf_percent))
    return what + "no variance accounted for on the PRBS window (the output is constant)";
  return "";
}

bool allZero(const std::vector<double>& v, const Window& w) {
  for (size_t k = w.begin; k < w.end; ++k)
    if (v[k] != 0.0) return false;
  return true;
}

std::string interval(const Estimate& e, const char* f) {
  return "{value: " + fmt(f, e.value) + ", lo95: " + fmt(f, e.lo95) + ", hi95: " + fmt(f, e.hi95) + "}";
}

std::string yamlNumber(double v, const char* f = "%.8g") {
  if (std::isnan(v)) return ".nan";
  if (std::isinf(v)) return v > 0 ? ".inf" : "-.inf";
  return fmt(f, v);
}

// One line of a fit for comments and the table.
std::string fitLine(const Identified& id) {
  const TfFit& f = id.fit;
  std::string s = id.name + " " + id.input + " -> " + id.output + ":";
  switch (f.structure) {
    case TfStructure::kFourthOrder:
      s += " wn " + fmt("%.3f", f.natural_frequency.value) + " rad/s, zeta " + fmt("%.3f", f.damping.value) +
           ", poles -" + fmt("%.3f", f.slow_pole.value) + " -" + fmt("%.3f", f.fast_pole.value);
      break;
    case TfStructure::kFirstOrder:
      s += " K " + fmt("%.4g", f.gain.value) + ", pole -" + fmt("%.4g", f.pole.value);
      break;
    case TfStructure::kIntegrator:
      s += " K " + fmt("%.4g", f.gain.value) + " (/s)";
      break;
  }
  s += ", DC " + fmt("%.4g", f.dc.value) + " [" + fmt("%.4g", f.dc.lo95) + ", " + fmt("%.4g", f.dc.hi95) + "]";
  if (f.delay.value > 0.0) s += ", delay " + fmt("%.1f", 1e3 * f.delay.value) + " ms";
  s += ", " + std::to_string(f.points) + " coherent points, VAF " + fmt("%.1f", id.vaf_percent) + " %";
  return s;
}
}  // namespace

std::string IdentifyConfig::check() const {
  if (!(segment_s > 0.0 && velocity_segment_s > 0.0)) return "segment_s and velocity_segment_s must be > 0";
  if (!(min_sweep_s > 0.0 && min_prbs_s > 0.0)) return "min_sweep_s and min_prbs_s must be > 0";
  if (!(f_min_hz > 0.0 && f_min_hz < f_max_hz && velocity_f_max_hz > f_min_hz))
    return "band f_min_hz = " + std::to_string(f_min_hz) + " .. f_max_hz = " + std::to_string(f_max_hz) +
           " (velocity " + std::to_string(velocity_f_max_hz) + ") is empty";
  if (points < 2) return "points = " + std::to_string(points) + " below 2";
  if (!(min_bins >= 2.0)) return "min_bins = " + std::to_string(min_bins) + " below 2";
  if (!(vaf_warmup_s >= 0.0)) return "vaf_warmup_s must be >= 0";
  return "";
}

ChannelResult identifyChannel(const ChannelRecord& rec, const IdentifyConfig& c) {
  ChannelResult r;
  r.channel = rec.channel;
  const std::string ch = toString(rec.channel);
  auto fail = [&](const std::string& e) {
    r.error = e;
    return r;
  };
  if (!c.check().empty()) return fail("identify config: " + c.check());
  const bool horizontal = rec.channel == StickChannel::kLat || rec.channel == StickChannel::kLon;
  const size_t n = rec.stick.size();
  if (!(rec.sample_rate_hz > 0.0)) return fail(ch + ": sample rate " + std::to_string(rec.sample_rate_hz) + " Hz");
  if (rec.excitation.size() != n || rec.output.size() != n || (horizontal && rec.velocity.size() != n))
    return fail(ch + ": the series differ in length");
  for (const Window* w : {&rec.sweep, &rec.prbs})
    if (w->end > n || w->begin >= w->end) return fail(ch + ": a window lies outside the record");
  const double fs = rec.sample_rate_hz;
  if (rec.sweep.size() / fs < c.min_sweep_s)
    return fail(ch + ": the sweep is " + fmt("%.1f", rec.sweep.size() / fs) + " s long, need >= " +
                fmt("%.0f", c.min_sweep_s) + " s");
  if (rec.prbs.size() / fs < c.min_prbs_s)
    return fail(ch + ": the PRBS is " + fmt("%.1f", rec.prbs.size() / fs) + " s long, need >= " +
                fmt("%.0f", c.min_prbs_s) + " s");
  if (allZero(rec.excitation, rec.sweep)) return fail(ch + ": /ident/excitation is zero during the sweep");
  if (allZero(rec.excitation, rec.prbs)) return fail(ch + ": /ident/excitation is zero during the PRBS");

  const std::string stick = ch + " stick";
  std::vector<Pair> pairs;
  switch (rec.channel) {
    case StickChannel::kLat:
      pairs.push_back({"H1", stick, "roll [rad]", TfStructure::kFourthOrder, true, false, c.fit_delay, false});
      pairs.push_back({"H2", "roll", "right velocity [m/s]", TfStructure::kFirstOrder, false, true, false, true});
      break;
    case StickChannel::kLon:
      pairs.push_back({"H1", stick, "-pitch [rad]", TfStructure::kFourthOrder, true, false, c.fit_delay, false});
      pairs.push_back(
          {"H2", "-pitch", "forward velocity [m/s]", TfStructure::kFirstOrder, false, true, false, true});
      break;
    case StickChannel::kCol:
      pairs.push_back(
          {"H5", stick, "down velocity [m/s]", TfStructure::kFirstOrder, true, false, c.fit_delay, false});
      break;
    case StickChannel::kPed:
      pairs.push_back({"H4", stick, "yaw [rad]", TfStructure::kIntegrator, true, true, c.fit_delay, false});
      break;
  }
  for (size_t i = 0; i < pairs.size(); ++i) {
    const std::string e = identifyPair(rec, c, pairs[i], i == 0 ? &r.primary : &r.velocity);
    if (!e.empty()) return fail(e);
  }
  return r;
}

IdentifiedVehicle combineChannels(const std::vector<ChannelResult>& results, const std::string& name) {
  IdentifiedVehicle v;
  v.vehicle.name = name;
  std::vector<const TfFit*> h1, h2;
  const TfFit *h4 = nullptr, *h5 = nullptr;
  for (const ChannelResult& r : results) {
    if (!r.ok()) continue;
    v.channels.push_back(r.channel);
    if (r.primary.name == "H1") h1.push_back(&r.primary.fit);
    if (r.velocity.name == "H2") h2.push_back(&r.velocity.fit);
    if (r.primary.name == "H4") h4 = &r.primary.fit;
    if (r.primary.name == "H5") h5 = &r.primary.fit;
  }
  model::ModelParams& m = v.vehicle.model;
  auto avg = [](const std::vector<const TfFit*>& f, Estimate TfFit::*e) {
    double s = 0.0;
    for (const TfFit* x : f) s += (x->*e).value / f.size();
    return s;
  };
  std::vector<double> delays;
  if (!h1.empty()) {
    TfFit mean_fit = *h1.front();
    for (Estimate TfFit::*e : {&TfFit::gain, &TfFit::natural_frequency, &TfFit::damping, &TfFit::slow_pole,
                               &TfFit::fast_pole, &TfFit::delay})
      (mean_fit.*e).value = avg(h1, e);
    m.h1 = mean_fit.transferFunction();
    delays.push_back(mean_fit.delay.value);
    v.has_h1 = true;
  }
  if (!h2.empty()) {
    m.h2_gain = avg(h2, &TfFit::gain);
    m.h2_pole = avg(h2, &TfFit::pole);
    v.has_h2 = true;
  }
  if (h4) {
    m.h4_gain = h4->gain.value;
    v.has_h4 = true;
  }
  if (h5) {
    m.h5_gain = h5->gain.value;
    m.h5_pole = h5->pole.value;
    v.has_h5 = true;
  }
  if (delays.empty()) {
    for (const TfFit* f : {h5, h4})
      if (f) delays.push_back(f->delay.value);
  }
  v.vehicle.actuator_delay_s = delays.empty() ? 0.0 : mean(delays);
  return v;
}

std::string vehicleYaml(const IdentifiedVehicle& v, const std::vector<ChannelResult>& results,
                        const std::string& source) {
  const model::ModelParams& m = v.vehicle.model;
  std::string s = "# Identified airframe (uav_indoor_nav identify), format of config/vehicles/*.yaml.\n";
  s += "# " + source + "\n# Fits (95 % intervals and the rest in fit_report.yaml):\n";
  for (const ChannelResult& r : results) {
    if (!r.ok()) continue;
    s += "#   " + std::string(toString(r.channel)) + " " + fitLine(r.primary) + "\n";
    if (!r.velocity.name.empty()) s += "#   " + std::string(toString(r.channel)) + " " + fitLine(r.velocity) + "\n";
  }
  std::vector<std::string> missing;
  if (!v.has_h1) missing.push_back("h1_num, h1_den (lat/lon)");
  if (!v.has_h2) missing.push_back("h2_gain, h2_pole_per_s (lat/lon)");
  if (!v.has_h4) missing.push_back("h4_gain (ped)");
  if (!v.has_h5) missing.push_back("h5_gain, h5_pole_per_s (col)");
  if (!missing.empty()) {
    s += "# Not identified (readVehicle keeps the paper's values for them):";
    for (const std::string& x : missing) s += " " + x + ";";
    s += "\n";
  }
  s += "name: " + v.vehicle.name + "\n";
  if (v.has_h1) {
    s += "h1_num: [" + yamlNumber(m.h1.num[0]) + "]\n";
    s += "h1_den: [";
    for (size_t i = 0; i < m.h1.den.size(); ++i) s += (i ? ", " : "") + yamlNumber(m.h1.den[i]);
    s += "]\n";
  }
  if (v.has_h2) s += "h2_gain: " + yamlNumber(m.h2_gain) + "\nh2_pole_per_s: " + yamlNumber(m.h2_pole) + "\n";
  if (v.has_h4) s += "h4_gain: " + yamlNumber(m.h4_gain) + "\n";
  if (v.has_h5) s += "h5_gain: " + yamlNumber(m.h5_gain) + "\nh5_pole_per_s: " + yamlNumber(m.h5_pole) + "\n";
  s += "actuator_delay_s: " + yamlNumber(v.vehicle.actuator_delay_s, "%.5f") + "\n";
  s += "drag_quadratic_per_m: 0.0  # not identified: the linear fits hold the drag's linear part (H2's pole)\n";
  s += "identified_channels: [";
  for (size_t i = 0; i < v.channels.size(); ++i) s += (i ? ", " : "") + std::string(toString(v.channels[i]));
  s += "]\n";
  return s;
}

std::string fitReportYaml(const IdentifiedVehicle& v, const std::vector<ChannelResult>& results,
                          const std::string& source) {
  std::string s = "# identify: fit report. " + source + "\n";
  s += "actuator_delay_s: " + yamlNumber(v.vehicle.actuator_delay_s, "%.5f") + "\nchannels:\n";
  for (const ChannelResult& r : results) {
    s += "  " + std::string(toString(r.channel)) + ":\n";
    if (!r.ok()) {
      s += "    error: \"" + r.error + "\"\n";
      continue;
    }
    for (const Identified* id : {&r.primary, &r.velocity}) {
      if (id->name.empty()) continue;
      const TfFit& f = id->fit;
      const FrequencyResponse& fr = id->response;
      s += "    " + id->name + ":\n";
      s += "      input: \"" + id->input + "\"\n      output: \"" + id->output + "\"\n";
      s += "      structure: \"" + std::string(toString(f.structure)) + "\"\n";
      s += "      band_hz: [" + yamlNumber(fr.f_hz.front(), "%.4f") + ", " + yamlNumber(fr.f_hz.back(), "%.4f") +
           "]\n";
      s += "      points: " + std::to_string(fr.f_hz.size()) + "\n";
      s += "      coherent_points: " + std::to_string(f.points) + "\n";
      s += "      welch_segments: " + std::to_string(fr.segments) + "\n";
      s += "      gain: " + interval(f.gain, "%.6g") + "\n";
      s += "      dc_gain: " + interval(f.dc, "%.6g") + "\n";
      if (f.structure == TfStructure::kFirstOrder) s += "      pole_per_s: " + interval(f.pole, "%.6g") + "\n";
      if (f.structure == TfStructure::kFourthOrder) {
        s += "      natural_frequency_rad_s: " + interval(f.natural_frequency, "%.6g") + "\n";
        s += "      damping: " + interval(f.damping, "%.6g") + "\n";
        s += "      slow_pole_per_s: " + interval(f.slow_pole, "%.6g") + "\n";
        s += "      fast_pole_per_s: " + interval(f.fast_pole, "%.6g") + "\n";
      }
      s += "      delay_s: " + interval(f.delay, "%.5f") + "\n";
      s += "      poles:  # [re, im] [1/s]\n";
      for (const Complex& p : f.poles())
        s += "        - [" + yamlNumber(p.real(), "%.6g") + ", " + yamlNumber(p.imag(), "%.6g") + "]\n";
      s += "      zeros: []\n";
      s += "      numerator: [" + yamlNumber(f.transferFunction().num[0]) + "]\n      denominator: [";
      const std::vector<double> den = f.transferFunction().den;
      for (size_t i = 0; i < den.size(); ++i) s += (i ? ", " : "") + yamlNumber(den[i]);
      s += "]\n";
      s += "      cost: " + yamlNumber(f.cost, "%.6g") + "\n";
      s += "      vaf_percent: " + yamlNumber(id->vaf_percent, "%.3f") + "\n";
    }
  }
  return s;
}

std::string responseCsv(const Identified& id) {
  std::string s = "f_hz,mag_db,phase_deg,coherence,input_coherence,fit_mag_db,fit_phase_deg\n";
  const FrequencyResponse& fr = id.response;
  double unwrap_data = 0.0, unwrap_fit = 0.0, last_data = 0.0, last_fit = 0.0;
  for (size_t k = 0; k < fr.f_hz.size(); ++k) {
    const Complex h = fr.h[k], g = id.fit.ok() ? fitResponse(id.fit, fr.f_hz[k]) : Complex(0.0);
    // Continuous phase across the band (the 4th order and the delay go beyond -180 deg).
    const double pd = std::arg(h), pf = std::arg(g);
    if (k > 0) {
      unwrap_data += std::remainder(pd - last_data, 2.0 * M_PI);
      unwrap_fit += std::remainder(pf - last_fit, 2.0 * M_PI);
    } else {
      unwrap_data = pd;
      unwrap_fit = pf;
    }
    last_data = pd;
    last_fit = pf;
    char line[256];
    std::snprintf(line, sizeof line, "%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g\n", fr.f_hz[k],
                  20.0 * std::log10(std::abs(h)), unwrap_data * 180.0 / M_PI, fr.coherence[k],
                  fr.input_coherence.empty() ? std::nan("") : fr.input_coherence[k], 20.0 * std::log10(std::abs(g)),
                  unwrap_fit * 180.0 / M_PI);
    s += line;
  }
  return s;
}

std::string prbsCsv(const Identified& id) {
  std::string s = "t_s,measured,simulated\n";
  const double fs = id.fit.sample_rate_hz;
  for (size_t k = 0; k < id.prbs_measured.size(); ++k) {
    char line[128];
    std::snprintf(line, sizeof line, "%.4f,%.6g,%.6g\n", id.prbs_t0_s + k / fs, id.prbs_measured[k],
                  id.prbs_simulated[k]);
    s += line;
  }
  return s;
}

std::string summaryTable(const std::vector<ChannelResult>& results) {
  std::string s;
  char line[512];
  std::snprintf(line, sizeof line, "%-4s %-3s %-30s %-44s %-28s %7s %6s %6s\n", "ch", "tf", "input -> output",
                "poles [1/s] (pair: wn rad/s, zeta)", "DC gain [95 %]", "delay", "coh.pt", "VAF %");
  s += line;
  for (const ChannelResult& r : results)
    for (const Identified* id : {&r.primary, &r.velocity}) {
      if (!r.ok() || id->name.empty()) continue;
      const TfFit& f = id->fit;
      std::string poles;
      if (f.structure == TfStructure::kFourthOrder)
        poles = "(" + fmt("%.2f", f.natural_frequency.value) + ", " + fmt("%.3f", f.damping.value) + ") -" +
                fmt("%.3f", f.slow_pole.value) + " -" + fmt("%.3f", f.fast_pole.value);
      else if (f.structure == TfStructure::kFirstOrder)
        poles = "-" + fmt("%.4g", f.pole.value);
      else
        poles = "0";
      const std::string dc = fmt("%.4g", f.dc.value) + " [" + fmt("%.4g", f.dc.lo95) + ", " +
                             fmt("%.4g", f.dc.hi95) + "]";
      std::snprintf(line, sizeof line, "%-4s %-3s %-30s %-44s %-28s %5.1fms %6d %6.1f\n", toString(r.channel),
                    id->name.c_str(), (id->input + " -> " + id->output).c_str(), poles.c_str(), dc.c_str(),
                    1e3 * f.delay.value, f.points, id->vaf_percent);
      s += line;
    }
  return s;
}

}  // namespace ident
}  // namespace uav_indoor_nav
