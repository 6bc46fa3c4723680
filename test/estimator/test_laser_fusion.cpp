// Laser odometry in the estimator, on synthetic flights (synthetic_flight.h) with laser samples
// made from the truth (velocity since the previous truth sample in the levelled body frame, FLU,
// 50 Hz, 0.01 m/s noise, 10 ms latency): heading held against the AHRS yaw drift, and the
// fallbacks: laser cut for 5 s, walls out of range (no laser for 20 s), a degenerate axis.
// The estimate must stay continuous, its covariance grow while the laser is missing, and not
// jump when the laser returns. (The laser/flow height is off here: the synthetic flow is not
// scaled by the estimated height as the flow nodelet's is.)
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>

#include "uav_indoor_nav/common/frames.h"
#include "uav_indoor_nav/estimator/synthetic_flight.h"

using namespace uav_indoor_nav;
using namespace uav_indoor_nav::estimator;

namespace {
constexpr double kDeg = M_PI / 180.0;

struct LaserPlan {
  double cut_start = -1.0, cut_length = 0.0;  // no laser samples over [start, start + length)
  double degenerate_start = -1.0, degenerate_length = 0.0;  // body-x garbage, reported as weak
  bool laser = true;
  double yaw_jump_at = -1.0;  // a wrong match turns the laser heading by 2 deg here
  // Laser positions (the laser odometry's pose in its own frame, 3 mm per scan, the chain's
  // covariance) instead of velocities; a wrong match shifting the chain by 0.3 m at chain_jump_at.
  bool positions = false;
  double chain_jump_at = -1.0;
  double chain_jump_m = 0.3;    // along the chain's x, spread over chain_jump_scans scans
  int chain_jump_scans = 1;
  double laser_jump_window_s = EstimatorConfig{}.laser_jump_window_s;
  double yaw_noise = 2e-4;  // laser heading random walk per scan [rad] (positions: 2e-5, ~0.1 deg a minute)
  // The flow scaled by the estimated height (as the flow nodelet's is), the baro drifting up by
  // baro_drift_mps, the laser/flow height on.
  bool flow_scaled = false;
  double baro_drift_mps = 0.0;
  bool flow_height = false;
  // A downward range at 10 Hz (1 cm); a table 0.7 m high under it over [table_start, +table_length).
  bool range = false;
  double table_start = -1.0, table_length = 0.0;
  double range_from = 0.0;  // no range before this (a sensor that comes up late) [s]
  double initial_height_error_m = 0.0;  // the estimator told a wrong initial height [m]
  // The chain's displacements stretched by this factor over [stretch_start, +stretch_length)
  // (scans sliding along a corridor: every match a little too far, each reported as good).
  double stretch_start = -1.0, stretch_length = 0.0, stretch_factor = 1.0;
  double stretch_cov_m2_per_s = 0.0;  // the chain's covariance growth the matches report in it
  bool stretch_alternate = false;     // long and short (2 - factor) by turns, a second each
  double scale_laser_sigma_fraction = EstimatorConfig{}.scale_laser_sigma_fraction;
  // Over [slide_start, +slide_length) the scans slide along a corridor: each match gives half
  // the motion along the body's x and says so (its own x variance 200 m^2, as the laser
  // odometry's capped one; the chain's covariance the keyframe's plus that match's, and from
  // the slide's end on the chain keeps it: the keyframe made in it).
  double slide_start = -1.0, slide_length = 0.0;
  bool slide_both = false;  // both axes (a hall whose walls are out of the matcher's reach)
  double scale_skip_with_range_s = 0.5;
  bool scale_steady_laser_offset = true;
  double flow_cov_factor = 1.0;  // the flow's reported covariance times this
  // The baro climbs baro_ramp_mps over [baro_ramp_start, +baro_ramp_length), then holds that offset.
  double baro_ramp_start = -1.0, baro_ramp_length = 0.0, baro_ramp_mps = 0.0;
  double scale_height_rel_sigma = EstimatorConfig{}.scale_height_rel_sigma;
  // The flow's climb rate (body z, 0.01 m/s noise) with a mount leaking climb_leak x the body's
  // forward speed into it; the in-flight calibration's time constant (0: off).
  bool climb = false;
  double climb_leak = 0.0;
  double climb_leak_tau_s = EstimatorConfig{}.climb_leak_tau_s;

