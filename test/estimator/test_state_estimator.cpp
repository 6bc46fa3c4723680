// StateEstimator: tick timing, at-rest behaviour, delayed (out-of-sequence) measurements,
// bad input (NaN/inf, dt <= 0, stamps going backwards) and the clean reset on a time jump.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "uav_indoor_nav/estimator/flow_sample_msg.h"
#include "uav_indoor_nav/estimator/state_estimator.h"

using namespace uav_indoor_nav::estimator;

namespace {
const double kNan = std::numeric_limits<double>::quiet_NaN();
const double kInf = std::numeric_limits<double>::infinity();

// The laser odometry of a vehicle that does not move sideways (40 Hz): the baro offset is then
// estimated, which the climb rate and the floor need (a second height source).
void stillLaser(StateEstimator& e, double t) {
  LaserSample l;
  l.t = t;
  l.covariance = Eigen::Matrix2d::Identity() * 1e-4;
  l.dt = 0.025;
  l.position_covariance = Eigen::Matrix2d::Identity() * 1e-4;
  l.has_position = true;
  e.addLaser(l);
}

ImuSample restImu(double t, const EstimatorConfig& c = {}) {
  ImuSample s;
  s.t = t;
  s.specific_force_frd = Eigen::Vector3d(0.0, 0.0, -c.gravity);
  return s;
}

// A vehicle moving north at 0.2 m/s, level, height 1.5 m: deterministic noisy sensors, fed in
// the same order as the lockstep simulator (IMU at 100 Hz first, then baro at 50 Hz, flow at
// 30 Hz stamped mid-frame and arriving at the frame end).
struct Feed {
  std::mt19937 rng{7};
  std::normal_distribution<double> g{0.0, 1.0};
  double p0 = 101325.0;
  void imu(StateEstimator& e, double t) {
    ImuSample s = restImu(t);
    s.specific_force_frd += 0.03 * Eigen::Vector3d(g(rng), g(rng), g(rng));
    e.addImu(s);
  }
  void baro(StateEstimator& e, double t) { e.addBaro(t, p0 + 1.0 * g(rng)); }
  FlowSample flow(double stamp) {
    FlowSample f;
    f.t = stamp;
    f.velocity_frd = Eigen::Vector2d(0.2, 0.0) + 0.03 * Eigen::Vector2d(g(rng), g(rng));
    f.covariance = Eigen::Matrix2d::Identity() * 9e-4;
    return f;
  }
};
}  // namespace

TEST(StateEstimator, OneCyclePerTickStampedAtTheTick) {
  StateEstimator e;
  int ticks = 0;
  for (int k = 0; k <= 100; ++k) {  // IMU at 100 Hz from t = 0
    const auto r = e.addImu(restImu(0.01 * k));
    EXPECT_EQ(r.status, InputStatus::kAccepted);
    if (r.tick) {
      EXPECT_NEAR(e.output().t, 0.02 * ticks, 1e-9);
      ++ticks;
    }
    EXPECT_EQ(r.tick, k % 2 == 0) << k;
  }
  EXPECT_EQ(ticks, 51);
  EXPECT_EQ(e.counters().ticks, 51u);
  // At rest, level, no measurements: the state stays put, its covariance grows.
  EXPECT_LT(e.output().velocity_ned.norm(), 1e-9);
  EXPECT_GT(e.output().velocity_covariance(0, 0), 0.1 * 0.1);
}

