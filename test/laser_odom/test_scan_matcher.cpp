// Point-to-line ICP and keyframe odometry on synthetic scans: rooms, a corridor (degenerate
// axis), de-skew, walls out of range, bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

#include <Eigen/Geometry>

#include "uav_indoor_nav/laser_odom/scan_matcher.h"
#include "uav_indoor_nav/laser_odom/synthetic_scans.h"

using namespace uav_indoor_nav::laser_odom;

namespace {
constexpr double kDeg = 3.14159265358979323846 / 180.0;

MatchResult matchPair(const std::vector<Segment>& world, const Pose2& a, const Pose2& b, std::mt19937& rng,
                      const MatcherConfig& cfg = {}, const Pose2& guess = {}) {
  const SyntheticLaser laser;
  const PreparedScan ref(simulateScan(world, a, laser, &rng), cfg);
  const PreparedScan cur(simulateScan(world, b, laser, &rng), cfg);
  return matchScans(ref, cur, guess, cfg);
}
// Range from o along the unit direction d to the walls of the box [x0, x1] x [y0, y1] (vertical
// walls: a tilted beam reaches them further along).
double boxRange(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double x0, double x1, double y0, double y1) {
  double r = std::numeric_limits<double>::infinity();
  if (d.x() > 1e-9) r = std::min(r, (x1 - o.x()) / d.x());
  if (d.x() < -1e-9) r = std::min(r, (x0 - o.x()) / d.x());
  if (d.y() > 1e-9) r = std::min(r, (y1 - o.y()) / d.y());
  if (d.y() < -1e-9) r = std::min(r, (y0 - o.y()) / d.y());
  return r;
}
}  // namespace

TEST(Pose2, ComposeInverse) {
  const Pose2 a{1.0, 2.0, 0.5}, b{-0.3, 0.7, -1.2};
  const Pose2 c = a * b;
  const Pose2 back = a.inverse() * c;
  EXPECT_NEAR(back.x, b.x, 1e-12);
  EXPECT_NEAR(back.y, b.y, 1e-12);
  EXPECT_NEAR(back.yaw, b.yaw, 1e-12);
  EXPECT_NEAR(wrapAngle(3.5), 3.5 - 2 * 3.14159265358979323846, 1e-12);
}

TEST(ScanMatcher, RoomRecoversRelativePose) {
  std::mt19937 rng(1);
  const Pose2 a{0.5, 0.3, 0.2};
  const Pose2 delta{0.25, -0.12, 6.0 * kDeg};
  const Pose2 b = a * delta;
  const MatchResult m = matchPair(furnishedRoom(), a, b, rng);
  ASSERT_EQ(m.status, MatchStatus::kOk) << toString(m.status);
  EXPECT_NEAR(m.pose.x, delta.x, 0.005);
  EXPECT_NEAR(m.pose.y, delta.y, 0.005);
  EXPECT_NEAR(m.pose.yaw, delta.yaw, 0.1 * kDeg);
  EXPECT_GT(m.matched, 600);
  EXPECT_LT(m.residual_m, 0.02);
  // A well-constrained room: millimetre-level standard deviations, positive definite.
  EXPECT_LT(m.weakest_sigma_m, 0.005);
  EXPECT_GT(m.covariance.determinant(), 0.0);
}

TEST(ScanMatcher, CovarianceMatchesErrorSpread) {
  // Over 30 noisy pairs, the reported sigma must not be far below the actual error spread.
  std::mt19937 rng(7);
  const Pose2 a{1.0, 0.0, 0.0};
  const Pose2 delta{0.1, 0.05, 2.0 * kDeg};
  double se_x = 0.0, var_x = 0.0;
  const int n = 30;
  for (int i = 0; i < n; ++i) {
    const MatchResult m = matchPair(furnishedRoom(), a, a * delta, rng);
    ASSERT_TRUE(m.usable());
    se_x += std::pow(m.pose.x - delta.x, 2);
    var_x += m.covariance(0, 0);
  }
  const double rms = std::sqrt(se_x / n), sigma = std::sqrt(var_x / n);
  EXPECT_GT(sigma, 0.3 * rms) << "rms " << rms << " sigma " << sigma;
  EXPECT_LT(rms, 0.003);
}