  LaserPlan& stretch(double start, double length, double factor) {
    stretch_start = start, stretch_length = length, stretch_factor = factor;
    return *this;
  }
  LaserPlan& baroRamp(double start, double length, double mps) {
    baro_ramp_start = start, baro_ramp_length = length, baro_ramp_mps = mps;
    return *this;
  }
};

struct Trace {
  std::vector<double> t, err, pos_var, vel_var;       // horizontal error [m], trace of the xy covariance
  std::vector<double> height_err;                     // estimate - truth, up [m]
  std::vector<Eigen::Vector2d> pos;
  // Heading error averaged over the flight's last 5 s [deg]: one sample would carry the AHRS
  // yaw's white noise (0.2 deg) when the heading is not smoothed.
  double end_yaw_error_deg = 0.0;
  double end_yaw_sum_deg = 0.0;
  int end_yaw_samples = 0;
  std::uint64_t heading_rejections = 0;
  double max_step_m = 0.0;  // largest tick-to-tick position change minus truth's, +-1 s around the laser's return
  double table_height_error_m = 0.0;  // largest height error while the table is under the range
  EstimatorScore score;
  EstimatorCounters counters;
  Eigen::Vector2d climb_leak = Eigen::Vector2d::Zero();  // the estimator's at the end
};

Trace fly(const SyntheticPlan& plan, const LaserPlan& lp, std::uint32_t seed) {
  const std::vector<SyntheticEvent> ev = simulateFlight(plan);
  EstimatorConfig c;
  c.filter = FilterType::kBias;
  c.initial_height = plan.height + lp.initial_height_error_m;
  c.laser_flow_height = lp.flow_height;
  c.scale_skip_with_range_s = lp.scale_skip_with_range_s;
  c.scale_steady_laser_offset = lp.scale_steady_laser_offset;
  c.scale_height_rel_sigma = lp.scale_height_rel_sigma;
  c.scale_laser_sigma_fraction = lp.scale_laser_sigma_fraction;
  c.use_flow_climb = lp.climb;
  c.climb_leak_tau_s = lp.climb_leak_tau_s;
  c.laser_jump_window_s = lp.laser_jump_window_s;
  StateEstimator est(c);
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  // Laser samples from the truth, merged by arrival.
  struct L {
    double arrival;
    LaserSample s;
  };
  std::vector<L> laser;
  std::map<long, const SyntheticEvent*> truth;
  const SyntheticEvent* prev = nullptr;
  double yaw_enu = 0.0;
  Eigen::Vector2d chain = Eigen::Vector2d::Zero();  // the laser in its odometry frame
  Eigen::Matrix2d chain_cov = Eigen::Matrix2d::Zero();
  int jump_scans_done = 0;
  struct R {
    double arrival;
    RangeSample s;
  };
  std::vector<R> ranges;
  for (const SyntheticEvent& e : ev) {
    if (e.type != SyntheticEvent::kTruth) continue;
    truth[std::lround(e.stamp * 1000.0)] = &e;
    if (prev && lp.laser && !(e.stamp >= lp.cut_start && e.stamp < lp.cut_start + lp.cut_length)) {
      const double dt = e.stamp - prev->stamp;
      const Eigen::Matrix3d r = prev->truth_q_ned_frd.toRotationMatrix();
      const double yaw0 = std::atan2(r(1, 0), r(0, 0));
      const Eigen::Matrix3d r1 = e.truth_q_ned_frd.toRotationMatrix();
      const double yaw1 = std::atan2(r1(1, 0), r1(0, 0));
      const Eigen::Vector2d d = e.position_ned.head<2>() - prev->position_ned.head<2>();
      const double yaw_enu_prev = yaw_enu;
      // NED displacement into the previous levelled body frame (FRD), then FLU.
      const Eigen::Vector2d b(std::cos(yaw0) * d.x() + std::sin(yaw0) * d.y(),
                              -std::sin(yaw0) * d.x() + std::cos(yaw0) * d.y());
      LaserSample s;
      s.t = e.stamp;
      s.dt = dt;
      s.velocity_flu = Eigen::Vector2d(b.x(), -b.y()) / dt + 0.01 * Eigen::Vector2d(g(rng), g(rng));
      s.covariance = Eigen::Matrix2d::Identity() * 1e-4;
      yaw_enu = frames::wrapAngle(yaw_enu - frames::wrapAngle(yaw1 - yaw0) + lp.yaw_noise * g(rng));
      if (lp.yaw_jump_at >= 0.0 && prev->stamp < lp.yaw_jump_at && e.stamp >= lp.yaw_jump_at)
        yaw_enu = frames::wrapAngle(yaw_enu + 2.0 * kDeg);
      s.yaw_enu = yaw_enu;
      if (lp.positions) {
        // The displacement (FLU of the previous scan) into the chain's frame (turned by the
        // chain's heading error); each scan's match 3 mm off the chain (matched to a keyframe).
        const Eigen::Vector2d d_flu(b.x(), -b.y());
        const bool stretched = e.stamp >= lp.stretch_start && e.stamp < lp.stretch_start + lp.stretch_length;
        const bool slid = e.stamp >= lp.slide_start && e.stamp < lp.slide_start + lp.slide_length;
        chain += Eigen::Rotation2Dd(yaw_enu_prev) *
                 Eigen::Vector2d(d_flu.x() * (slid ? 0.5 : 1.0), d_flu.y() * (slid && lp.slide_both ? 0.5 : 1.0)) *
                 (stretched ? (lp.stretch_alternate && static_cast<int>(e.stamp - lp.stretch_start) % 2 == 1
                                   ? 2.0 - lp.stretch_factor
                                   : lp.stretch_factor)
                            : 1.0);
        chain_cov += Eigen::Matrix2d::Identity() * 1e-7;  // a keyframe chain: ~1 cm after a minute
        if (stretched) chain_cov += Eigen::Matrix2d::Identity() * lp.stretch_cov_m2_per_s * dt;
        if (lp.chain_jump_at >= 0.0 && e.stamp >= lp.chain_jump_at && jump_scans_done < lp.chain_jump_scans) {
          chain += Eigen::Vector2d(lp.chain_jump_m / lp.chain_jump_scans, 0.0);
          ++jump_scans_done;
        }
        s.position = chain + 0.003 * Eigen::Vector2d(g(rng), g(rng));
        s.position_covariance = chain_cov;
        s.has_position = true;
        const bool slid_before = prev->stamp >= lp.slide_start && prev->stamp < lp.slide_start + lp.slide_length;
        const double yy = lp.slide_both ? 200.0 : 0.0;
        if (slid_before && !slid) {  // the next keyframe, made in the slide, keeps its covariance
          const Eigen::Matrix2d ry = Eigen::Rotation2Dd(yaw_enu_prev).toRotationMatrix();
          chain_cov += ry * Eigen::Vector2d(200.0, yy).asDiagonal() * ry.transpose();
          s.position_covariance = chain_cov;
        }
        if (slid) {
          const Eigen::Matrix2d ry = Eigen::Rotation2Dd(yaw_enu).toRotationMatrix();
          s.position_covariance += ry * Eigen::Vector2d(200.0, yy).asDiagonal() * ry.transpose();
          s.covariance(0, 0) = 2.0 * 200.0 / (dt * dt);  // the increment: two such matches
          if (lp.slide_both) s.covariance(1, 1) = 2.0 * 200.0 / (dt * dt);
        }
      }
      if (e.stamp >= lp.degenerate_start && e.stamp < lp.degenerate_start + lp.degenerate_length) {
        s.velocity_flu.x() += 1.0 * g(rng);   // along the corridor: nothing known ...
        s.covariance(0, 0) = 1e4;             // ... and said so
      }
      laser.push_back({e.stamp + 0.01, s});
    }
    if (lp.range && e.stamp >= lp.range_from && std::lround(e.stamp * 1000.0) % 50 == 0) {
      RangeSample r;
      r.t = e.stamp;
      const double c22 = e.truth_q_ned_frd.toRotationMatrix()(2, 2);
      r.range_m = -e.position_ned.z() / c22 + 0.01 * g(rng);
      if (e.stamp >= lp.table_start && e.stamp < lp.table_start + lp.table_length) r.range_m -= 0.7 / c22;
      r.min_range_m = 0.05;
      r.max_range_m = 4.0;
      ranges.push_back({e.stamp + 0.005, r});
    }
    prev = &e;
  }
  Trace tr;
  std::size_t li = 0;
  bool have_last = false;
  Eigen::Vector2d last_est = Eigen::Vector2d::Zero(), last_true = Eigen::Vector2d::Zero();
  std::size_t ri = 0;
  double truth_height = plan.height;
  const SyntheticEvent* last_truth = nullptr;
  auto feedLaser = [&](double until) {
    while (li < laser.size() && laser[li].arrival <= until) est.addLaser(laser[li++].s);
    while (ri < ranges.size() && ranges[ri].arrival <= until) est.addRange(ranges[ri++].s);
  };
  for (const SyntheticEvent& e : ev) {
    feedLaser(e.arrival);
    switch (e.type) {
      case SyntheticEvent::kImu: {
        ImuSample s;
        s.t = e.stamp;
        s.q_ned_frd = e.q_ned_frd;
        s.specific_force_frd = e.specific_force_frd;
        s.angular_velocity_frd = e.angular_velocity_frd;
        if (!est.addImu(s).tick) break;
        const EstimatorOutput& o = est.output();
        auto it = truth.find(std::lround(o.t * 1000.0));
        if (it == truth.end()) break;
        const SyntheticEvent& t = *it->second;
        tr.score.add(o.t, o.position_ned, o.velocity_ned, t.position_ned, t.velocity_ned);
        const Eigen::Vector2d pe = o.position_ned.head<2>(), pt = t.position_ned.head<2>();
        tr.t.push_back(o.t);
        tr.err.push_back((pe - pt).norm());
        tr.height_err.push_back(t.position_ned.z() - o.position_ned.z());
        tr.pos.push_back(pe);
        tr.pos_var.push_back(o.position_covariance(0, 0) + o.position_covariance(1, 1));
        tr.vel_var.push_back(o.velocity_covariance(0, 0) + o.velocity_covariance(1, 1));
        // Steps around the laser's return (the flow-only part is the flow's business).
        const double t_back = lp.cut_start + lp.cut_length, t_deg = lp.degenerate_start + lp.degenerate_length;
        const bool watch = (lp.cut_start >= 0.0 && std::abs(o.t - t_back) < 1.0) ||
                           (lp.degenerate_start >= 0.0 && std::abs(o.t - t_deg) < 1.0) ||
                           (lp.degenerate_start >= 0.0 && std::abs(o.t - lp.degenerate_start) < 1.0);
        if (have_last && watch) tr.max_step_m = std::max(tr.max_step_m, ((pe - last_est) - (pt - last_true)).norm());
        last_est = pe;
        last_true = pt;
        have_last = true;
        const Eigen::Matrix3d re = o.q_ned_frd.toRotationMatrix(), rt = t.truth_q_ned_frd.toRotationMatrix();
        if (o.t >= lp.table_start && o.t < lp.table_start + lp.table_length)
          tr.table_height_error_m = std::max(tr.table_height_error_m, std::abs(o.position_ned.z() - t.position_ned.z()));
        if (o.t > plan.duration - 5.0) {
          tr.end_yaw_sum_deg += frames::wrapAngle(frames::matrixYaw(re) - frames::matrixYaw(rt)) / kDeg;
          tr.end_yaw_error_deg = tr.end_yaw_sum_deg / ++tr.end_yaw_samples;
        }
        break;
      }
      case SyntheticEvent::kBaro:
        // 12 Pa per metre: a drift of baro_drift_mps upwards.
        est.addBaro(e.stamp, e.pressure - 12.0 * lp.baro_drift_mps * e.stamp -
                                 12.0 * lp.baro_ramp_mps *
                                     std::clamp(e.stamp - lp.baro_ramp_start, 0.0, lp.baro_ramp_length));
        break;
      case SyntheticEvent::kFlow: {
        FlowSample f;
        f.t = e.stamp;
        f.velocity_frd = e.flow_frd;
        if (lp.flow_scaled && est.initialized()) f.velocity_frd *= -est.output().position_ned.z() / truth_height;
        f.covariance = e.flow_covariance * lp.flow_cov_factor;
        if (lp.climb && last_truth) {
          const Eigen::Vector3d vb = last_truth->truth_q_ned_frd.conjugate() * last_truth->velocity_ned;
          f.climb_frd = vb.z() + lp.climb_leak * vb.x() + 0.01 * g(rng);
          f.climb_var = 1e-4;
        }
        est.addFlow(f);
        break;
      }
      case SyntheticEvent::kTruth:
        truth_height = -e.position_ned.z();
        last_truth = &e;
        break;
    }
  }
  tr.heading_rejections = est.counters().heading_rejections;
  tr.counters = est.counters();
  tr.climb_leak = est.output().climb_leak;
  return tr;
}

double at(const Trace& tr, const std::vector<double>& v, double t) {
  for (std::size_t i = 0; i < tr.t.size(); ++i)
    if (tr.t[i] >= t) return v[i];
  return v.back();
}

// The largest |v| after t.
double worstAfter(const Trace& tr, const std::vector<double>& v, double t) {
  double worst = 0.0;
  for (std::size_t i = 0; i < tr.t.size(); ++i)
    if (tr.t[i] > t) worst = std::max(worst, std::abs(v[i]));
  return worst;
}

SyntheticPlan loopPlan(double duration, std::uint32_t seed) {
  SyntheticPlan p;
  p.duration = duration;
  p.seed = seed;
  return p;
}

// Laser positions: the chain, its heading walking 0.1 deg a minute.
LaserPlan chainPositions() {
  LaserPlan lp;
  lp.positions = true;
  lp.yaw_noise = 2e-5;
  return lp;
}

// The chain, the flow scaled by the estimated height, the laser/flow height on.
LaserPlan laserFlowHeight() {
  LaserPlan lp = chainPositions();
  lp.flow_scaled = true;
  lp.flow_height = true;
  return lp;
}

// The same plan flown with one knob of LaserPlan at `off` and as given: the worst height error
// of each from `from_s` on.
struct KnobComparison {
  Trace off, on;
  double worst_off = 0.0, worst_on = 0.0;
};
KnobComparison compareKnob(const SyntheticPlan& p, LaserPlan lp, double LaserPlan::*knob, double off, double from_s) {
  KnobComparison c;
  c.on = fly(p, lp, 6);
  lp.*knob = off;
  c.off = fly(p, lp, 6);
  c.worst_off = worstAfter(c.off, c.off.height_err, from_s);
  c.worst_on = worstAfter(c.on, c.on.height_err, from_s);
  return c;
}

// ToF range, no laser, the flow scaled by the estimated height, the baro drifting up 4 mm/s; a
// table 0.7 m high under the beam from 20 s for `length` s.
LaserPlan rangeOverTable(double length) {
  LaserPlan lp;
  lp.laser = false;
  lp.flow_scaled = true;
  lp.baro_drift_mps = 0.004;
  lp.range = true;
  lp.table_start = 20.0;
  lp.table_length = length;
  return lp;
}
}  // namespace

