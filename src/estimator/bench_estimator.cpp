// bench_estimator: timing of one KF predict + update, and accuracy of the paper's filter and
// the bias variant on synthetic flights of the identified model with the DESIGN.md noise floors.
//   bench_estimator [--out results/bench_estimator.json] [--identify]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "uav_indoor_nav/estimator/kalman_filter.h"
#include "uav_indoor_nav/common/bench_report.h"
#include "uav_indoor_nav/estimator/state_estimator.h"
#include "uav_indoor_nav/estimator/synthetic_flight.h"

using namespace uav_indoor_nav::estimator;

namespace {

using Row = uav_indoor_nav::BenchRow;

template <class Filter>
double timePredictUpdate(int iterations) {
  Filter f;
  typename Filter::Covariance P = Filter::Covariance::Identity() * 0.01;
  f.reset(Filter::State::Zero(), P);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  Eigen::Vector3d a(0.01, -0.02, 0.005);
  double sink = 0.0;
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < iterations; ++i) {
    a.x() = 1e-3 * (i & 7);
    f.predict(0.02, a, R);
    if (i & 1)
      f.updateHeight(-1.5 + 1e-3 * (i & 3), 0.0072, 10.83);
    else
      f.updateVelocity(Eigen::Vector2d(0.01 * (i & 3), 0.0), Eigen::Matrix2d::Identity() * 9e-4, 13.82);
    sink += f.state()(0);
  }
  const auto t1 = std::chrono::steady_clock::now();
  if (sink == 12345.678) std::printf(" ");
  return std::chrono::duration<double, std::micro>(t1 - t0).count() / iterations;
}

struct Flight {
  const char* name;
  SyntheticPlan plan;
};

EstimatorConfig configFor(FilterType type, double initial_height) {
  EstimatorConfig c;
  c.filter = type;
  c.initial_height = initial_height;
  return c;
}