TEST(ScanMatcher, CorridorReportsWeakAxis) {
  std::mt19937 rng(3);
  const auto world = corridor(-40.0, 40.0, 2.4);
  const Pose2 a{0.0, 0.1, 0.0};
  const Pose2 delta{0.3, 0.05, 1.5 * kDeg};
  const MatchResult m = matchPair(world, a, a * delta, rng);
  ASSERT_TRUE(m.usable()) << toString(m.status);
  EXPECT_EQ(m.status, MatchStatus::kDegenerate);
  // Across the corridor and in yaw the match is good ...
  EXPECT_NEAR(m.pose.y, delta.y, 0.01);
  EXPECT_NEAR(m.pose.yaw, delta.yaw, 0.2 * kDeg);
  // (the capped 10 m of the weak axis leaks a little through its estimated direction)
  EXPECT_LT(std::sqrt(m.covariance(1, 1)), 0.02);
  // ... along it the match knows nothing: a large variance, not a small one.
  EXPECT_GT(std::sqrt(m.covariance(0, 0)), 1.0);
  EXPECT_GT(m.weakest_sigma_m, 1.0);
}

TEST(ScanMatcher, BumpyCorridorSigmaAlongItWidened) {
  // A 1.6 m corridor whose walls have bumps (10 cm) every metre or so: along it only the bumps'
  // flanks give information, and from a guess 4 cm off (a velocity prediction) the points slide
  // off them and the match stops short. Over 30 pairs, the normalised error along the corridor
  // (NEES, 1 when honest) with the cost profile is well below the Hessian's alone (measured:
  // 15 vs 56; the rest is the match stopping short, not seen by any local covariance).
  const auto world = bumpyCorridor(-40.0, 40.0, 1.6, 0.1, 5);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> start(-5.0, 5.0);
  MatcherConfig profile, hessian_only;
  profile.profile_step_m = 0.05;
  hessian_only.profile_step_m = 0.0;
  double nees = 0.0, nees_hessian = 0.0, se_y = 0.0;
  int n = 0;
  for (int i = 0; i < 30; ++i) {
    const Pose2 a{start(rng), 0.05, 0.0};
    const Pose2 delta{0.25, 0.02, 1.0 * kDeg};
    const Pose2 guess{delta.x + (i % 2 ? 0.04 : -0.04), delta.y, delta.yaw};
    std::mt19937 pair_rng(100 + i);
    std::mt19937 pair_rng2 = pair_rng;  // the same scans for both
    const MatchResult m = matchPair(world, a, a * delta, pair_rng, profile, guess);
    const MatchResult h = matchPair(world, a, a * delta, pair_rng2, hessian_only, guess);
    if (m.status != MatchStatus::kOk || h.status != MatchStatus::kOk) continue;  // degenerate: said so
    const double e = m.pose.x - delta.x;
    EXPECT_NEAR(h.pose.x, m.pose.x, 1e-12);  // the profile changes the covariance only
    nees += e * e / m.covariance(0, 0);
    nees_hessian += e * e / h.covariance(0, 0);
    se_y += std::pow(m.pose.y - delta.y, 2);
    ++n;
  }
  ASSERT_GE(n, 20);
  EXPECT_LT(nees, 0.5 * nees_hessian) << "NEES " << nees / n << " Hessian alone " << nees_hessian / n;
  EXPECT_LT(std::sqrt(se_y / n), 0.005);  // across the corridor the match stays good
}

TEST(ScanMatcher, CostProfileKeepsAWellConstrainedRoom) {
  // In a furnished room nothing slides: the profile agrees with the Hessian.
  std::mt19937 rng(1);
  const Pose2 a{0.5, 0.3, 0.2};
  MatcherConfig profile;
  profile.profile_step_m = 0.05;
  const MatchResult m = matchPair(furnishedRoom(), a, a * Pose2{0.2, -0.1, 3.0 * kDeg}, rng, profile);
  ASSERT_EQ(m.status, MatchStatus::kOk);
  EXPECT_GT(m.profile_ratio, 0.5);
  EXPECT_LT(m.weakest_sigma_m, 0.005);
}