TEST(LaserFusion, HeadingHeldAgainstAhrsDriftAndDriftLower) {
  const SyntheticPlan p = loopPlan(120.0, 41);  // 2 min: the AHRS yaw drifts 1 deg
  LaserPlan none;
  none.laser = false;
  const Trace without = fly(p, none, 1);
  const Trace with = fly(p, LaserPlan{}, 1);
  EXPECT_GT(std::abs(without.end_yaw_error_deg), 0.7);
  EXPECT_LT(std::abs(with.end_yaw_error_deg), 0.25);
  EXPECT_LT(with.score.driftPercent(), 0.5 * without.score.driftPercent());
  EXPECT_LT(with.score.velocityRmse(), without.score.velocityRmse());
}

TEST(LaserFusion, WrongMatchTurningTheLaserHeadingIsRejected) {
  const SyntheticPlan p = loopPlan(60.0, 45);
  LaserPlan lp;
  lp.yaw_jump_at = 30.0;
  const Trace tr = fly(p, lp, 5);
  EXPECT_GE(tr.heading_rejections, 1u);
  EXPECT_LT(std::abs(tr.end_yaw_error_deg), 0.25);
}

TEST(LaserFusion, LaserCutFiveSeconds) {
  const SyntheticPlan p = loopPlan(50.0, 42);
  LaserPlan lp;
  lp.cut_start = 25.0;
  lp.cut_length = 5.0;
  const Trace tr = fly(p, lp, 2);
  // Covariance grows honestly over the cut (velocity: flow only; position: not below where it was).
  const double v_before = at(tr, tr.vel_var, 24.9), v_end = at(tr, tr.vel_var, 29.9);
  EXPECT_GT(v_end, v_before * 1.5) << v_before << " -> " << v_end;
  EXPECT_GT(at(tr, tr.pos_var, 29.9), 0.8 * at(tr, tr.pos_var, 24.9));
  EXPECT_LT(at(tr, tr.vel_var, 31.0), 0.8 * v_end);  // and shrinks when the laser is back
  // Continuous: no tick moves more than 1 cm beyond the truth's own motion, also when it returns.
  EXPECT_LT(tr.max_step_m, 0.01);
  // The flow carries the estimate through the cut.
  EXPECT_LT(at(tr, tr.err, 30.0), 0.15);
  EXPECT_LT(tr.score.driftPercent(), 1.0);
}

