// design_gains: controller gains from an identified model (docs/identification.md).
//   rosrun uav_indoor_nav design_gains --model DIR/identified.yaml --out gains.yaml
//          [--bandwidth RAD_S --damping Z] [--delay_s S] [--min_gain_margin_db 6] [--min_phase_margin_deg 35]
// The controller's structure (Table I), the Table I closed-loop poles by default (or a bandwidth
// and damping for every loop); prints the closed-loop poles and the margins on the full model
// with the identified delay; refuses (one line, exit 3, no file) gains whose margins fall short.
#include <yaml-cpp/yaml.h>

#include <iostream>
#include <sstream>
#include <string>

#include "uav_indoor_nav/controller/gains_file.h"
#include "uav_indoor_nav/ident/gain_design.h"

using namespace uav_indoor_nav;

namespace {
int usage() {
  std::cerr << "usage: design_gains --model identified.yaml --out gains.yaml [--bandwidth RAD_S --damping Z] "
               "[--delay_s S] [--min_gain_margin_db DB] [--min_phase_margin_deg DEG] [--name NAME]\n";
  return 2;
}
}  // namespace

int main(int argc, char** argv) {
  std::string model_path, out, name = "designed";
  double bandwidth = 0.0, damping = 0.0, delay = -1.0, min_gm = 6.0, min_pm = 35.0;
  try {
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      if (i + 1 >= argc) return usage();
      const std::string v = argv[++i];
      if (a == "--model") model_path = v;
      else if (a == "--out") out = v;
      else if (a == "--name") name = v;
      else if (a == "--bandwidth") bandwidth = std::stod(v);
      else if (a == "--damping") damping = std::stod(v);
      else if (a == "--delay_s") delay = std::stod(v);
      else if (a == "--min_gain_margin_db") min_gm = std::stod(v);
      else if (a == "--min_phase_margin_deg") min_pm = std::stod(v);
      else return usage();
    }
  } catch (const std::exception&) {
    return usage();
  }
  if (model_path.empty() || out.empty()) return usage();
  if ((bandwidth > 0.0) != (damping > 0.0)) {
    std::cerr << "design_gains: give --bandwidth and --damping together\n";
    return 2;
  }
  model::VehicleParams v;
  try {
    v = model::readVehicle(model_path);
    if (delay < 0.0) {
      const YAML::Node root = YAML::LoadFile(model_path);
      delay = root["identified_delay_s"] ? root["identified_delay_s"].as<double>() : v.actuator_delay_s + 0.01;
    }
  } catch (const std::exception& e) {
    std::cerr << "design_gains: " << e.what() << "; no gains written\n";
    return 2;
  }
  if (!(delay >= 0.0 && delay <= 0.5)) {
    std::cerr << "design_gains: delay " << delay << " s out of range [0, 0.5]; no gains written\n";
    return 2;
  }
  ident::DesignTargets t;
  std::string targets = "Table I closed-loop poles (x/y -1.280, -1.273; z -0.660 +- 0.494i; yaw -1.667)";
  try {
    if (bandwidth > 0.0) {
      t = ident::DesignTargets::fromBandwidth(bandwidth, damping);
      std::ostringstream o;
      o << "bandwidth " << bandwidth << " rad/s, damping " << damping;
      targets = o.str();
    } else {
      t = ident::DesignTargets::paper();
    }
  } catch (const std::invalid_argument& e) {
    std::cerr << e.what() << "; no gains written\n";
    return 2;
  }
  const ident::GainDesign d = ident::designGains(v.model, delay, t, min_gm, min_pm);
  std::cout << "design_gains: " << model_path << ", targets: " << targets << ", delay " << delay << " s\n"
            << ident::describe(d);
  if (!d.margin_failure.empty()) {
    std::cerr << "design_gains: " << d.margin_failure << " (limits " << min_gm << " dB / " << min_pm
              << " deg); no gains written\n";
    return 3;
  }
  const std::string loops = controller::checkDesignLoops(d.gains, v.model);
  if (!loops.empty()) {
    std::cerr << "design_gains: " << loops << "; no gains written\n";
    return 3;
  }
  try {
    std::ostringstream c;
    c << "model " << model_path << "; targets " << targets << "; delay " << delay << " s";
    ident::writeGainsFile(out, name, d, v.model, c.str());
    controller::readGainsFile(out);  // what the controller will load
  } catch (const std::exception& e) {
    std::cerr << "design_gains: " << e.what() << "\n";
    return 2;
  }
  std::cout << "design_gains: wrote " << out << " (load it with controller_gains:=" << out << ")\n";
  return 0;
}