namespace {
// A scan in an endless 2.4 m corridor along x from a scanner h above the floor, pitched nose
// down by `pitch`: the forward beams reach the floor (at about h / sin(pitch) ahead) before any
// wall. Exact 3-D geometry, no noise: walls y = +-1.2, floor z = -h.
Scan pitchedCorridorScan(double pitch, double h) {
  const SyntheticLaser laser;
  Scan s;
  s.angle_min = laser.angle_min;
  s.angle_increment = laser.angle_increment;
  s.pitch = pitch;
  const Eigen::Matrix3d tilt = Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()).toRotationMatrix();
  for (int i = 0; i < 1081; ++i) {
    const double a = laser.angle_min + i * laser.angle_increment;
    const Eigen::Vector3d d = tilt * Eigen::Vector3d(std::cos(a), std::sin(a), 0.0);
    double r = std::numeric_limits<double>::infinity();
    if (std::abs(d.y()) > 1e-9) r = 1.2 / std::abs(d.y());
    if (d.z() < -1e-9) r = std::min(r, h / -d.z());
    s.ranges.push_back(r > laser.range_max ? std::numeric_limits<float>::infinity() : static_cast<float>(r));
  }
  return s;
}
}  // namespace

// Pitched forward (accelerating), the scanner sees the floor ahead as an arc that moves with it:
// matched, it says "no motion along the corridor" with confidence. Dropped with the height,
// the corridor's weak axis is reported as weak.
TEST(ScanMatcher, FloorSeenByATiltedScanIsDropped) {
  const double pitch = 8.0 * kDeg, h = 1.6;
  Scan a = pitchedCorridorScan(pitch, h), b = a;
  b.stamp = 0.025;
  // Moved 0.1 m along the corridor (the walls look the same; the guess is the truth).
  const Pose2 guess{0.1, 0.0, 0.0};
  MatcherConfig cfg;
  {
    const PreparedScan ref(a, cfg), cur(b, cfg, false);
    EXPECT_EQ(cur.floorPoints(), 0u);  // height unknown (NaN): nothing dropped
    const MatchResult m = matchScans(ref, cur, guess, cfg);
    ASSERT_TRUE(m.usable()) << toString(m.status);
    EXPECT_EQ(m.status, MatchStatus::kOk);  // confidently ...
    EXPECT_LT(std::abs(m.pose.x), 0.02);    // ... wrong: pulled back to the floor arc
  }
  a.floor_below_m = b.floor_below_m = h;
  {
    const PreparedScan ref(a, cfg), cur(b, cfg, false);
    EXPECT_GT(cur.floorPoints(), 50u);
    EXPECT_LT(cur.floorPoints(), 400u);
    EXPECT_EQ(cur.size() + cur.floorPoints(), 1081u - 0u - static_cast<std::size_t>(std::count_if(
        b.ranges.begin(), b.ranges.end(), [](float r) { return !std::isfinite(r); })));
    const MatchResult m = matchScans(ref, cur, guess, cfg);
    ASSERT_TRUE(m.usable()) << toString(m.status);
    EXPECT_EQ(m.status, MatchStatus::kDegenerate);
    EXPECT_GT(m.weakest_sigma_m, 1.0);
  }
  // Near the floor (on the ground, height 0.3 m < 2 x the margin) nothing is dropped.
  b.floor_below_m = 0.3;
  EXPECT_EQ(PreparedScan(b, cfg, false).floorPoints(), 0u);
  // Level, the same height: no beam goes down, nothing dropped.
  Scan level = pitchedCorridorScan(0.0, h);
  level.floor_below_m = h;
  EXPECT_EQ(PreparedScan(level, cfg, false).floorPoints(), 0u);
}

TEST(ScanMatcher, TooFewPoints) {
  std::mt19937 rng(4);
  // A 100 m hall: from its middle no wall is within the 30 m range.
  const MatchResult m = matchPair(rectangleRoom(-50, -50, 50, 50), Pose2{}, Pose2{0.1, 0, 0}, rng);
  EXPECT_EQ(m.status, MatchStatus::kTooFewPoints);
  EXPECT_FALSE(m.usable());
}