TEST(StateEstimator, InitialHeightAndP0FromFirstSamples) {
  EstimatorConfig c;
  c.initial_height = 1.5;
  c.baro_init_samples = 10;
  StateEstimator e(c);
  for (int k = 0; k <= 200; ++k) {
    const double t = 0.01 * k;
    e.addImu(restImu(t));
    if (k % 2 == 0) e.addBaro(t, 101307.0 + (k % 4 == 0 ? 0.5 : -0.5));
  }
  EXPECT_TRUE(e.baroCalibrated());
  EXPECT_NEAR(e.p0(), 101307.0, 0.06);
  EXPECT_NEAR(e.output().position_ned.z(), -1.5, 0.02);
  EXPECT_NEAR(e.output().position_ned.x(), 0.0, 1e-9);
  // A fixed P0 by parameter: 1 Pa lower pressure reads 8.3 cm higher.
  c.p0_pa = 101308.0;
  StateEstimator f(c);
  for (int k = 0; k <= 400; ++k) {
    const double t = 0.01 * k;
    f.addImu(restImu(t));
    if (k % 2 == 0) f.addBaro(t, 101307.0);
  }
  EXPECT_NEAR(f.output().position_ned.z(), -1.5 - 0.0832, 0.01);
}

TEST(StateEstimator, LateFlowIsFusedAtItsStamp) {
  // The same samples; flow handed in on time in one estimator, two ticks late in the other.
  // After the late one is re-run from the tick before its stamp, both agree exactly.
  Feed fa, fb;
  StateEstimator a, b;
  std::vector<std::pair<double, FlowSample>> late;
  for (int k = 0; k <= 300; ++k) {
    const double t = 0.01 * k;
    fa.imu(a, t);
    fb.imu(b, t);
    if (k % 2 == 0) {
      fa.baro(a, t);
      fb.baro(b, t);
    }
    if (k % 3 == 1) {  // a flow every 30 ms stamped 15 ms back
      const FlowSample f = fa.flow(t - 0.015);
      fb.flow(t - 0.015);
      a.addFlow(f);
      late.push_back({t + 0.04, f});
    }
    while (!late.empty() && late.front().first <= t + 1e-9) {
      b.addFlow(late.front().second);
      late.erase(late.begin());
    }
  }
  // Hand the last late ones in, then one more tick on both.
  for (auto& l : late) b.addFlow(l.second);
  for (double t : {3.01, 3.02}) {
    fa.imu(a, t);
    fb.imu(b, t);
  }
  EXPECT_EQ(a.counters().flow, b.counters().flow);
  EXPECT_LT((a.output().position_ned - b.output().position_ned).norm(), 1e-9);
  EXPECT_LT((a.output().velocity_ned - b.output().velocity_ned).norm(), 1e-9);
  EXPECT_NEAR(a.output().velocity_ned.x(), 0.2, 0.03);
  EXPECT_NEAR(a.output().position_ned.x(), 0.2 * 3.02, 0.1);
}

TEST(StateEstimator, FlowRotatedFromBodyToNed) {
  // Yawed 90 deg (nose east): forward body flow is east in NED.
  StateEstimator e;
  const Eigen::Quaterniond q(Eigen::AngleAxisd(M_PI_2, Eigen::Vector3d::UnitZ()));
  for (int k = 0; k <= 200; ++k) {
    ImuSample s = restImu(0.01 * k);
    s.q_ned_frd = q;
    e.addImu(s);
    if (k % 3 == 0) {
      FlowSample f;
      f.t = 0.01 * k;
      f.velocity_frd = Eigen::Vector2d(0.3, 0.0);
      f.covariance = Eigen::Matrix2d::Identity() * 1e-3;
      e.addFlow(f);
    }
  }
  EXPECT_NEAR(e.output().velocity_ned.x(), 0.0, 0.01);
  EXPECT_NEAR(e.output().velocity_ned.y(), 0.3, 0.01);
}