// Q/R identification from simulated logs (training seeds 1..3, not the scored ones):
// R_z = spread of the eq. 13 height against truth on hover logs; the flow's R as the robust
// spread (1.4826 MAD) of flow against the true body velocity; Q by maximising the innovation
// likelihood (truncated at the gate) over log-spaced values, coordinate-wise, on loop logs.
void identify() {
  std::vector<std::vector<SyntheticEvent>> hover, loops;
  for (std::uint32_t seed : {1u, 2u, 3u}) {
    SyntheticPlan h;
    h.loop = false;
    h.duration = 40.0;
    h.seed = seed;
    hover.push_back(simulateFlight(h));
    SyntheticPlan l;
    l.duration = 64.0;
    l.seed = seed;
    loops.push_back(simulateFlight(l));
  }
  // R_z
  double s2 = 0.0;
  std::size_t n = 0;
  for (const auto& ev : hover) {
    BaroReference ref(25);
    double z_true = 0.0;
    for (const auto& e : ev) {
      if (e.type == SyntheticEvent::kTruth) z_true = e.position_ned.z();
      if (e.type != SyntheticEvent::kBaro) continue;
      ref.addSample(e.pressure);
      if (!ref.calibrated()) continue;
      const double z = baroHeightNed(e.pressure, ref.p0()) - 1.5;
      s2 += (z - z_true) * (z - z_true);
      ++n;
    }
  }
  std::printf("identify: baro R_z sigma %.4f m (%zu samples)\n", std::sqrt(s2 / n), n);
  // Flow R: residual against the true body velocity at the stamp (truth interpolated).
  std::vector<double> res;
  for (const auto& ev : loops) {
    std::vector<const SyntheticEvent*> truth;
    for (const auto& e : ev)
      if (e.type == SyntheticEvent::kTruth) truth.push_back(&e);
    for (const auto& e : ev) {
      if (e.type != SyntheticEvent::kFlow) continue;
      const std::size_t i = static_cast<std::size_t>(e.stamp / 0.02);
      if (i + 1 >= truth.size()) continue;
      const double f = (e.stamp - truth[i]->stamp) / 0.02;
      const Eigen::Vector3d v = (1 - f) * truth[i]->velocity_ned + f * truth[i + 1]->velocity_ned;
      const Eigen::Vector3d vb = truth[i]->truth_q_ned_frd.conjugate() * v;
      res.push_back(std::abs(e.flow_frd.x() - vb.x()));
      res.push_back(std::abs(e.flow_frd.y() - vb.y()));
    }
  }
  std::nth_element(res.begin(), res.begin() + res.size() / 2, res.end());
  std::printf("identify: flow R sigma %.4f m/s (robust, %zu values)\n", 1.4826 * res[res.size() / 2], res.size());
  // Q: coordinate-wise search of the innovation NLL.
  for (FilterType type : {FilterType::kPaper, FilterType::kBias}) {
    EstimatorConfig c = configFor(type, 1.5);
    ProcessNoise& q = type == FilterType::kPaper ? c.paper_noise : c.bias_noise;
    auto nll = [&]() {
      double total = 0.0;
      for (const auto& ev : loops) {
        StateEstimator est(c);
        replayFlight(ev, est);
        total += est.innovationNll();
      }
      return total;
    };
    double* params[3] = {&q.position, &q.velocity, &q.bias};
    const int np = type == FilterType::kPaper ? 2 : 3;
    for (int sweep = 0; sweep < 3; ++sweep) {
      for (int k = 0; k < np; ++k) {
        double best = *params[k], best_nll = nll();
        const double centre = best;
        for (double m : {0.1, 0.1778, 0.3162, 0.5623, 1.778, 3.162, 5.623, 10.0}) {
          *params[k] = centre * m;
          const double v = nll();
          if (v < best_nll) {
            best_nll = v;
            best = *params[k];
          }
        }
        *params[k] = best;
      }
    }
    std::printf("identify: %s Q position %.3g m^2/s, velocity %.3g (m/s)^2/s, bias %.3g (m/s^2)^2/s\n",
                type == FilterType::kPaper ? "paper" : "bias", q.position, q.velocity, q.bias);
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::string out = "results/bench_estimator.json";
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--out") && i + 1 < argc) out = argv[++i];
    if (!std::strcmp(argv[i], "--identify")) {
      identify();
      return 0;
    }
  }
  std::vector<Row> rows;

  // --- timing: one predict + one update (alternating baro / flow), as run at 50 Hz
  // Best of 5 batches: the machine is shared, the minimum is the filter's own cost.
  double us_paper = 1e9, us_bias = 1e9;
  for (int rep = 0; rep < 5; ++rep) {
    us_paper = std::min(us_paper, timePredictUpdate<PaperKalmanFilter>(200000));
    us_bias = std::min(us_bias, timePredictUpdate<BiasKalmanFilter>(200000));
  }
  rows.push_back({"estimator", "paper_predict_update", us_paper, "us", "<= 5", us_paper <= 5.0});
  rows.push_back({"estimator", "bias_predict_update", us_bias, "us", "<= 5", us_bias <= 5.0});

  // --- accuracy on synthetic flights (3 seeds each), both filters
  std::vector<Flight> flights;
  for (std::uint32_t seed : {11u, 12u, 13u}) {
    SyntheticPlan hover;
    hover.loop = false;
    hover.duration = 40.0;
    hover.seed = seed;
    flights.push_back({"hover", hover});
    SyntheticPlan loop;
    loop.duration = 64.0;  // one 28 m loop at 0.5 m/s after 2 s hover, then 6 s more
    loop.seed = seed;
    flights.push_back({"loop", loop});
  }
  double wall_s = 0.0;
  std::uint64_t ticks = 0;
  for (FilterType type : {FilterType::kPaper, FilterType::kBias}) {
    const char* fname = type == FilterType::kPaper ? "paper" : "bias";
    for (const char* kind : {"hover", "loop"}) {
      double worst_h = 0, worst_v = 0, worst_d = 0, worst_ate = 0;
      for (const Flight& f : flights) {
        if (std::strcmp(f.name, kind)) continue;
        const auto ev = simulateFlight(f.plan);
        StateEstimator est(configFor(type, f.plan.height));
        const auto t0 = std::chrono::steady_clock::now();
        const EstimatorScore s = replayFlight(ev, est);
        wall_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        ticks += est.counters().ticks;
        worst_h = std::max(worst_h, s.heightRmse());
        worst_v = std::max(worst_v, s.velocityRmse());
        worst_d = std::max(worst_d, s.driftPercent());
        worst_ate = std::max(worst_ate, s.ateRmse());
        std::printf("%-6s %-5s seed %2u: height %.3f m  vel %.3f m/s  drift %.2f %%  final %.3f m  ate %.3f m  (%.1f m)"
                    "  gated baro %llu flow %llu\n",
                    fname, kind, f.plan.seed, s.heightRmse(), s.velocityRmse(), s.driftPercent(), s.positionDrift(),
                    s.ateRmse(), s.distance(), (unsigned long long)est.counters().baro_gate_rejections,
                    (unsigned long long)est.counters().flow_gate_rejections);
      }
      const std::string st = std::string("estimator_") + fname + "_" + kind;
      rows.push_back({st, "est_height_rmse_m", worst_h, "m", "<= 0.10", worst_h <= 0.10});
      rows.push_back({st, "est_velocity_rmse_mps", worst_v, "m/s", "<= 0.05", worst_v <= 0.05});
      if (!std::strcmp(kind, "loop")) {
        rows.push_back({st, "drift_percent", worst_d, "%", "<= 1.0", worst_d <= 1.0});
        rows.push_back({st, "ate_rmse_m", worst_ate, "m", "", true});
      }
    }
    // Flow cut for 3 s mid-flight: velocity error 1 s after it returns, covariance growth.
    double worst_after = 0.0, min_growth = 1e9;
    for (std::uint32_t seed : {11u, 12u, 13u}) {
      SyntheticPlan p;
      p.duration = 40.0;
      p.seed = seed;
      p.flow_cut_start = 20.0;
      p.flow_cut_length = 3.0;
      const auto ev = simulateFlight(p);
      StateEstimator est(configFor(type, p.height));
      std::vector<EstimatorOutput> trace;
      const EstimatorScore s = replayFlight(ev, est, true, &trace);
      double var_before = 0, var_end = 0;
      for (const auto& o : trace) {
        if (std::abs(o.t - 20.0) < 1e-6) var_before = o.velocity_covariance.topLeftCorner<2, 2>().trace();
        if (std::abs(o.t - 23.0) < 1e-6) var_end = o.velocity_covariance.topLeftCorner<2, 2>().trace();
      }
      const double during = s.maxVelocityError(20.0, 23.0);
      const double after = s.maxVelocityError(24.0, 30.0);
      std::printf("%-6s flowcut seed %2u: max vel err during cut %.3f m/s, from 1 s after return %.3f m/s, "
                  "var growth x%.1f\n", fname, seed, during, after, var_end / var_before);
      worst_after = std::max(worst_after, after);
      min_growth = std::min(min_growth, var_end / var_before);
    }
    const std::string st = std::string("estimator_") + fname + "_flowcut";
    rows.push_back({st, "max_vel_err_1s_after", worst_after, "m/s", "<= 0.05", worst_after <= 0.05});
    rows.push_back({st, "vel_cov_growth", min_growth, "x", "> 1", min_growth > 1.0});
  }
  const double tick_us = 1e6 * wall_s / std::max<std::uint64_t>(1, ticks);
  rows.push_back({"estimator", "tick_with_replay", tick_us, "us", "", true});

  uav_indoor_nav::printBenchRows(rows);
  return uav_indoor_nav::writeBenchRows(out, rows) ? 0 : 1;
}
