// The gain-design step shared by `identify --design` and `design_gains` (ROS-free): targets from
// defaults, a targets YAML or --bandwidth/--damping, the design on the identified model, its
// analysis on the full model with the delay, the refusal rule, and the gains file's text.
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include "uav_indoor_nav/ident/gain_design.h"
#include "uav_indoor_nav/model/vehicle.h"

namespace uav_indoor_nav {
namespace ident {

struct DesignOptions {
  std::string targets_yaml;  // "" : DesignTargets{} (the paper's Table I closed-loop poles)
  // Per channel x/y, z, yaw: bandwidth [rad/s] and damping (NaN: from targets / defaults).
  double bandwidth[3] = {NAN, NAN, NAN};
  double damping[3] = {NAN, NAN, NAN};
  DesignModel on = DesignModel::kFull;
  double delay_s = NAN;  // NaN: the vehicle's actuator_delay_s
};

/// Per channel: the targets, the closed-loop poles, each target's nearest pole's distance from it
/// (% of |target|; pairs also by natural frequency and damping), the margins; then the gains.
std::string analysisReport(const GainAnalysis& analysis, DesignTargets targets);

/// Parses "X" (every channel) or "xy=X,z=Y,yaw=Z" (any subset) into out[3]; "" or an error line.
std::string parsePerChannel(const std::string& arg, const char* what, double out[3]);

struct DesignOutcome {
  bool ok = false;
  std::string error;   // one line when !ok
  std::string report;  // targets, closed-loop poles and margins per channel (printed)
  std::string yaml;    // the gains file when ok
};

/// Designs and checks; identified_channels (empty: not known) must hold all four to design.
DesignOutcome designOnVehicle(const model::VehicleParams& v, const DesignOptions& o,
                              const std::vector<std::string>& identified_channels);

/// identified_channels of a model.yaml (empty when the key is absent); throws std::runtime_error.
std::vector<std::string> readIdentifiedChannels(const std::string& model_yaml);

}  // namespace ident
}  // namespace uav_indoor_nav