TEST(StateEstimator, NonFiniteInputRejectedAndCountedStateUntouched) {
  Feed fa, fb;
  StateEstimator a, b;
  for (int k = 0; k <= 100; ++k) {
    const double t = 0.01 * k;
    fa.imu(a, t);
    fb.imu(b, t);
    if (k % 2 == 0) {
      fa.baro(a, t);
      fb.baro(b, t);
    }
    if (k == 40) {  // only b sees the bad samples
      ImuSample s = restImu(t + 0.005);
      s.specific_force_frd.x() = kNan;
      EXPECT_EQ(b.addImu(s).status, InputStatus::kRejectedNonFinite);
      s = restImu(t + 0.005);
      s.q_ned_frd.coeffs() << kInf, 0, 0, 1;
      EXPECT_EQ(b.addImu(s).status, InputStatus::kRejectedNonFinite);
      s = restImu(kNan);
      EXPECT_EQ(b.addImu(s).status, InputStatus::kRejectedNonFinite);
      EXPECT_EQ(b.addBaro(t + 0.001, kNan), InputStatus::kRejectedNonFinite);
      EXPECT_EQ(b.addBaro(t + 0.001, kInf), InputStatus::kRejectedNonFinite);
      EXPECT_EQ(b.addBaro(t + 0.001, -5.0), InputStatus::kRejectedNonFinite);
      FlowSample f;
      f.t = t;
      f.velocity_frd = Eigen::Vector2d(kNan, 0.0);
      EXPECT_EQ(b.addFlow(f), InputStatus::kRejectedNonFinite);
      f.velocity_frd = Eigen::Vector2d(0.0, 0.0);
      f.covariance(1, 1) = kInf;
      EXPECT_EQ(b.addFlow(f), InputStatus::kRejectedNonFinite);
    }
  }
  EXPECT_EQ(b.counters().non_finite, 8u);
  EXPECT_EQ(a.counters().non_finite, 0u);
  EXPECT_EQ(a.output().position_ned, b.output().position_ned);
  EXPECT_EQ(a.output().velocity_ned, b.output().velocity_ned);
  EXPECT_EQ(a.output().position_covariance, b.output().position_covariance);
}

TEST(StateEstimator, RepeatedAndBackwardStampsRejected) {
  StateEstimator e;
  for (int k = 0; k <= 10; ++k) e.addImu(restImu(0.01 * k));
  EXPECT_EQ(e.addImu(restImu(0.10)).status, InputStatus::kRejectedNonPositiveDt);  // dt = 0
  EXPECT_EQ(e.addImu(restImu(0.05)).status, InputStatus::kRejectedBackwards);      // back 50 ms
  EXPECT_EQ(e.addBaro(0.08, 101325.0), InputStatus::kAccepted);
  EXPECT_EQ(e.addBaro(0.08, 101325.0), InputStatus::kRejectedNonPositiveDt);
  EXPECT_EQ(e.addBaro(0.06, 101325.0), InputStatus::kRejectedBackwards);
  FlowSample f;
  f.t = 0.09;
  EXPECT_EQ(e.addFlow(f), InputStatus::kAccepted);
  EXPECT_EQ(e.addFlow(f), InputStatus::kRejectedNonPositiveDt);
  f.t = 0.07;
  EXPECT_EQ(e.addFlow(f), InputStatus::kRejectedBackwards);
  EXPECT_EQ(e.counters().non_positive_dt, 3u);
  EXPECT_EQ(e.counters().backwards, 3u);
  EXPECT_EQ(e.counters().resets, 0u);
  // Older than the kept history (0.3 s): too old.
  for (int k = 11; k <= 100; ++k) e.addImu(restImu(0.01 * k));
  f.t = 0.5;
  EXPECT_EQ(e.addFlow(f), InputStatus::kRejectedTooOld);
  EXPECT_EQ(e.counters().too_old, 1u);
}

