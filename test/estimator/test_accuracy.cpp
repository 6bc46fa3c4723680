// Accuracy of both filters on synthetic flights of the identified model (src/model) with the
// DESIGN.md sensor noise floors; flow simulated from the true body velocity with white noise
// and outliers. Seeds differ from the ones Q/R were identified on (1..3, bench --identify).
#include <gtest/gtest.h>

#include "uav_indoor_nav/estimator/synthetic_flight.h"

using namespace uav_indoor_nav::estimator;

namespace {
EstimatorConfig config(FilterType type, double h) {
  EstimatorConfig c;
  c.filter = type;
  c.initial_height = h;
  return c;
}
}  // namespace

class Accuracy : public ::testing::TestWithParam<FilterType> {};

TEST_P(Accuracy, HoverMeetsTargets) {
  SyntheticPlan p;
  p.loop = false;
  p.duration = 30.0;
  p.seed = 21;
  const auto ev = simulateFlight(p);
  StateEstimator est(config(GetParam(), p.height));
  const EstimatorScore s = replayFlight(ev, est);
  EXPECT_GT(s.samples(), 1400u);
  EXPECT_LE(s.heightRmse(), 0.10);
  EXPECT_LE(s.velocityRmse(), 0.05);
  EXPECT_LE(s.ateRmse(), 0.15);
  EXPECT_EQ(est.counters().non_finite, 0u);
}

TEST_P(Accuracy, FullLoopMeetsTargets) {
  SyntheticPlan p;  // 8 m x 6 m rectangle at 0.5 m/s: one 28 m loop and a bit
  p.duration = 64.0;
  p.seed = 22;
  const auto ev = simulateFlight(p);
  StateEstimator est(config(GetParam(), p.height));
  const EstimatorScore s = replayFlight(ev, est);
  EXPECT_GT(s.distance(), 28.0);
  EXPECT_LE(s.heightRmse(), 0.10);
  EXPECT_LE(s.velocityRmse(), 0.05);
  EXPECT_LE(s.driftPercent(), 1.0);
  // Outliers (2 % of the flow frames) were gated.
  EXPECT_GT(est.counters().flow_gate_rejections, 10u);
}

TEST_P(Accuracy, FlowCutThreeSeconds) {
  SyntheticPlan p;
  p.duration = 32.0;
  p.seed = 23;
  p.flow_cut_start = 20.0;
  p.flow_cut_length = 3.0;
  const auto ev = simulateFlight(p);
  StateEstimator est(config(GetParam(), p.height));
  std::vector<EstimatorOutput> trace;
  const EstimatorScore s = replayFlight(ev, est, true, &trace);
  double var_before = -1, var_end = -1;
  for (const auto& o : trace) {
    if (std::abs(o.t - 20.0) < 1e-6) var_before = o.velocity_covariance.topLeftCorner<2, 2>().trace();
    if (std::abs(o.t - 23.0) < 1e-6) var_end = o.velocity_covariance.topLeftCorner<2, 2>().trace();
  }
  ASSERT_GT(var_before, 0.0);
  EXPECT_GT(var_end, 3.0 * var_before);  // runs on IMU + baro, covariance grows
  EXPECT_LE(s.maxVelocityError(24.0, 32.0), 0.05);  // back within 0.05 m/s 1 s after flow returns
  EXPECT_LE(s.heightRmse(), 0.10);
}

TEST_P(Accuracy, PushIsFollowedNotGatedAway) {
  // The paper's disturbance test: a 1 m/s kick. The accelerometer cannot see an instantaneous
  // kick, so the first flow frames after it fail the gate; two that agree are fused.
  SyntheticPlan p;
  p.loop = false;
  p.duration = 16.0;
  p.seed = 26;
  p.push_at = 10.0;
  const auto ev = simulateFlight(p);
  StateEstimator est(config(GetParam(), p.height));
  const EstimatorScore s = replayFlight(ev, est, true);
  EXPECT_GT(s.maxVelocityError(10.0, 10.1), 0.5);    // the kick itself
  EXPECT_LE(s.maxVelocityError(10.2, 16.0), 0.05);   // followed within 0.2 s
  EXPECT_GE(est.counters().flow_forced, 1u);
}

INSTANTIATE_TEST_SUITE_P(Filters, Accuracy, ::testing::Values(FilterType::kPaper, FilterType::kBias),
                         [](const auto& info) { return info.param == FilterType::kPaper ? "paper" : "bias"; });

TEST(AccuracyComparison, BiasStateBeatsPaperFilterWithoutFlow) {
  // Beyond the paper: during a flow outage the bias state keeps the accelerometer bias
  // (DESIGN.md: up to 0.05 m/s^2) and the attitude bias out of the velocity.
  double paper = 0, bias = 0, paper_rmse = 0, bias_rmse = 0;
  for (std::uint32_t seed : {24u, 25u}) {
    SyntheticPlan p;
    p.duration = 26.0;
    p.seed = seed;
    p.flow_cut_start = 20.0;
    p.flow_cut_length = 3.0;
    const auto ev = simulateFlight(p);
    StateEstimator a(config(FilterType::kPaper, p.height)), b(config(FilterType::kBias, p.height));
    const EstimatorScore sa = replayFlight(ev, a, true), sb = replayFlight(ev, b, true);
    paper = std::max(paper, sa.maxVelocityError(20.0, 23.0));
    bias = std::max(bias, sb.maxVelocityError(20.0, 23.0));
    paper_rmse = std::max(paper_rmse, sa.velocityRmse());
    bias_rmse = std::max(bias_rmse, sb.velocityRmse());
  }
  EXPECT_LT(bias, 0.5 * paper);
  EXPECT_LT(bias_rmse, paper_rmse);
}

TEST(SyntheticFlight, SameSeedSameLog) {
  SyntheticPlan p;
  p.duration = 3.0;
  const auto a = simulateFlight(p), b = simulateFlight(p);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].type, b[i].type);
    EXPECT_EQ(a[i].specific_force_frd, b[i].specific_force_frd);
    EXPECT_EQ(a[i].pressure, b[i].pressure);
  }
  // 100 Hz IMU, 50 Hz baro and truth, 30 Hz flow over 3 s.
  std::size_t n[4] = {0, 0, 0, 0};
  for (const auto& e : a) ++n[e.type];
  EXPECT_EQ(n[SyntheticEvent::kImu], 301u);
  EXPECT_EQ(n[SyntheticEvent::kBaro], 151u);
  EXPECT_EQ(n[SyntheticEvent::kTruth], 151u);
  EXPECT_EQ(n[SyntheticEvent::kFlow], 90u);  // frames ending at 1/30 .. 3.0 s
}
