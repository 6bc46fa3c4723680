// The controller's gains file (controller_gains:=<yaml>): keys f1..f5 of cfg/Controller.cfg, as
// ident::gainsYaml writes them after a gain design. ROS-free.
#pragma once

#include <string>

#include "uav_indoor_nav/controller/outer_loop_controller.h"

namespace uav_indoor_nav {
namespace controller {

/// The gains in cfg/Controller.cfg's range [-5, 5] (dynamic_reconfigure would clamp a value
/// outside it without a word).
constexpr double kGainsFileLimit = 5.0;

/// Reads a gains YAML: a map with exactly the keys f1..f5, each a finite number in
/// [-kGainsFileLimit, kGainsFileLimit]. Throws std::runtime_error with one line naming the file
/// and the problem (missing, unreadable, not YAML, a key missing, unknown, not a number, out of range).
Gains readGainsFile(const std::string& path);

}  // namespace controller
}  // namespace uav_indoor_nav