TEST(ScanMatcher, DeskewWithImuRotation) {
  // A sweep of 25 ms while yawing at 2 rad/s: beam i is taken at pose(t_i).
  std::mt19937 rng(5);
  const auto world = furnishedRoom();
  SyntheticLaser laser;
  const double sweep = 0.025, rate = 2.0;
  Scan swept = simulateScan(world, Pose2{}, laser, nullptr);
  swept.time_increment = sweep / laser.beams;
  for (int i = 0; i < laser.beams; ++i) {
    const Pose2 p{0.0, 0.0, rate * i * swept.time_increment};
    swept.ranges[i] = simulateScan(world, p, laser, nullptr).ranges[i];
  }
  swept.yaw_rate = rate;
  const MatcherConfig cfg;
  const PreparedScan ref(simulateScan(world, Pose2{}, laser, &rng), cfg);
  const MatchResult with = matchScans(ref, PreparedScan(swept, cfg), Pose2{}, cfg);
  Scan skewed = swept;
  skewed.yaw_rate = 0.0;
  const MatchResult without = matchScans(ref, PreparedScan(skewed, cfg), Pose2{}, cfg);
  ASSERT_TRUE(with.usable());
  ASSERT_TRUE(without.usable());
  EXPECT_LT(with.residual_m, 0.5 * without.residual_m);
  EXPECT_NEAR(with.pose.yaw, 0.0, 0.05 * kDeg);
  EXPECT_GT(std::abs(without.pose.yaw), 0.5 * kDeg);  // half the sweep's 2.9 deg
}

TEST(LaserOdometry, LoopInFurnishedRoomDriftsLittle) {
  std::mt19937 rng(11);
  const auto world = furnishedRoom();
  const SyntheticLaser laser;
  LaserOdometry odo;
  // An ellipse around the room at 0.8 m/s, 40 Hz, heading along the path.
  const double dt = 0.025;
  Pose2 start;
  double flown = 0.0;
  Pose2 prev;
  OdometryStep last;
  int increments = 0;
  for (int k = 0; k <= 1200; ++k) {
    const double t = k * dt;
    const double th = 0.2 * t;
    const Pose2 p{2.0 + 4.0 * std::cos(th), 1.0 + 2.2 * std::sin(th), th + 1.5707963};
    if (k == 0) start = p;
    if (k > 0) flown += (p.t() - prev.t()).norm();
    prev = p;
    Scan s = simulateScan(world, p, laser, &rng, t);
    s.yaw_rate = 0.2;
    last = odo.addScan(s);
    ASSERT_TRUE(last.status == MatchStatus::kOk || last.status == MatchStatus::kDegenerate)
        << "scan " << k << ": " << last.message;
    if (last.has_increment) ++increments;
  }
  const Pose2 truth_rel = start.inverse() * prev;
  const double err = (last.pose.t() - truth_rel.t()).norm();
  EXPECT_LT(err / flown, 0.002) << "error " << err << " m over " << flown << " m";
  EXPECT_NEAR(wrapAngle(last.pose.yaw - truth_rel.yaw), 0.0, 0.3 * kDeg);
  EXPECT_EQ(increments, 1200);
  EXPECT_GT(last.keyframes, 8);  // 344 deg of loop at 30 deg per keyframe: the chain is exercised
  // The pose covariance grows with the keyframes but stays honest about the small error.
  EXPECT_GT(std::sqrt(last.pose_covariance(0, 0) + last.pose_covariance(1, 1)), 1e-4);
}

TEST(LaserOdometry, WallsOutOfRangeCarryOnAndRestart) {
  std::mt19937 rng(12);
  const SyntheticLaser laser;
  LaserOdometry odo;
  const auto room = furnishedRoom();
  const auto empty = rectangleRoom(-60, -60, 60, 60);
  const double dt = 0.025;
  OdometryStep s;
  for (int k = 0; k < 40; ++k) s = odo.addScan(simulateScan(room, Pose2{0.02 * k, 0, 0}, laser, &rng, k * dt));
  ASSERT_TRUE(s.has_increment);
  const double var_before = s.pose_covariance(0, 0);
  for (int k = 40; k < 80; ++k) {
    s = odo.addScan(simulateScan(empty, Pose2{0.02 * k, 0, 0}, laser, &rng, k * dt));
    EXPECT_EQ(s.status, MatchStatus::kTooFewPoints);
    EXPECT_FALSE(s.has_increment);
  }
  // Carried on with the last velocity (0.8 m/s), its covariance grown.
  EXPECT_NEAR(s.pose.x, 0.02 * 79, 0.05);
  EXPECT_GT(s.pose_covariance(0, 0), var_before + 0.01);
  s = odo.addScan(simulateScan(room, Pose2{0.02 * 80, 0, 0}, laser, &rng, 80 * dt));
  EXPECT_TRUE(s.new_keyframe);
  EXPECT_FALSE(s.has_increment);
  s = odo.addScan(simulateScan(room, Pose2{0.02 * 81, 0, 0}, laser, &rng, 81 * dt));
  EXPECT_TRUE(s.has_increment);
  EXPECT_NEAR(s.increment.x, 0.02, 0.003);
}

