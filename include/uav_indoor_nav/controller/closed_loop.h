// The outer-loop controller closed around the full identified model (model::QuadrotorModel),
// run as the simulator runs it: physics at physics_dt, the controller sampling the state every
// control_period and its sticks held in between (ZOH). ROS-free; for tests and bench_controller.
#pragma once

#include <functional>
#include <vector>

#include "uav_indoor_nav/controller/outer_loop_controller.h"

namespace uav_indoor_nav {
namespace controller {

struct ClosedLoopSample {
  double t = 0.0;          // [s]
  VehicleState state;      // ENU, at t (what the controller saw)
  model::StickInput u;     // sticks computed at t
  bool input_valid = true; // u finite and in [-1, 1]
};

using ReferenceFunction = std::function<ReferenceState(double t)>;

/// Flies from rest at `start` for `duration` seconds; one sample per control update.
std::vector<ClosedLoopSample> simulateClosedLoop(const OuterLoopController& controller, const VehicleState& start,
                                                 double duration, const ReferenceFunction& reference,
                                                 double control_period = 0.02, double physics_dt = 0.001);

/// Step-response figures along a unit direction: the overshoot past the target [m] (negative if
/// it never got there), the settling time [s] (the last sample time with the horizontal error
/// outside `band`; 0 if never), and the largest horizontal error after `check_time` [m].
struct StepFigures {
  double overshoot = 0.0, settling_time = 0.0, worst_after = 0.0;
};
StepFigures horizontalStepFigures(const std::vector<ClosedLoopSample>& trace, const Eigen::Vector3d& target,
                                  const Eigen::Vector3d& direction, double band, double check_time);

}  // namespace controller
}  // namespace uav_indoor_nav