TEST(LaserFusion, WallsOutOfRangeTwentySeconds) {
  // No scan gives a match for 20 s (a hall larger than the laser's range).
  const SyntheticPlan p = loopPlan(60.0, 43);
  LaserPlan lp;
  lp.cut_start = 20.0;
  lp.cut_length = 20.0;
  const Trace tr = fly(p, lp, 3);
  const double v_before = at(tr, tr.vel_var, 19.9), v_end = at(tr, tr.vel_var, 39.9);
  EXPECT_GT(v_end, 1.5 * v_before);
  EXPECT_LT(tr.max_step_m, 0.01);
  EXPECT_LT(tr.score.driftPercent(), 1.5);
}

TEST(LaserFusion, DegenerateAxisCarriedByFlow) {
  // 20 s in a featureless corridor: the laser's body-x velocity is noise, its variance huge.
  const SyntheticPlan p = loopPlan(60.0, 44);
  LaserPlan lp;
  lp.degenerate_start = 20.0;
  lp.degenerate_length = 20.0;
  const Trace tr = fly(p, lp, 4);
  LaserPlan good;
  const Trace ref = fly(p, good, 4);
  EXPECT_LT(tr.max_step_m, 0.01);
  // The weak axis did not spoil the estimate: about as good as with a well-constrained laser
  // plus what the flow alone drifts over 20 s.
  EXPECT_LT(tr.score.driftPercent(), ref.score.driftPercent() + 0.5);
  EXPECT_GT(at(tr, tr.vel_var, 39.9), at(ref, ref.vel_var, 39.9));
}

