// The controller's gains file (sim.launch / onboard.launch controller_gains:=<yaml>):
// f1..f5 (Table I's structure, DESIGN.md) plus, optionally, the model they were designed on in
// the vehicle-file keys (h1_num, h1_den, h2_gain, h2_pole_per_s, h4_gain, h5_gain,
// h5_pole_per_s), which the feed-forward uses. config/gains/paper.yaml is the shipped default.
#pragma once

#include <string>

#include "uav_indoor_nav/controller/outer_loop_controller.h"

namespace uav_indoor_nav {
namespace controller {

struct GainsFile {
  std::string name;
  Gains gains;
  model::ModelParams model;  // the design model (the paper's when the file has none)
};

/// Reads and checks a gains file: every f present, finite, |f| <= 5 (the reconfigure range),
/// and the design loops it closes on its model stable. Throws std::runtime_error with one line
/// naming the file and the problem.
GainsFile readGainsFile(const std::string& path);

/// Empty if the gains close stable design loops on `m` (x/y on H3, z on H5, yaw on H4); else a
/// line naming the loop.
std::string checkDesignLoops(const Gains& g, const model::ModelParams& m);

}  // namespace controller
}  // namespace uav_indoor_nav