TEST(StateEstimator, BackwardTimeJumpResetsCleanly) {
  // A bag played in a loop: after the jump the estimator behaves exactly like a fresh one.
  EstimatorConfig c;
  c.initial_height = 1.5;
  StateEstimator looped(c), fresh(c);
  Feed f1, f2, f3;
  for (int k = 0; k <= 300; ++k) {  // first pass: moving, 3 s
    const double t = 100.0 + 0.01 * k;
    f1.imu(looped, t);
    if (k % 2 == 0) f1.baro(looped, t);
    if (k % 3 == 1) looped.addFlow(f1.flow(t - 0.015));
  }
  EXPECT_GT(looped.output().position_ned.x(), 0.3);
  f2.p0 = f3.p0 = 101000.0;  // the second pass sees another P0: must be re-estimated
  bool reset_seen = false;
  for (int k = 0; k <= 200; ++k) {
    const double t = 100.0 + 0.01 * k;
    f2.imu(fresh, t);
    const auto r = (f3.imu(looped, t), looped.counters().resets);
    reset_seen = reset_seen || r == 1u;
    if (k % 2 == 0) {
      f2.baro(fresh, t);
      f3.baro(looped, t);
    }
    if (k % 3 == 1) {
      fresh.addFlow(f2.flow(t - 0.015));
      looped.addFlow(f3.flow(t - 0.015));
    }
  }
  EXPECT_TRUE(reset_seen);
  EXPECT_EQ(looped.counters().resets, 1u);
  EXPECT_NEAR(looped.p0(), fresh.p0(), 1e-9);
  EXPECT_LT((looped.output().position_ned - fresh.output().position_ned).norm(), 1e-12);
  EXPECT_LT((looped.output().velocity_ned - fresh.output().velocity_ned).norm(), 1e-12);
  EXPECT_NEAR(looped.output().t, fresh.output().t, 1e-12);
  EXPECT_NEAR(looped.output().position_ned.z(), -1.5, 0.05);
}

TEST(StateEstimator, LongForwardGapResets) {
  StateEstimator e;
  for (int k = 0; k <= 10; ++k) e.addImu(restImu(0.01 * k));
  const auto r = e.addImu(restImu(5.0));
  EXPECT_TRUE(r.reset);
  EXPECT_EQ(e.counters().resets, 1u);
  EXPECT_TRUE(r.tick);  // 5.0 lies on the grid: the fresh filter publishes at once
  EXPECT_NEAR(e.output().t, 5.0, 1e-9);
}

// A dropout in the air: the filter restarts, the barometer's reference (taken on the floor)
// stays, so the height comes back at once; a bag loop (backwards) takes P0 again.
TEST(StateEstimator, ForwardGapKeepsTheBaroReference) {
  StateEstimator e;
  const double p0 = 101325.0, p_air = p0 - 18.0;  // about 1.5 m up
  for (int k = 0; k <= 100; ++k) {
    e.addImu(restImu(0.01 * k));
    if (k % 2 == 0) e.addBaro(0.01 * k, p0);
  }
  ASSERT_TRUE(e.baroCalibrated());
  for (int k = 0; k <= 100; ++k) {  // IMU lost for 3 s, in the air
    e.addImu(restImu(4.0 + 0.01 * k));
    if (k % 2 == 0) e.addBaro(4.0 + 0.01 * k, p_air);
  }
  EXPECT_EQ(e.counters().resets, 1u);
  EXPECT_DOUBLE_EQ(e.p0(), p0);
  EXPECT_NEAR(-e.output().position_ned.z(), 1.5, 0.15);
  for (int k = 0; k <= 100; ++k) {  // back in time: a new flight, P0 from its first samples
    e.addImu(restImu(0.01 * k));
    if (k % 2 == 0) e.addBaro(0.01 * k, p_air);
  }
  EXPECT_EQ(e.counters().resets, 2u);
  EXPECT_DOUBLE_EQ(e.p0(), p_air);
  EXPECT_NEAR(e.output().position_ned.z(), 0.0, 0.05);
}

TEST(StateEstimator, LostImuSamplesCountedAsGapWithoutReset) {
  // 100 Hz with jitter, then 5 samples lost: one gap of 60 ms, reported, the filter runs on.
  StateEstimator e;
  for (int k = 0; k <= 100; ++k) e.addImu(restImu(0.01 * k + (k % 2 ? 0.002 : 0.0)));
  EXPECT_EQ(e.counters().imu_gaps, 0u);
  const auto r = e.addImu(restImu(1.06));
  EXPECT_NEAR(r.gap, 0.06, 1e-9);
  EXPECT_FALSE(r.reset);
  EXPECT_EQ(r.status, InputStatus::kAccepted);
  for (int k = 107; k <= 150; ++k) EXPECT_DOUBLE_EQ(e.addImu(restImu(0.01 * k)).gap, 0.0);
  EXPECT_EQ(e.counters().imu_gaps, 1u);
  EXPECT_EQ(e.counters().resets, 0u);
}