TEST(LaserFusion, PaperFilterIgnoresLaserAndBadInputNamed) {
  EstimatorConfig c;
  c.filter = FilterType::kPaper;
  StateEstimator est(c);
  LaserSample s;
  s.t = 1.0;
  EXPECT_EQ(est.addLaser(s), InputStatus::kAccepted);
  s.t = 1.025;
  s.yaw_enu = 0.5;
  EXPECT_EQ(est.addLaser(s), InputStatus::kAccepted);
  EXPECT_EQ(est.counters().laser, 2u);
  EXPECT_EQ(est.output().heading_offset, 0.0);  // counted, never fused
  LaserSample bad = s;
  bad.t = 2.0;
  bad.velocity_flu.x() = std::nan("");
  EXPECT_EQ(est.addLaser(bad), InputStatus::kRejectedNonFinite);
}

TEST(LaserFusion, PositionAndHeightHeldAgainstFlowScaleAndBaroDrift) {
  // The baro drifts up 0.3 m over the minute; the flow, scaled by the estimated height, takes
  // that as a velocity scale error. Laser positions and the laser/flow height take both out.
  const SyntheticPlan p = loopPlan(60.0, 46);
  LaserPlan bad;
  bad.laser = false;
  bad.flow_scaled = true;
  bad.baro_drift_mps = 0.005;
  LaserPlan good = laserFlowHeight();
  good.baro_drift_mps = bad.baro_drift_mps;
  const Trace without = fly(p, bad, 6);
  const Trace with = fly(p, good, 6);
  EXPECT_GT(without.score.heightRmse(), 0.1);
  EXPECT_LT(with.score.heightRmse(), 0.05);
  EXPECT_LT(with.score.driftPercent(), 0.3);
  EXPECT_LT(with.score.driftPercent(), 0.3 * without.score.driftPercent());
  EXPECT_LT(with.score.velocityRmse(), 0.03);
  EXPECT_GT(with.counters.scale_heights, 20u);
  EXPECT_EQ(with.counters.laser_anchors, 1u);
}

TEST(LaserFusion, ChainJumpOfAWrongMatchIsNotFollowed) {
  // A wrong match shifts the laser's chain by 0.3 m: the estimate starts again from itself
  // (a new anchor) instead of jumping with it.
  const SyntheticPlan p = loopPlan(50.0, 47);
  LaserPlan lp = chainPositions();
  lp.chain_jump_at = 25.0;
  lp.cut_start = 25.0;  // watch the steps around the jump (no cut: length 0)
  const Trace tr = fly(p, lp, 7);
  EXPECT_EQ(tr.counters.laser_anchors, 2u);
  EXPECT_GE(tr.counters.laser_gate_rejections, 10u);
  EXPECT_LT(tr.max_step_m, 0.01);
  EXPECT_LT(tr.score.driftPercent(), 0.5);
}

