#include "uav_indoor_nav/controller/closed_loop.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "uav_indoor_nav/common/frames.h"

namespace uav_indoor_nav {
namespace controller {

std::vector<ClosedLoopSample> simulateClosedLoop(const OuterLoopController& controller, const VehicleState& start,
                                                 double duration, const ReferenceFunction& reference,
                                                 double control_period, double physics_dt) {
  model::QuadrotorModel m(controller.params().model, physics_dt);
  m.reset(frames::enuToNed(start.position), frames::yawEnuToNed(start.yaw));
  const int every = std::max(1, static_cast<int>(std::lround(control_period / physics_dt)));
  const int steps = static_cast<int>(std::lround(duration / physics_dt));
  std::vector<ClosedLoopSample> trace;
  trace.reserve(steps / every + 1);
  model::StickInput u;
  for (int k = 0; k <= steps; ++k) {
    if (k % every == 0) {
      ClosedLoopSample s;
      s.t = k * physics_dt;
      s.state.position = frames::nedToEnu(m.positionNed());
      s.state.velocity = frames::nedToEnu(m.velocityNed());
      s.state.yaw = frames::yawNedToEnu(m.yaw());
      u = controller.compute(s.state, reference(s.t)).u;
      s.u = u;
      s.input_valid = u.valid();
      trace.push_back(s);
    }
    m.step(u);
  }
  return trace;
}

StepFigures horizontalStepFigures(const std::vector<ClosedLoopSample>& trace, const Eigen::Vector3d& target,
                                  const Eigen::Vector3d& direction, double band, double check_time) {
  StepFigures f;
  f.overshoot = -std::numeric_limits<double>::infinity();
  for (const auto& s : trace) {
    const Eigen::Vector3d e = s.state.position - target;
    const double horizontal = e.head<2>().norm();
    f.overshoot = std::max(f.overshoot, e.dot(direction));
    if (horizontal > band) f.settling_time = s.t;
    if (s.t >= check_time) f.worst_after = std::max(f.worst_after, horizontal);
  }
  return f;
}

}  // namespace controller
}  // namespace uav_indoor_nav