TEST(StateEstimator, PaperFilterSelectable) {
  EstimatorConfig c;
  c.filter = FilterType::kPaper;
  StateEstimator e(c);
  Feed f;
  for (int k = 0; k <= 300; ++k) {
    const double t = 0.01 * k;
    f.imu(e, t);
    if (k % 3 == 1) e.addFlow(f.flow(t - 0.015));
  }
  EXPECT_NEAR(e.output().velocity_ned.x(), 0.2, 0.03);
  EXPECT_EQ(e.output().bias_frd, Eigen::Vector3d::Zero());
  // Switching the filter type resets.
  c.filter = FilterType::kBias;
  e.setConfig(c);
  EXPECT_FALSE(e.initialized());
}

// Standing on the floor (the flight manager's disarmed/armed/landed) with a biased, noisy
// accelerometer and no flow: without zero-velocity updates the velocity runs away; with them it
// stays at zero, the position does not move and the bias is learnt, so the first seconds after
// the take-off drift less too.
TEST(StateEstimator, AtRestZeroVelocityUpdatesStopTheDriftAndLearnTheBias) {
  const Eigen::Vector3d bias(0.06, -0.04, 0.0);  // [m/s^2] FRD
  auto run = [&](bool at_rest, double rest_s, double after_s) {
    StateEstimator e;
    Feed f;
    e.setAtRest(at_rest);
    const int n_rest = static_cast<int>(rest_s * 100.0), n_all = static_cast<int>((rest_s + after_s) * 100.0);
    for (int k = 0; k <= n_all; ++k) {
      const double t = 0.01 * k;
      if (k == n_rest) e.setAtRest(false);
      ImuSample s = restImu(t);
      s.specific_force_frd += bias + 0.03 * Eigen::Vector3d(f.g(f.rng), f.g(f.rng), f.g(f.rng));
      e.addImu(s);
      if (k % 2 == 0) f.baro(e, t);
      if (k == n_rest - 1) {
        EXPECT_LT(e.output().velocity_ned.norm(), at_rest ? 0.01 : 1e9);
        EXPECT_LT(e.output().position_ned.head<2>().norm(), at_rest ? 0.01 : 1e9);
      }
    }
    return e;
  };
  const StateEstimator off = run(false, 30.0, 0.0);
  EXPECT_GT(off.output().velocity_ned.head<2>().norm(), 0.5);  // 30 s of an uncorrected bias
  EXPECT_EQ(off.counters().at_rest_updates, 0u);
  const StateEstimator on = run(true, 30.0, 0.0);
  EXPECT_LT(on.output().velocity_ned.norm(), 0.01);
  EXPECT_NEAR(on.output().bias_frd.x(), bias.x(), 0.01);
  EXPECT_NEAR(on.output().bias_frd.y(), bias.y(), 0.01);
  EXPECT_NEAR(on.counters().at_rest_updates, 1500u, 1u);
  // 3 s after leaving the floor on the IMU alone: the learnt bias keeps the velocity small.
  const StateEstimator later = run(true, 30.0, 3.0);
  const StateEstimator fresh = run(false, 0.0, 3.0);
  EXPECT_LT(later.output().velocity_ned.head<2>().norm(), 0.03);
  EXPECT_GT(fresh.output().velocity_ned.head<2>().norm(), 0.1);
}

