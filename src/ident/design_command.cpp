#include "design_command.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

namespace uav_indoor_nav {
namespace ident {

namespace {
using Complex = std::complex<double>;
const Channel kChannels[] = {Channel::kHorizontal, Channel::kHeave, Channel::kYaw};
const char* kKeys[] = {"xy", "z", "yaw"};            // --bandwidth / --damping
const char* kYamlKeys[] = {"horizontal", "heave", "yaw"};  // targets YAML

std::vector<Complex>& targetsOf(DesignTargets& t, int i) {
  return i == 0 ? t.horizontal : i == 1 ? t.heave : t.yaw;
}

std::string poleList(const std::vector<Complex>& p) {
  std::string s;
  char b[64];
  for (const Complex& z : p) {
    std::snprintf(b, sizeof b, z.imag() != 0.0 ? "%.3f%+.3fi" : "%.3f", z.real(), z.imag());
    s += (s.empty() ? "" : ", ") + std::string(b);
  }
  return s;
}

std::string poleList(const Eigen::VectorXcd& p) {
  return poleList(std::vector<Complex>(p.data(), p.data() + p.size()));
}

/// Per target, "|nearest pole - target| / |target|" in %, and (pair) natural frequency and
/// damping of the nearest pole against the target's.
std::string targetErrors(const Eigen::VectorXcd& poles, const std::vector<Complex>& targets) {
  std::string s;
  char b[160];
  for (const Complex& t : targets) {
    if (t.imag() < 0.0) continue;  // with its conjugate
    Complex best = poles.size() ? poles[0] : Complex(NAN, NAN);
    for (Eigen::Index i = 0; i < poles.size(); ++i)
      if (std::abs(poles[i] - t) < std::abs(best - t)) best = poles[i];
    if (t.imag() > 0.0)
      std::snprintf(b, sizeof b, "%.1f %% (wn %+.1f %%, zeta %+.1f %%)", 100.0 * std::abs(best - t) / std::abs(t),
                    100.0 * (std::abs(best) / std::abs(t) - 1.0),
                    100.0 * ((-best.real() / std::abs(best)) / (-t.real() / std::abs(t)) - 1.0));
    else
      std::snprintf(b, sizeof b, "%.1f %%", 100.0 * std::abs(best - t) / std::abs(t));
    s += (s.empty() ? "" : ", ") + std::string(b);
  }
  return s;
}
}  // namespace

std::string analysisReport(const GainAnalysis& a, DesignTargets t) {
  std::string report;
  char line[512];
  for (size_t i = 0; i < a.channels.size(); ++i) {
    const ChannelAnalysis& ch = a.channels[i];
    const std::vector<Complex>& target = targetsOf(t, static_cast<int>(i));
    std::snprintf(line, sizeof line,
                  "%-4s targets %s\n     closed loop %s\n     nearest poles off the targets by %s\n"
                  "     gain margin %.2f dB at %.3f rad/s, phase margin %.1f deg at %.3f rad/s\n",
                  toString(ch.channel), poleList(target).c_str(), poleList(ch.poles).c_str(),
                  targetErrors(ch.poles, target).c_str(), ch.margins.gain_margin_db, ch.margins.phase_crossover_rad_s,
                  ch.margins.phase_margin_deg, ch.margins.gain_crossover_rad_s);
    report += line;
  }
  const controller::Gains& g = a.gains;
  std::snprintf(line, sizeof line, "gains f1 %.5f f2 %.5f f3 %.5f f4 %.5f f5 %.5f\n", g.f1, g.f2, g.f3, g.f4, g.f5);
  return report + line;
}

std::string parsePerChannel(const std::string& arg, const char* what, double out[3]) {
  const std::string bad = std::string("--") + what + " " + arg + ": expected a number or xy=X,z=Y,yaw=Z";
  try {
    if (arg.find('=') == std::string::npos) {
      size_t used = 0;
      const double v = std::stod(arg, &used);
      if (used != arg.size()) return bad;
      for (int i = 0; i < 3; ++i) out[i] = v;
      return "";
    }
    std::stringstream ss(arg);
    std::string item;
    while (std::getline(ss, item, ',')) {
      const size_t eq = item.find('=');
      if (eq == std::string::npos) return bad;
      const std::string key = item.substr(0, eq);
      int i = -1;
      for (int k = 0; k < 3; ++k)
        if (key == kKeys[k]) i = k;
      if (i < 0) return bad;
      size_t used = 0;
      const std::string value = item.substr(eq + 1);
      out[i] = std::stod(value, &used);
      if (used != value.size()) return bad;
    }
  } catch (const std::exception&) {
    return bad;
  }
  return "";
}

std::vector<std::string> readIdentifiedChannels(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(path + ": " + e.what());
  }
  std::vector<std::string> out;
  if (root.IsMap() && root["identified_channels"])
    for (const auto& c : root["identified_channels"]) out.push_back(c.as<std::string>());
  return out;
}

DesignOutcome designOnVehicle(const model::VehicleParams& v, const DesignOptions& o,
                              const std::vector<std::string>& identified) {
  DesignOutcome r;
  auto fail = [&](const std::string& e) {
    r.ok = false;
    r.error = e;
    return r;
  };
  if (!identified.empty()) {
    std::string missing;
    for (const char* c : {"lat", "lon", "col", "ped"}) {
      bool found = false;
      for (const std::string& x : identified) found = found || x == c;
      if (!found && std::string(c) != "lat" && std::string(c) != "lon") missing += std::string(" ") + c;
    }
    bool horizontal = false;
    for (const std::string& x : identified) horizontal = horizontal || x == "lat" || x == "lon";
    if (!horizontal) missing = " lat or lon" + missing;
    if (!missing.empty())
      return fail("design needs every loop identified; the model lacks:" + missing +
                  " (identify those channels too)");
  }
  // Targets: defaults, then the YAML, then the command line.
  DesignTargets t;
  DesignModel on = o.on;
  double bw[3] = {o.bandwidth[0], o.bandwidth[1], o.bandwidth[2]};
  double zeta[3] = {o.damping[0], o.damping[1], o.damping[2]};
  bool user_set[3] = {false, false, false};  // targets from the YAML's poles or a bandwidth
  if (!o.targets_yaml.empty()) {
    YAML::Node root;
    try {
      root = YAML::LoadFile(o.targets_yaml);
    } catch (const YAML::Exception& e) {
      return fail("targets " + o.targets_yaml + ": " + e.what());
    }
    if (!root.IsMap()) return fail("targets " + o.targets_yaml + ": must be a map (horizontal, heave, yaw, model)");
    try {
      if (root["model"]) {
        const std::string m = root["model"].as<std::string>();
        if (m != "full" && m != "paper") return fail("targets " + o.targets_yaml + ": model must be full or paper");
        on = m == "full" ? DesignModel::kFull : DesignModel::kPaper;
      }
      for (int i = 0; i < 3; ++i) {
        const YAML::Node n = root[kYamlKeys[i]];
        if (!n) continue;
        if (n["poles"]) {
          user_set[i] = true;
          std::vector<Complex>& p = targetsOf(t, i);
          p.clear();
          for (const auto& z : n["poles"])
            p.push_back(z.IsSequence() ? Complex(z[0].as<double>(), z[1].as<double>()) : Complex(z.as<double>()));
        }
        if (n["bandwidth"] && std::isnan(bw[i])) bw[i] = n["bandwidth"].as<double>();
        if (n["damping"] && std::isnan(zeta[i])) zeta[i] = n["damping"].as<double>();
      }
    } catch (const YAML::Exception& e) {
      return fail("targets " + o.targets_yaml + ": " + e.what());
    }
  }
  for (int i = 0; i < 3; ++i) {
    if (std::isnan(bw[i]) && std::isnan(zeta[i])) continue;
    if (std::isnan(bw[i]))
      return fail(std::string("damping given for ") + kKeys[i] + " without a bandwidth");
    if (!(bw[i] > 0.0)) return fail(std::string("bandwidth of ") + kKeys[i] + " must be > 0 rad/s");
    const double z = std::isnan(zeta[i]) ? (i == 2 ? 1.0 : 0.8) : zeta[i];
    if (!(z > 0.0)) return fail(std::string("damping of ") + kKeys[i] + " must be > 0");
    targetsOf(t, i) = i == 2 ? std::vector<Complex>{-bw[i]} : polePair(bw[i], z);
    user_set[i] = true;
  }
  for (int i = 0; i < 3; ++i) t.fallback[i] = !user_set[i];  // the user's targets: placed or refused
  if (on == DesignModel::kFull) {  // defaults on the full model: the poles Table I gives on it
    DesignTargets full = fullModelTargets();
    for (int i = 0; i < 3; ++i)
      if (!user_set[i]) targetsOf(t, i) = targetsOf(full, i);
  }
  const double delay = std::isnan(o.delay_s) ? v.actuator_delay_s : o.delay_s;
  if (!(delay >= 0.0 && delay <= 0.2)) return fail("delay " + std::to_string(delay) + " s outside [0, 0.2]");
  controller::Gains g;
  try {
    g = designGains(v.model, t, on, delay);
  } catch (const std::invalid_argument& e) {
    return fail(std::string("targets: ") + e.what());
  }
  const GainAnalysis a = analyzeGains(g, v.model, delay);
  char line[512];
  std::snprintf(line, sizeof line, "design on the %s model, actuator delay %.1f ms; analysed on the full model\n",
                on == DesignModel::kFull ? "full (H1*H2, H5, H4)" : "paper's design (H3, H5, H4)", 1e3 * delay);
  r.report = line + analysisReport(a, t);
  const GainCheck check = checkGains(a);
  if (!check.ok) return fail(check.message);
  r.yaml = gainsYaml(a);
  r.ok = true;
  return r;
}

}  // namespace ident
}  // namespace uav_indoor_nav