TEST(LaserFusion, ChainSlideOfAFewCentimetresIsNotForced) {
  // A match sliding 7 cm along a corridor over three scans (uni_corridor left seed 7, entering
  // its 1.6 m section: 6-8 cm steps the matches call 2-5 mm): within laser_force_max_m, so the
  // gated streak that follows was forced into the state on its second position. Now a streak
  // that began with a jump starts the chain again from the estimate.
  const SyntheticPlan p = loopPlan(50.0, 47);
  LaserPlan lp = chainPositions();
  lp.chain_jump_at = 25.0;
  lp.chain_jump_m = 0.07;
  lp.chain_jump_scans = 3;
  const Trace with = fly(p, lp, 7);
  lp.laser_jump_window_s = 0.0;  // the previous rule: a jump from the previous position only
  const Trace without = fly(p, lp, 7);
  std::printf("7 cm slide over 3 scans: error 5 s after it %.4f m (previous rule %.4f m); forced %lu (%lu), "
              "re-anchors after a jump %lu\n",
              at(with, with.err, 30.0), at(without, without.err, 30.0), (unsigned long)with.counters.laser_position_forced,
              (unsigned long)without.counters.laser_position_forced, (unsigned long)with.counters.laser_jump_reanchors);
  EXPECT_GT(at(without, without.err, 30.0), 0.04);
  EXPECT_LT(at(with, with.err, 30.0), 0.02);
  EXPECT_GE(with.counters.laser_jump_reanchors, 1u);
  EXPECT_EQ(with.counters.laser_anchors, 2u);
  EXPECT_EQ(without.counters.laser_jump_reanchors, 0u);
}

TEST(LaserFusion, LaserPositionsCutFiveSecondsReanchorWithoutJump) {
  const SyntheticPlan p = loopPlan(50.0, 42);
  LaserPlan lp = chainPositions();
  lp.cut_start = 25.0;
  lp.cut_length = 5.0;
  const Trace tr = fly(p, lp, 2);
  EXPECT_EQ(tr.counters.laser_anchors, 2u);  // the start, and the return
  EXPECT_GT(at(tr, tr.pos_var, 29.9), 2.0 * at(tr, tr.pos_var, 24.9));  // grows over the cut
  EXPECT_LT(tr.max_step_m, 0.01);
  EXPECT_LT(tr.score.driftPercent(), 0.6);
}

TEST(LaserFusion, RangeHeightWithATableUnderTheBeam) {
  // ToF range, no laser: the baro's drift goes into its offset; a table under the beam for 3 s
  // is gated (never forced), the height stays.
  const Trace tr = fly(loopPlan(40.0, 48), rangeOverTable(3.0), 8);
  EXPECT_LT(tr.score.heightRmse(), 0.02);
  EXPECT_GT(tr.counters.range_gate_rejections, 25u);  // 30 ranges on the table (10 Hz)
  EXPECT_LT(tr.table_height_error_m, 0.05);
  EXPECT_GT(tr.counters.range, 350u);
}

TEST(LaserFusion, RangeTakesBackAHeightTheStateLost) {
  // The estimator starts 0.5 m too high and the baro holds it there (it only sees changes); the
  // range comes up at 10 s. Its first heights are gated, but the range runs on without a step
  // from its first, so the state is what is wrong: forced, the height comes back.
  const SyntheticPlan p = loopPlan(30.0, 49);
  LaserPlan lp;
  lp.laser = false;
  lp.range = true;
  lp.range_from = 10.0;
  lp.initial_height_error_m = 0.5;
  const Trace tr = fly(p, lp, 9);
  EXPECT_GT(std::abs(at(tr, tr.height_err, 9.9)), 0.3);  // wrong until the range comes
  EXPECT_LT(std::abs(at(tr, tr.height_err, 12.0)), 0.05);
  EXPECT_LT(std::abs(at(tr, tr.height_err, 29.0)), 0.05);
  EXPECT_GE(tr.counters.range_forced, 1u);
  EXPECT_GE(tr.counters.range_gate_rejections, 5u);
}

TEST(LaserFusion, RangeTableStaysGatedWhileTheStateHolds) {
  // A table under the beam for 8 s, the baro drifting: the range stepped when the table came, so
  // its gated heights are never forced, however well they agree with each other.
  const Trace tr = fly(loopPlan(40.0, 48), rangeOverTable(8.0), 8);
  EXPECT_EQ(tr.counters.range_forced, 0u);
  EXPECT_GT(tr.counters.range_gate_rejections, 70u);  // 80 ranges on the table (10 Hz)
  EXPECT_LT(tr.table_height_error_m, 0.06);
}

TEST(LaserFusion, StretchedChainIsNotForcedIntoTheHeight) {
  // For 3 s every match lands 30 % too far (the scans slide along a corridor, each match
  // reported as good): the laser/flow ratio says the height is 30 % more than the baro holds.
  // Those heights are gated and agree with each other, but not for scale_force_after windows:
  // the height stays within 0.15 m (a window partly stretched passes the gate; forced after two,
  // as before: 0.44 m off).
  const SyntheticPlan p = loopPlan(40.0, 46);
  LaserPlan lp = laserFlowHeight();
  lp.stretch(20.0, 3.0, 1.3);
  const Trace tr = fly(p, lp, 6);
  EXPECT_LT(worstAfter(tr, tr.height_err, 15.0), 0.15);
  EXPECT_GE(tr.counters.scale_gate_rejections, 2u);
  EXPECT_GT(tr.counters.scale_heights, 10u);  // the other windows still give heights
}