// Hover at 1.5 m under an indoor baro (ventilation wander 1.5 Pa RMS, 8 s, ~0.12 m; 1 Pa white):
// the baro alone carries the wander into the height; with the flow's climb rate (0.02 m/s white)
// the height holds and the baro offset takes the wander. cruise: as if faster than
// climb_max_speed_mps (0 here), where the climb rate waits climb_cruise_after_s after the last
// other height.
static double climbHover(bool climb, bool laser, double* offset_rms, bool cruise = false,
                         double cruise_after = 3.0, EstimatorCounters* counters = nullptr) {
  EstimatorConfig c;
  c.initial_height = 1.5;
  c.use_flow_climb = climb;
  c.baro_offset_tau_s = 8.0;
  if (cruise) c.climb_max_speed_mps = 0.0;
  c.climb_cruise_after_s = cruise_after;
  StateEstimator e(c);
  std::mt19937 rng(11);
  std::normal_distribution<double> g(0.0, 1.0);
  const double p0 = 101325.0, tau = 8.0, sigma_pa = 1.5;
  double wander = 0.0, se = 0.0, so = 0.0;
  int n = 0;
  for (int k = 0; k <= 12000; ++k) {  // 120 s at 100 Hz
    const double t = 0.01 * k;
    ImuSample s = restImu(t, c);
    s.specific_force_frd += 0.03 * Eigen::Vector3d(g(rng), g(rng), g(rng));
    e.addImu(s);
    wander = wander * std::exp(-0.01 / tau) + sigma_pa * std::sqrt(1.0 - std::exp(-0.02 / tau)) * g(rng);
    if (k % 2 == 0) e.addBaro(t, p0 + (k > 50 ? wander : 0.0) + 1.0 * g(rng));
    if (laser && k % 5 == 2 && k > 100) stillLaser(e, t - 0.005);
    if (k % 3 == 0 && k > 0) {
      FlowSample f;
      f.t = t - 0.015;
      f.velocity_frd = 0.03 * Eigen::Vector2d(g(rng), g(rng));
      f.covariance = Eigen::Matrix2d::Identity() * 9e-4;
      f.climb_frd = 0.02 * g(rng);
      f.climb_var = 4e-4;
      e.addFlow(f);
    }
    if (t > 10.0 && k % 2 == 0) {
      se += std::pow(e.output().position_ned.z() + 1.5, 2);
      so += std::pow(-wander / 12.0, 2);  // the wander as a height [m] (about 12 Pa/m)
      ++n;
    }
  }
  *offset_rms = std::sqrt(so / n);
  if (counters) *counters = e.counters();
  if (cruise) return std::sqrt(se / n);
  if (climb && laser) {
    EXPECT_GT(e.counters().climb, 3000u);
    EXPECT_GT(e.output().baro_offset_variance, 0.0);
  } else {
    EXPECT_EQ(e.counters().climb, 0u);
  }
  return std::sqrt(se / n);
}

TEST(StateEstimator, FlowClimbRateHoldsTheHeightThroughTheBaroWander) {
  auto run = [](bool climb, bool laser, double* offset_rms) { return climbHover(climb, laser, offset_rms); };
  double wander_off = 0.0, wander_on = 0.0;
  const double off = run(false, true, &wander_off), on = run(true, true, &wander_on);
  EXPECT_GT(wander_off, 0.08);  // the wander is there: ~0.12 m
  EXPECT_GT(off, 0.6 * wander_off);  // the baro alone follows it
  EXPECT_LT(on, 0.5 * off);
  // Without the laser (flow and baro alone) the climb rate is not used: the baro's errors reach
  // the health checks as before.
  double w = 0.0;
  EXPECT_NEAR(run(true, false, &w), run(false, false, &w), 1e-12);
  std::printf("height RMS: baro alone %.3f m, with the climb rate %.3f m (wander %.3f m)\n", off, on, wander_off);
}

// Faster than climb_max_speed_mps the mount leaks the speed into the climb rate: not used while
// the laser/flow ratio or a range gives heights, used where neither came for
// climb_cruise_after_s (a corridor the scans slide along: corridor_loop seed 4 on the realistic
// twin, replayed, drift 11.4 % -> 3.0 %, height RMSE 0.060 -> 0.022 m). Here the laser stands
// still (no laser/flow height), so the climb rate is used at "speed" unless cruise_after is 0.
TEST(StateEstimator, FlowClimbRateAtSpeedOnlyWhereNoOtherHeightCame) {
  double w = 0.0;
  EstimatorCounters used, never;
  const double on = climbHover(true, true, &w, true, 3.0, &used);
  const double off = climbHover(true, true, &w, true, 0.0, &never);
  EXPECT_GT(used.climb, 3000u);
  EXPECT_EQ(never.climb, 0u);
  EXPECT_GT(never.climb_skipped_moving, 3000u);
  EXPECT_LT(on, 0.5 * off);
}

