#pragma once
// The contact and loop-closure definitions of metrics.json (docs/DESIGN.md "metrics.json"),
// sample by sample, with the numbers of config/metrics.yaml. scripts/metrics_node.py scores a
// flight with its own numpy form of the same rules (contact_events, loop_closed);
// test/controller/test_metrics_definitions.py checks on random series that the two agree, so
// the planner's loop harness, which uses this, scores a flight as the product does.
#include <cmath>
#include <stdexcept>
#include <string>

#include "uav_indoor_nav/common/yaml_file.h"

namespace uav_indoor_nav {

struct FlightEventDefs {
  double body_radius = 0.43;    // contact: clearance below this [m]
  double loop_leave_m = 5.0;    // loop_closed: farther than this from the start ...
  double loop_return_m = 1.5;   // ... and then back within this [m]
};

/// config/metrics.yaml (body_radius, loop_leave_m, loop_return_m); throws naming the file.
inline FlightEventDefs loadFlightEventDefs(const std::string& path) {
  auto fail = [&](const std::string& what) { throw std::runtime_error("metrics definitions " + path + ": " + what); };
  const YAML::Node y = loadYamlFile(path, fail);
  FlightEventDefs d;
  const char* keys[] = {"body_radius", "loop_leave_m", "loop_return_m"};
  double* vals[] = {&d.body_radius, &d.loop_leave_m, &d.loop_return_m};
  for (int i = 0; i < 3; ++i) {
    if (!y[keys[i]]) fail(std::string("key '") + keys[i] + "' missing");
    *vals[i] = y[keys[i]].as<double>();
    if (!(std::isfinite(*vals[i]) && *vals[i] > 0.0)) fail(std::string("key '") + keys[i] + "' must be a finite number > 0");
  }
  return d;
}

/// Contact events and loop closure over the truth's samples (x, y [m], clearance [m]).
class FlightEvents {
 public:
  FlightEvents(const FlightEventDefs& d, double start_x, double start_y) : d_(d), sx_(start_x), sy_(start_y) {}
  /// Adds one sample; true when the loop closes at it.
  bool add(double x, double y, double clearance) {
    const bool contact = clearance < d_.body_radius;  // a contact already on at the first sample counts
    if (contact && !in_contact_) ++contacts_;
    in_contact_ = contact;
    const double r = std::hypot(x - sx_, y - sy_);
    if (r > d_.loop_leave_m) left_ = true;
    if (left_ && r < d_.loop_return_m && !closed_) {
      closed_ = true;
      return true;
    }
    return false;
  }
  int contacts() const { return contacts_; }
  bool loopClosed() const { return closed_; }

 private:
  FlightEventDefs d_;
  double sx_, sy_;
  int contacts_ = 0;
  bool in_contact_ = false, left_ = false, closed_ = false;
};

}  // namespace uav_indoor_nav
