// bench_controller --out <file.json>: cost of one control update, and the closed-loop figures of
// the Table I gains on the full 5th-order model (1 m step, 90 deg yaw step, 1 m/s push).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "uav_indoor_nav/common/frames.h"
#include "uav_indoor_nav/common/bench_report.h"
#include "uav_indoor_nav/controller/closed_loop.h"

using namespace uav_indoor_nav;
using namespace uav_indoor_nav::controller;

namespace {
using Row = uav_indoor_nav::BenchRow;
}  // namespace

int main(int argc, char** argv) {
  const std::string out = benchOutPath(argc, argv);
  std::vector<Row> rows;
  const OuterLoopController c;

  // Cost of compute(): many updates on varying states (the result is used so it is not elided).
  VehicleState s;
  ReferenceState r;
  r.position = {1.0, 2.0, 1.5};
  r.velocity = {0.3, -0.2, 0.0};
  const int n = 200000;
  double sink = 0.0;
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < n; ++i) {
    s.position.x() = 0.001 * (i % 1000);
    s.yaw = 0.0001 * i;
    const ControlOutput o = c.compute(s, r);
    sink += o.u.lat + o.u.lon + o.u.col + o.u.ped;
  }
  const double us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count() / n;
  rows.push_back({"controller", "compute_per_update", us, "us", "< 20 (50 Hz)", us < 20.0});

  // 1 m step on the full model (controller at 50 Hz, physics 1 ms).
  VehicleState start;
  start.position = {0.0, 0.0, 1.5};
  start.yaw = 0.4;
  ReferenceState step = ReferenceState::holdAt(start);
  step.position.x() += 1.0;
  auto trace = simulateClosedLoop(c, start, 10.0, [&](double) { return step; });
  const StepFigures f = horizontalStepFigures(trace, step.position, Eigen::Vector3d::UnitX(), 0.05, 5.0);
  rows.push_back({"controller", "step_1m_settle_5cm", f.settling_time, "s", "<= 5", f.settling_time <= 5.0});
  rows.push_back({"controller", "step_1m_overshoot", std::max(0.0, f.overshoot), "m", "<= 0.05", f.overshoot <= 0.05});

  // 90 deg yaw step: time until within 2 deg for good.
  ReferenceState yaw = ReferenceState::holdAt(start);
  yaw.yaw = frames::wrapAngle(start.yaw + M_PI_2);
  trace = simulateClosedLoop(c, start, 8.0, [&](double) { return yaw; });
  double yaw_settle = 0.0;
  for (const auto& k : trace)
    if (std::abs(frames::wrapAngle(k.state.yaw - yaw.yaw)) > 2.0 * M_PI / 180.0) yaw_settle = k.t;
  rows.push_back({"controller", "yaw_90deg_settle_2deg", yaw_settle, "s", "<= 4", yaw_settle <= 4.0});

  // Push: 1 m/s kick while hovering on the full model; largest excursion and time back within 0.2 m.
  {
    model::QuadrotorModel m(c.params().model, 0.001);
    m.reset(frames::enuToNed(start.position), frames::yawEnuToNed(start.yaw));
    const ReferenceState hold = ReferenceState::holdAt(start);
    m.applyVelocityKick({1.0, 0.0, 0.0});
    model::StickInput u;
    double peak = 0.0, back = 0.0;
    for (int k = 0; k <= 15000; ++k) {
      const Eigen::Vector3d p = frames::nedToEnu(m.positionNed());
      const double d = (p - start.position).head<2>().norm();
      peak = std::max(peak, d);
      if (d > 0.2) back = k * 0.001;
      if (k % 20 == 0) {
        VehicleState st;
        st.position = p;
        st.velocity = frames::nedToEnu(m.velocityNed());
        st.yaw = frames::yawNedToEnu(m.yaw());
        u = c.compute(st, hold).u;
      }
      m.step(u);
    }
    rows.push_back({"controller", "push_1mps_excursion", peak, "m", "", true});
    rows.push_back({"controller", "push_1mps_recovery_0.2m", back, "s", "<= 6", back <= 6.0});
  }

  printBenchRows(rows);
  if (!out.empty() && !writeBenchRows(out, rows)) return 1;
  return sink == 12345.678 ? 2 : 0;  // keeps `sink` alive
}
