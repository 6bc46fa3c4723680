// design_gains <model.yaml> [--targets targets.yaml] [--bandwidth B] [--damping Z]
//              [--design-model full|paper] [--delay-s X] [--out gains.yaml]
// design_gains <model.yaml> --check gains.yaml [--delay-s X]
// Gains F1..F5 for the outer-loop controller designed on a vehicle model (an identified
// model.yaml or config/vehicles/*.yaml), analysed on its full model with the actuator delay, and
// refused below 6 dB / 35 deg (docs/identify.md). Exit 0 and the gains file, or 1 and one line.
// --check: no design; a gains file (e.g. designed on an identified model) analysed on this model
// (e.g. the vehicle's true one) against the default targets; exit 0 if it would be accepted.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>

#include "design_command.h"
#include "uav_indoor_nav/controller/gains_file.h"

using namespace uav_indoor_nav;

namespace {
int usage() {
  std::fprintf(stderr,
               "usage: design_gains <model.yaml> [--targets targets.yaml] [--bandwidth B|xy=B,z=B,yaw=B] "
               "[--damping Z|xy=Z,z=Z] [--design-model full|paper] [--delay-s X] [--out gains.yaml]\n"
               "       design_gains <model.yaml> --check gains.yaml [--delay-s X]\n");
  return 2;
}
int failLine(const std::string& e) {
  std::fprintf(stderr, "design_gains: %s\n", e.c_str());
  return 1;
}
}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) return usage();
  std::string model_path, out = "gains.yaml", check;
  ident::DesignOptions o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string { return i + 1 < argc ? argv[++i] : ""; };
    std::string e;
    if (a == "--targets") {
      o.targets_yaml = next();
    } else if (a == "--bandwidth") {
      e = ident::parsePerChannel(next(), "bandwidth", o.bandwidth);
    } else if (a == "--damping") {
      e = ident::parsePerChannel(next(), "damping", o.damping);
    } else if (a == "--design-model") {
      const std::string m = next();
      if (m != "full" && m != "paper") e = "--design-model must be full or paper, not '" + m + "'";
      o.on = m == "paper" ? ident::DesignModel::kPaper : ident::DesignModel::kFull;
    } else if (a == "--delay-s") {
      try {
        o.delay_s = std::stod(next());
      } catch (const std::exception&) {
        e = "--delay-s needs a number [s]";
      }
    } else if (a == "--out") {
      out = next();
    } else if (a == "--check") {
      check = next();
      if (check.empty()) e = "--check needs a gains file";
    } else if (a == "-h" || a == "--help") {
      return usage();
    } else if (!a.empty() && a[0] != '-' && model_path.empty()) {
      model_path = a;
    } else {
      e = "unknown argument '" + a + "'";
    }
    if (!e.empty()) return failLine(e);
  }
  if (model_path.empty()) return usage();
  model::VehicleParams v;
  std::vector<std::string> channels;
  try {
    v = model::readVehicle(model_path);
    channels = ident::readIdentifiedChannels(model_path);
  } catch (const std::exception& e) {
    return failLine(e.what());
  }
  if (!check.empty()) {
    controller::Gains g;
    try {
      g = controller::readGainsFile(check);
    } catch (const std::exception& e) {
      return failLine(e.what());
    }
    const double delay = std::isnan(o.delay_s) ? v.actuator_delay_s : o.delay_s;
    const ident::GainAnalysis a = ident::analyzeGains(g, v.model, delay);
    std::printf("gains of %s on the full model of %s, actuator delay %.1f ms\n%s", check.c_str(), model_path.c_str(),
                1e3 * delay, ident::analysisReport(a, ident::fullModelTargets()).c_str());
    const ident::GainCheck c = ident::checkGains(a);
    if (!c.ok) return failLine(c.message);
    std::printf("%s\n", c.message.c_str());
    return 0;
  }
  const ident::DesignOutcome d = ident::designOnVehicle(v, o, channels);
  std::printf("%s", d.report.c_str());
  if (!d.ok) return failLine(d.error + "; no gains written");
  std::ofstream f(out);
  if (!(f << d.yaml)) return failLine("cannot write " + out);
  std::printf("wrote %s\n", out.c_str());
  return 0;
}