TEST(LaserFusion, WindowsWeighedByTheChainsRelativeError) {
  // For 2 s the chain's displacements are 10 % long (each match reported as good: sigma 0.3 % of
  // the window), then the baro climbs 0.1 m/s for 6 s. Weighed by the matches alone, the long
  // windows pull the height up and the next ones, right, are gated while the baro carries the
  // state on (the twin's corridor_loop seed 9: 0.6 m off, a height-jump landing). With the
  // chain's relative error (1.5 %, as measured on the twin) the long windows weigh less.
  const SyntheticPlan p = loopPlan(40.0, 46);
  LaserPlan lp = laserFlowHeight();
  lp.stretch(13.0, 2.0, 1.1).baroRamp(15.0, 6.0, 0.1);
  const KnobComparison c = compareKnob(p, lp, &LaserPlan::scale_height_rel_sigma, 0.0, 12.0);
  const Trace& relative = c.on;
  const double w0 = c.worst_off, w1 = c.worst_on;
  std::printf("worst height error from 12 s: matches' sigma only %.3f m, with the relative error %.3f m\n", w0, w1);
  EXPECT_GT(w0, 0.3);
  EXPECT_LT(w1, 0.7 * w0);
  EXPECT_LT(std::abs(at(relative, relative.height_err, 30.0)), 0.06);
  EXPECT_GT(relative.counters.scale_heights, 25u);
}

TEST(LaserFusion, WindowsWeighedByTheLasersOwnSigmaWhereItGrows) {
  // For 6 s the scans slide along a corridor: the displacements 14 % long and short by turns, a
  // second each, the matches saying their chain grows (0.05 m^2/s: 40-50 % of a 1 s window, below
  // scale_max_rel_sigma), and the baro climbs 0.05 m/s for 5 s from 17 s. At the window's 2 %
  // each such window is accepted and pulls the height; the right ones after it are gated while
  // the baro carries the state (corridor_loop left seed 8 on the twin: 0.38 m low, height RMSE
  // 0.057 m; its bag replayed with 5 % of the laser's sigma: 0.025 m). Weighed by it they pull
  // less and the gate is wider. (Seeds 1-6 of this plan: 0.20-0.36 m -> 0.21-0.23 m.)
  const SyntheticPlan p = loopPlan(40.0, 46);
  LaserPlan lp = laserFlowHeight();
  lp.stretch(13.0, 6.0, 1.14).baroRamp(17.0, 5.0, 0.05);
  lp.stretch_alternate = true;
  lp.stretch_cov_m2_per_s = 0.05;
  const KnobComparison c = compareKnob(p, lp, &LaserPlan::scale_laser_sigma_fraction, 0.0, 12.0);
  const Trace& weighed = c.on;
  const double w0 = c.worst_off, w1 = c.worst_on;
  std::printf("worst height error from 12 s: the laser's sigma not weighed %.3f m, 5 %% of it weighed %.3f m\n", w0, w1);
  EXPECT_GT(w0, 0.3);
  EXPECT_LT(w1, 0.75 * w0);
  EXPECT_EQ(weighed.counters.scale_skipped_weak, 0u);  // weighed, not skipped
  EXPECT_LT(std::abs(at(weighed, weighed.height_err, 30.0)), 0.06);
}

TEST(LaserFusion, ClimbRateMountLeakCalibratedWhileTheLaserGivesHeights) {
  // A camera mount 1.7 deg off: the climb rate reads 0.03 x the forward speed (15 mm/s at
  // 0.5 m/s). The laser/flow heights hold the height for 30 s, then the laser is cut for 20 s
  // (a corridor the scans slide along) and the baro steps 0.25 m at 32 s (a door): the climb
  // rate holds the height through it, with its leak integrated into the height unless it was
  // calibrated (office left seed 2 on the twin: the estimate 0.39 m off after 18 s of corridor;
  // replayed with the calibration 0.089 -> 0.026 m height RMSE).
  const SyntheticPlan p = loopPlan(60.0, 46);
  LaserPlan lp = laserFlowHeight();
  lp.climb = true;
  lp.climb_leak = 0.03;
  lp.cut_start = 30.0;
  lp.cut_length = 20.0;
  lp.baroRamp(32.0, 1.0, 0.25);
  const KnobComparison c = compareKnob(p, lp, &LaserPlan::climb_leak_tau_s, 0.0, 30.0);
  const Trace &raw = c.off, &calibrated = c.on;
  const double w_raw = c.worst_off, w_cal = c.worst_on;
  std::printf("worst height error from 30 s: leak not calibrated %.3f m, calibrated %.3f m (leak %.4f, %.4f)\n", w_raw,
              w_cal, calibrated.climb_leak.x(), calibrated.climb_leak.y());
  EXPECT_NEAR(calibrated.climb_leak.x(), 0.03, 0.006);
  // Sideways the loop moves only in its corners: that axis is weakly seen (0.012 here).
  EXPECT_LT(std::abs(calibrated.climb_leak.y()), 0.015);
  EXPECT_EQ(raw.climb_leak.norm(), 0.0);
  EXPECT_LT(w_cal, 0.6 * w_raw);
  EXPECT_GT(calibrated.counters.climb, 300u);
}