// A corridor whose end wall, 12 m ahead, the first keyframe sees and the next 40 scans do not (a
// scanner pitched to accelerate sees the floor there): those matches are degenerate along the
// corridor and keep their guess. Without a prior the guess is the chain's own last increment,
// zero along the corridor: when the wall is back it lies 0.8 m from where the stalled chain puts
// it, outside the association gate, and the chain never moves again (l_room left seed 9 on the
// realistic twin: 11 s degenerate, the chain at -1.1 m where the vehicle flew 6.4 m). With the state's
// velocity as the prior (5 % fast, as a flow on a wrong height) the wall is associated again.
TEST(LaserOdometry, PriorVelocityEndsADegenerateStall) {
  const SyntheticLaser laser;
  auto world = corridor(-40.0, 40.0, 2.4);
  const auto open = world;
  world.push_back(Segment{Eigen::Vector2d(12.0, -1.2), Eigen::Vector2d(12.0, 1.2)});
  const double dt = 0.025, v = 0.8;
  for (const bool prior : {false, true}) {
    std::mt19937 rng(21);
    LaserOdometry odo;
    OdometryStep st;
    for (int k = 0; k <= 160; ++k) {
      Scan s = simulateScan(k >= 1 && k <= 40 ? open : world, Pose2{v * dt * k, 0.0, 0.0}, laser, &rng, k * dt);
      if (prior) s.prior_velocity = Eigen::Vector2d(1.05 * v, 0.0);
      st = odo.addScan(s);
      ASSERT_TRUE(st.status == MatchStatus::kOk || st.status == MatchStatus::kDegenerate) << "scan " << k;
      if (k == 40) {
        EXPECT_EQ(st.status, MatchStatus::kDegenerate);
      }
    }
    const double truth = v * dt * 160;  // 3.2 m
    if (prior) {
      EXPECT_EQ(st.status, MatchStatus::kOk);
      EXPECT_NEAR(st.pose.x, truth, 0.05);
      EXPECT_LT(std::sqrt(st.pose_covariance(0, 0)), 0.05);
    } else {  // the failure the prior removes
      EXPECT_EQ(st.status, MatchStatus::kDegenerate);
      EXPECT_LT(st.pose.x, 0.5 * truth);
    }
  }
}

TEST(LaserOdometry, BadInputIsNamed) {
  LaserOdometry odo;
  Scan s = simulateScan(furnishedRoom(), Pose2{}, SyntheticLaser{}, nullptr, 1.0);
  EXPECT_TRUE(odo.addScan(s).new_keyframe);
  OdometryStep r = odo.addScan(s);  // same stamp
  EXPECT_EQ(r.status, MatchStatus::kBadInput);
  EXPECT_NE(r.message.find("stamp"), std::string::npos);
  Scan nan_scan = s;
  nan_scan.stamp = 2.0;
  nan_scan.angle_increment = std::nan("");
  r = odo.addScan(nan_scan);
  EXPECT_EQ(r.status, MatchStatus::kBadInput);
  EXPECT_NE(r.message.find("non-finite"), std::string::npos);
  Scan nan_lever = s;
  nan_lever.stamp = 2.5;
  nan_lever.lever_arm.z() = std::nan("");
  r = odo.addScan(nan_lever);
  EXPECT_EQ(r.status, MatchStatus::kBadInput);
  EXPECT_NE(r.message.find("lever arm"), std::string::npos);
  EXPECT_TRUE(std::isfinite(r.pose.x) && std::isfinite(r.pose.y));
  Scan empty = s;
  empty.stamp = 3.0;
  empty.ranges.clear();
  r = odo.addScan(empty);
  EXPECT_EQ(r.status, MatchStatus::kTooFewPoints);
  // NaN ranges are no returns, not points.
  Scan nan_ranges = s;
  nan_ranges.stamp = 4.0;
  for (float& v : nan_ranges.ranges) v = std::nanf("");
  EXPECT_EQ(PreparedScan(nan_ranges, MatcherConfig{}).size(), 0u);
}