// Standing on the floor at 0.1 m with the rotors turning: the baro reads 0.3 m lower (ground
// effect, 3.6 Pa). Without the floor the estimate sinks below it; with floor_height_m it stays.
TEST(StateEstimator, FloorConstraintKeepsTheEstimateAboveTheFloor) {
  auto run = [](double floor_height, std::uint64_t* hits, bool laser = true) {
    EstimatorConfig c;
    c.initial_height = 0.1;
    c.use_floor = floor_height >= 0.0;
    c.floor_height_m = floor_height;
    StateEstimator e(c);
    Feed f;
    double lowest = 1e9;
    for (int k = 0; k <= 3000; ++k) {  // 30 s at 100 Hz
      const double t = 0.01 * k;
      f.imu(e, t);
      if (k % 2 == 0) e.addBaro(t, f.p0 + (t > 1.0 ? 3.6 : 0.0) + 1.0 * f.g(f.rng));
      if (laser && k % 5 == 2 && k > 100) stillLaser(e, t - 0.005);
      if (t > 2.0) lowest = std::min(lowest, -e.output().position_ned.z());
    }
    *hits = e.counters().floor_constraints;
    return lowest;
  };
  std::uint64_t hits_off = 0, hits_on = 0;
  EXPECT_LT(run(-1.0, &hits_off), -0.1);  // sinks 0.2 m or more below the floor
  EXPECT_EQ(hits_off, 0u);
  EXPECT_GT(run(0.1, &hits_on), 0.1 - 0.03);
  EXPECT_GT(hits_on, 100u);
  // Flow and baro alone: not used (a baro read too low would be hidden at the floor).
  EXPECT_LT(run(0.1, &hits_on, false), -0.1);
  EXPECT_EQ(hits_on, 0u);
}

// flow/twist to FlowSample: the climb rate (FLU z up -> FRD down) only with a finite variance
// of its own; a NaN z or no z variance leaves the horizontal velocity in use, no climb rate.
TEST(StateEstimator, FlowTwistClimbRateOnlyWithItsOwnFiniteVariance) {
  geometry_msgs::TwistWithCovarianceStamped m;
  m.header.stamp.sec = 12;
  m.header.stamp.nsec = 500000000;
  m.twist.twist.linear.x = 0.4;
  m.twist.twist.linear.y = 0.1;
  m.twist.twist.linear.z = 0.05;  // climbing (FLU)
  m.twist.covariance[0] = m.twist.covariance[7] = 1e-4;
  m.twist.covariance[14] = 4e-4;
  FlowSample f = flowSampleFromTwist(m);
  EXPECT_DOUBLE_EQ(f.t, 12.5);
  EXPECT_DOUBLE_EQ(f.velocity_frd.y(), -0.1);
  EXPECT_DOUBLE_EQ(f.climb_frd, -0.05);
  EXPECT_DOUBLE_EQ(f.climb_var, 4e-4);
  m.twist.twist.linear.z = std::numeric_limits<double>::quiet_NaN();
  f = flowSampleFromTwist(m);
  EXPECT_EQ(f.climb_var, 0.0);
  EXPECT_DOUBLE_EQ(f.velocity_frd.x(), 0.4);
  m.twist.twist.linear.z = 0.05;
  m.twist.covariance[14] = 0.0;
  EXPECT_EQ(flowSampleFromTwist(m).climb_var, 0.0);
  // The library itself refuses a non-finite climb rate given with a variance.
  StateEstimator e;
  e.addImu(restImu(0.0));
  FlowSample bad;
  bad.t = 0.01;
  bad.climb_frd = kNan;
  bad.climb_var = 1e-4;
  EXPECT_EQ(e.addFlow(bad), InputStatus::kRejectedNonFinite);
  EXPECT_EQ(e.counters().climb, 0u);
}