TEST(LaserFusion, CorridorTheScansSlideAlongGivesNoHeight) {
  // For 6 s the matches see half the motion along the corridor and report that axis as weak
  // (the laser positions carry nothing along it, laser_weak_sigma_m).
  // Their windows' laser/flow ratio (0.5) is as uncertain as the match: skipped, not a height.
  // Their covariance was left out (only the chain's growth between two scans of one keyframe,
  // nothing): four such windows in a row were forced (twin, corridor_loop seed 1: the height
  // 0.8 m low at 5 s, a failsafe landing).
  const SyntheticPlan p = loopPlan(40.0, 46);
  LaserPlan lp = laserFlowHeight();
  lp.slide_start = 10.0;
  lp.slide_length = 6.0;
  const Trace tr = fly(p, lp, 6);
  EXPECT_LT(worstAfter(tr, tr.height_err, 8.0), 0.1);
  EXPECT_GE(tr.counters.scale_skipped_weak, 4u);
  EXPECT_GT(tr.counters.scale_heights, 10u);  // the other windows still give heights
  const double t_end = lp.slide_start + lp.slide_length;
  std::printf("horizontal error at the slide's start %.3f m, end %.3f m, 5 s later %.3f m; weak re-anchors %lu\n",
              at(tr, tr.err, lp.slide_start), at(tr, tr.err, t_end), at(tr, tr.err, t_end + 5.0),
              (unsigned long)tr.counters.laser_weak_reanchors);
  // The first good match after it re-anchors (the chain keeps the slide's covariance): the
  // positions measure the motion again.
  EXPECT_GE(tr.counters.laser_weak_reanchors, 1u);
  EXPECT_LT(at(tr, tr.err, t_end + 5.0), 0.05);
}

TEST(LaserFusion, SteadyLaserOffsetKeepsItsScaleWindows) {
  // Told a height 0.5 m low, the flow (confident, scaled by that height) pulls the state off the
  // laser by a steady offset, and a few laser positions are gated. That offset is the scale
  // error the laser/flow height corrects: its windows give heights. Skipping every window with
  // a gated position (the old rule) dropped them, so a height the state lost was not taken
  // back (twin, hall seed 9: 0.67 m height RMSE on the replayed bag, 0.21 m with this rule).
  SyntheticPlan p = loopPlan(60.0, 46);
  p.speed = 1.0;
  LaserPlan lp = laserFlowHeight();
  lp.initial_height_error_m = -0.5;
  lp.flow_cov_factor = 0.05;
  lp.scale_steady_laser_offset = false;
  const Trace old_rule = fly(p, lp, 6);
  lp.scale_steady_laser_offset = true;
  const Trace steady = fly(p, lp, 6);
  EXPECT_GE(old_rule.counters.scale_skipped_laser_gated, 1u);
  EXPECT_EQ(steady.counters.scale_skipped_laser_gated, 0u);
  EXPECT_GT(steady.counters.scale_heights, old_rule.counters.scale_heights);
  EXPECT_LT(steady.score.heightRmse(), 0.2);
}

TEST(LaserFusion, ChainJumpStillSkipsItsScaleWindow) {
  // A wrong match shifting the chain by 0.3 m: its window gives no height.
  const SyntheticPlan p = loopPlan(50.0, 47);
  LaserPlan lp = laserFlowHeight();
  lp.chain_jump_at = 25.0;
  const Trace tr = fly(p, lp, 7);
  EXPECT_GE(tr.counters.scale_skipped_laser_gated, 1u);
  EXPECT_LT(tr.score.heightRmse(), 0.05);
}

TEST(LaserFusion, RangeSkipsTheLaserFlowHeight) {
  // With a range accepted, the laser/flow ratio makes no height (the range measures it).
  const SyntheticPlan p = loopPlan(30.0, 46);
  LaserPlan lp = laserFlowHeight();
  lp.range = true;
  const Trace with = fly(p, lp, 6);
  EXPECT_EQ(with.counters.scale_heights, 0u);
  EXPECT_GT(with.counters.scale_skipped_range, 10u);
  lp.scale_skip_with_range_s = 0.0;
  const Trace both = fly(p, lp, 6);
  EXPECT_GT(both.counters.scale_heights, 10u);
  EXPECT_EQ(both.counters.scale_skipped_range, 0u);
}

TEST(LaserFusion, RangeBadInputNamedAndOutOfLimitsCounted) {
  EstimatorConfig c;
  StateEstimator est(c);
  RangeSample r;
  r.t = 1.0;
  r.range_m = std::nan("");
  EXPECT_EQ(est.addRange(r), InputStatus::kRejectedNonFinite);
  ImuSample s;
  s.t = 0.0;
  s.specific_force_frd = Eigen::Vector3d(0.0, 0.0, -9.80665);
  est.addImu(s);
  r.range_m = 5.0;  // beyond max: no return
  r.min_range_m = 0.05;
  r.max_range_m = 4.0;
  r.t = 0.001;
  EXPECT_EQ(est.addRange(r), InputStatus::kAccepted);
  EXPECT_EQ(est.counters().range_out_of_limits, 1u);
}