TEST(LaserOdometry, WallEndAtTheFieldOfViewIsNotSlidRoundACorner) {
  // Out of a cross corridor into a 3 m corridor along x: the left wall (y = 1.5) starts at the
  // corner x = 0, where the cross corridor's wall (x = 0, facing -x) goes up. Once past it, the
  // scan's last beams (135 deg, behind on the left) end on the left wall at a point that moves
  // with the vehicle; next to the keyframe's corner, matched with the cross wall's normal, it
  // held the chain still. Along x only a far end wall (seen by the new scans, not the keyframe's).
  const SyntheticLaser laser;
  auto seg = [](double x0, double y0, double x1, double y1) {
    return Segment{Eigen::Vector2d(x0, y0), Eigen::Vector2d(x1, y1)};
  };
  const std::vector<Segment> near = {seg(-3.0, -1.5, 40.0, -1.5), seg(0.0, 1.5, 40.0, 1.5), seg(0.0, 1.5, 0.0, 12.0),
                                     seg(-3.0, -1.5, -3.0, 12.0)};
  std::vector<Segment> far = near;
  far.push_back(seg(16.0, -1.5, 16.0, 1.5));
  const double dt = 0.025, v = 0.7;
  for (const double max_angle : {3.2, MatcherConfig{}.max_normal_angle_rad}) {
    MatcherConfig mc;
    mc.max_normal_angle_rad = max_angle;
    std::mt19937 rng(5);
    LaserOdometry odo(mc, KeyframeConfig{});
    OdometryStep st;
    double worst = 0.0;
    for (int k = 0; k <= 160; ++k) {
      const double t = k * dt, x = -0.5 + v * t + 0.1 * std::sin(3.0 * t);  // speeding up and down
      // The keyframe (first scan) does not see the end wall: a pitched scanner sees the floor there.
      st = odo.addScan(simulateScan(k == 0 ? near : far, Pose2{x, 0.0, 0.0}, laser, &rng, k * dt));
      ASSERT_TRUE(st.status == MatchStatus::kOk || st.status == MatchStatus::kDegenerate) << "scan " << k;
      worst = std::max(worst, std::abs(st.pose.x - (x + 0.5)));
    }
    if (max_angle > 3.14) {
      EXPECT_GT(worst, 0.2) << "the failure the normal check removes";
    } else {
      EXPECT_LT(worst, 0.03);
    }
  }
}

// A laser 0.1 m above the body, pitching with the acceleration of a 0.3 m shuttle (+-8 deg), moves
// 14 mm less than the body each way: its own displacement is ~5 % short. With the lever arm the
// odometry reports the body's motion.
TEST(LaserOdometry, ShuttlingBodyIsReportedNotTheLaserOnItsMast) {
  const double x0 = -4.0, x1 = 5.0, y0 = -3.0, y1 = 3.5;
  const Eigen::Vector3d lever(0.0, 0.0, 0.1);
  const SyntheticLaser laser;
  const double kPi = 3.14159265358979323846, w = 2.0 * kPi / 2.4, dt = 0.025;
  auto fly = [&](bool with_lever, double* worst, double* path_ratio) {
    std::mt19937 rng(5);
    std::normal_distribution<double> noise(0.0, laser.range_sigma);
    LaserOdometry odo;
    *worst = 0.0;
    double body_path = 0.0, odo_path = 0.0, prev_body = 0.0;
    Pose2 prev_pose;
    for (int k = 0; k <= 480; ++k) {
      const double t = k * dt, x = 0.3 * std::sin(w * t), pitch = -0.14 * std::sin(w * t);
      const Eigen::Matrix3d tilt = Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()).toRotationMatrix();
      const Eigen::Vector3d o = Eigen::Vector3d(x, 0.0, 0.0) + tilt * lever;  // the laser's origin
      Scan s;
      s.stamp = t;
      s.angle_min = laser.angle_min;
      s.angle_increment = laser.angle_increment;
      s.pitch = pitch;
      if (with_lever) s.lever_arm = lever;
      for (int i = 0; i < laser.beams; ++i) {
        const double a = laser.angle_min + i * laser.angle_increment;
        const Eigen::Vector3d d = tilt * Eigen::Vector3d(std::cos(a), std::sin(a), 0.0);
        s.ranges.push_back(static_cast<float>(boxRange(o, d, x0, x1, y0, y1) + noise(rng)));
      }
      const OdometryStep st = odo.addScan(s);
      ASSERT_TRUE(st.status == MatchStatus::kOk) << "scan " << k << ": " << st.message;
      // The body's x from the odometry (origin: the first scan's levelled laser frame, whose body
      // offset at t = 0, pitch 0, is the lever's horizontal part: none).
      *worst = std::max(*worst, std::abs(st.pose.x - x));
      if (k > 0) {
        body_path += std::abs(x - prev_body);
        odo_path += std::abs(st.pose.x - prev_pose.x);
      }
      prev_body = x;
      prev_pose = st.pose;
    }
    *path_ratio = odo_path / body_path;
  };
  double worst = 0.0, ratio = 0.0;
  fly(false, &worst, &ratio);
  std::printf("laser's own motion: worst x error %.4f m, path ratio %.4f\n", worst, ratio);
  EXPECT_GT(worst, 0.010);  // the laser's own motion: 14 mm off the body's at the ends
  EXPECT_LT(ratio, 0.97);
  fly(true, &worst, &ratio);
  std::printf("with the lever arm: worst x error %.4f m, path ratio %.4f\n", worst, ratio);
  EXPECT_LT(worst, 0.005) << "body x error";  // the chain's own noise: ~3 mm over 12 s
  EXPECT_NEAR(ratio, 1.0, 0.01);
}

