// bench_ident: the identification and gain-design figures on the exact models (no ROS, no
// simulator): per vehicle file, one synthetic identification flight per channel with sensor
// noise and latency, the fitted figures against the file's, the held-out VAF; the gains designed
// on the identified model; a 1 m step and a 1 m/s push with the paper's and the designed gains on
// the true vehicle (its actuator delay plus a control delay).
//   bench_ident [--noise] [--targets paper|BW,ZETA] VEHICLE.yaml ...
#include <cmath>
#include <cstdio>
#include <cstring>
#include <deque>
#include <string>
#include <vector>

#include "uav_indoor_nav/common/frames.h"
#include "uav_indoor_nav/ident/gain_design.h"
#include "uav_indoor_nav/ident/synthetic_flight.h"

using namespace uav_indoor_nav;
using namespace uav_indoor_nav::ident;

namespace {
struct StepResult {
  double overshoot_pct = 0.0, settle_s = 0.0, push_recovery_s = 0.0, z_overshoot_pct = 0.0, z_settle_s = 0.0;
};

// x/y: a 1 m step along x from hover, then (separately) a 1 m/s push at hover.
StepResult flyStep(const model::VehicleParams& v, const controller::Gains& g, const model::ModelParams& design,
                   double control_delay_s) {
  controller::ControllerParams cp;
  cp.gains = g;
  cp.model = design;
  const controller::OuterLoopController ctl(cp);
  StepResult r;
  for (int run = 0; run < 3; ++run) {
    model::QuadrotorModel m(v.model, 0.001);
    m.reset(Eigen::Vector3d(0, 0, -1.5), 0.0);
    controller::VehicleState s0;
    s0.position = frames::nedToEnu(m.positionNed());
    s0.yaw = frames::yawNedToEnu(m.yaw());
    controller::ReferenceState ref = controller::ReferenceState::holdAt(s0);
    if (run == 0) ref.position.x() += 1.0;  // ENU x = NED east
    if (run == 1) m.applyVelocityKick(Eigen::Vector3d(0, 1.0, 0), 0.1);
    if (run == 2) ref.position.z() += 0.5;  // a 0.5 m climb
    const int delay_steps = static_cast<int>(std::lround((v.actuator_delay_s + control_delay_s) / 0.001));
    std::deque<model::StickInput> fifo(delay_steps, model::StickInput{});
    model::StickInput u;
    double peak = -1e9, last_out = 0.0, last_far = 0.0;
    for (int k = 0; k < 30000; ++k) {
      const double t = k * 0.001;
      if (k % 20 == 0) {
        controller::VehicleState s;
        s.position = frames::nedToEnu(m.positionNed());
        s.velocity = frames::nedToEnu(m.velocityNed());
        s.yaw = frames::yawNedToEnu(m.yaw());
        u = ctl.compute(s, ref).u;
        const double e = (s.position - ref.position).head<2>().norm();
        if (run == 0) {
          peak = std::max(peak, s.position.x() - s0.position.x());
          if (e > 0.05) last_out = t;
        } else if (run == 1 && e > 0.2) {
          last_far = t;
        } else if (run == 2) {
          peak = std::max(peak, s.position.z() - s0.position.z());
          if (std::abs(s.position.z() - ref.position.z()) > 0.025) last_out = t;
        }
      }
      fifo.push_back(u);
      m.step(fifo.front());
      fifo.pop_front();
    }
    if (run == 0) {
      r.overshoot_pct = 100.0 * std::max(0.0, peak - 1.0);
      r.settle_s = last_out;
    } else if (run == 1) {
      r.push_recovery_s = last_far;
    } else {
      r.z_overshoot_pct = 100.0 * std::max(0.0, peak - 0.5) / 0.5;
      r.z_settle_s = last_out;
    }
  }
  return r;
}
}  // namespace

int main(int argc, char** argv) {
  bool noise = false;
  std::vector<std::string> files;
  double bw = 0.0, zeta = 0.0;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--noise")) noise = true;
    else if (!std::strcmp(argv[i], "--targets") && i + 1 < argc) std::sscanf(argv[++i], "%lf,%lf", &bw, &zeta);
    else files.push_back(argv[i]);
  }
  const double control_delay = noise ? 0.02 : 0.0;
  for (const std::string& f : files) {
    const model::VehicleParams v = model::readVehicle(f);
    std::printf("== %s (%s)\n", v.name.c_str(), noise ? "AHRS/velocity noise, 25 ms latency, 20 ms control delay" : "exact");
    std::vector<ChannelResult> results;
    for (Channel ch : {Channel::kLat, Channel::kLon, Channel::kCol, Channel::kPed}) {
      SyntheticFlightConfig c;
      c.vehicle = v;
      c.vehicle.actuator_delay_s += control_delay;
      c.excitation.channel = ch;
      c.excitation.amplitude = ch == Channel::kCol ? 0.015 : 0.08;
      IdentifyConfig ic;
      if (v.model.h1.den[4] > 3e4) c.excitation.f_max_hz = ic.frf.f_max_hz = 8.0;  // fast attitude poles
      if (noise) {
        c.angle_noise_rad = 0.0035;   // 0.2 deg: AHRS white noise + vibration
        c.velocity_noise_mps = 0.02;
        c.yaw_noise_rad = 0.0035;
        c.measurement_delay_s = 0.02;
      }
      c.seed = 11;
      const ChannelResult r = identifyChannel(syntheticIdentificationFlight(c), ic);
      if (!r.ok()) {
        std::printf("  %s: %s\n", toString(ch), r.error.c_str());
        continue;
      }
      std::printf("  %s:", toString(ch));
      for (const auto& kv : compareWithVehicle(r, v.model)) std::printf(" %s %.1f%%", kv.first.c_str(), 100.0 * kv.second);
      for (const auto& p : r.pairs) std::printf("; %s VAF %.1f%% delay %.3f s", p.name.c_str(), p.vaf_percent, p.fit.delay_s);
      std::printf("\n");
      results.push_back(r);
    }
    std::vector<std::string> missing;
    double delay = 0.0;
    const model::VehicleParams idv = toVehicle(results, missing, delay);
    DesignTargets t = bw > 0.0 ? DesignTargets::fromBandwidth(bw, zeta) : DesignTargets::paper();
    GainDesign d = designGains(idv.model, delay, t);
    std::printf("  designed on the identified model (delay %.3f s): %s\n", delay,
                d.margin_failure.empty() ? "margins pass" : d.margin_failure.c_str());
    std::printf("%s", describe(d).c_str());
    // The design's poles on the true design models.
    const GainDesign on_truth = analyseGains(d.gains, v.model, v.actuator_delay_s + control_delay + 0.01);
    std::printf("  on the true model:\n%s", describe(on_truth).c_str());
    const StepResult sp = flyStep(v, controller::Gains{}, model::ModelParams{}, control_delay);
    const StepResult sd = flyStep(v, d.gains, idv.model, control_delay);
    for (const auto& row : {std::make_pair("paper gains", sp), std::make_pair("designed gains", sd)})
      std::printf("  %s: 1 m step overshoot %.1f %%, 5 %% settling %.2f s; 1 m/s push recovery %.2f s; 0.5 m climb "
                  "overshoot %.1f %%, 5 %% settling %.2f s\n", row.first, row.second.overshoot_pct, row.second.settle_s,
                  row.second.push_recovery_s, row.second.z_overshoot_pct, row.second.z_settle_s);
  }
  return 0;
}