TEST(LaserOdometry, TurnedMountReportedInTheBodysAxes) {
  // A laser mounted yawed 90 deg and rolled 4 deg on its bracket, 0.1 m above the body; the
  // level body flies 1.5 m along its x in a box room. With the mount's rotation (TF) the points
  // are matched in the body's levelled axes: the chain reports +x. Without it, the laser's axes.
  const double x0 = -4.0, x1 = 6.0, y0 = -3.0, y1 = 3.5;
  const Eigen::Matrix3d mount = (Eigen::AngleAxisd(90.0 * kDeg, Eigen::Vector3d::UnitZ()) *
                                 Eigen::AngleAxisd(4.0 * kDeg, Eigen::Vector3d::UnitX()))
                                    .toRotationMatrix();
  const Eigen::Vector3d t_base(0.0, 0.0, 0.1);  // the laser's origin in the body
  const SyntheticLaser laser;
  auto fly = [&](bool use_mount) {
    std::mt19937 rng(3);
    std::normal_distribution<double> noise(0.0, laser.range_sigma);
    LaserOdometry odo;
    OdometryStep st;
    for (int k = 0; k <= 60; ++k) {
      const double t = k * 0.025, x = t;  // 1 m/s
      const Eigen::Vector3d o = Eigen::Vector3d(x, 0.0, 0.0) + t_base;
      Scan s;
      s.stamp = t;
      s.angle_min = laser.angle_min;
      s.angle_increment = laser.angle_increment;
      s.lever_arm = mount.transpose() * t_base;  // in the laser's axes, as from TF
      if (use_mount) s.mount_rotation = mount;
      for (int i = 0; i < laser.beams; ++i) {
        const double a = laser.angle_min + i * laser.angle_increment;
        const Eigen::Vector3d d = mount * Eigen::Vector3d(std::cos(a), std::sin(a), 0.0);
        s.ranges.push_back(static_cast<float>(boxRange(o, d, x0, x1, y0, y1) + noise(rng)));
      }
      st = odo.addScan(s);
      EXPECT_TRUE(st.status == MatchStatus::kOk) << "scan " << k << ": " << st.message;
    }
    return st.pose;
  };
  const Pose2 with = fly(true), without = fly(false);
  std::printf("1.5 m along the body's x: with the mount (%.4f, %.4f) m, without (%.4f, %.4f) m\n", with.x, with.y,
              without.x, without.y);
  EXPECT_NEAR(with.x, 1.5, 0.01);
  EXPECT_NEAR(with.y, 0.0, 0.01);
  EXPECT_NEAR(without.y, -1.5, 0.05);  // the laser's axes: the body's x is the laser's -y
  // A mount with a non-finite rotation is named, not matched.
  Scan bad;
  bad.angle_increment = laser.angle_increment;
  bad.ranges.assign(laser.beams, 2.0f);
  bad.mount_rotation(0, 0) = std::numeric_limits<double>::quiet_NaN();
  LaserOdometry odo;
  const OdometryStep st = odo.addScan(bad);
  EXPECT_TRUE(st.status == MatchStatus::kBadInput);
  EXPECT_NE(st.message.find("mount"), std::string::npos) << st.message;
}
