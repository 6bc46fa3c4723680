// Wall follower on synthetic scans: eq. 15-17, the PCL line fit, bad input. No ROS.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "uav_indoor_nav/planner/wall_follow.h"

using namespace uav_indoor_nav::planner;

namespace {
constexpr double kDeg = M_PI / 180.0;
constexpr float kInf = std::numeric_limits<float>::infinity();

struct Segment {
  Eigen::Vector2d a, b;
};

/// A 1081-beam, 270 deg, 0.1-30 m scan of segments seen from the origin (body = laser).
struct SyntheticScan {
  std::vector<float> ranges;
  ScanView view;
  explicit SyntheticScan(const std::vector<Segment>& segs, int beams = 1081) {
    view.count = beams;
    view.angle_min = -135.0 * kDeg;
    view.angle_max = 135.0 * kDeg;
    view.angle_increment = (view.angle_max - view.angle_min) / (beams - 1);
    view.range_min = 0.1;
    view.range_max = 30.0;
    ranges.assign(beams, kInf);
    for (int i = 0; i < beams; ++i) {
      const double th = view.angle_min + i * view.angle_increment;
      const Eigen::Vector2d d(std::cos(th), std::sin(th));
      double best = std::numeric_limits<double>::infinity();
      for (const auto& s : segs) {
        const Eigen::Vector2d e = s.b - s.a;
        const double den = d.x() * (-e.y()) - d.y() * (-e.x());
        if (std::abs(den) < 1e-12) continue;
        // t d = a + u e
        const double t = (s.a.x() * (-e.y()) - s.a.y() * (-e.x())) / den;
        const double u = (d.x() * s.a.y() - d.y() * s.a.x()) / den;
        if (t > 0 && u >= 0 && u <= 1) best = std::min(best, t);
      }
      if (best < view.range_max) ranges[i] = static_cast<float>(best);
    }
    view.ranges = ranges.data();
  }
};

std::vector<Segment> corridor(double left, double right) {  // walls at y = +left, y = -right
  return {{{-30, left}, {30, left}}, {{-30, -right}, {30, -right}}};
}

std::vector<Eigen::Vector2d> points(const SyntheticScan& s) {
  ScanPoints out;
  EXPECT_EQ(extractPoints(s.view, {}, -M_PI, M_PI, out), ScanStatus::kOk);
  return out.points;
}

bool finiteRef(const PlannerReference& r) {
  return r.position.allFinite() && r.velocity.allFinite() && r.acceleration.allFinite() &&
         std::isfinite(r.yaw) && std::isfinite(r.yaw_rate);
}
}  // namespace

TEST(PotentialField, CentredInCorridorNoLateralRepulsion) {
  const SyntheticScan s(corridor(1.5, 1.5));
  const auto pts = points(s);
  const Forces f = potentialField(pts, Side::kLeft, PotentialFieldParams{});
  EXPECT_GT(f.repulsive.norm(), 0.0);
  EXPECT_NEAR(f.repulsive.y(), 0.0, 1e-3);
  EXPECT_NEAR(f.total.y(), f.attractive.y(), 1e-3);
  EXPECT_EQ(f.used, pts.size());
}

TEST(PotentialField, AttractiveMatchesEq16) {
  PotentialFieldParams p;
  p.target_bearing = 45.0 * kDeg;
  const Forces f = potentialField({}, Side::kRight, p);
  const double mag = std::exp(-4.0 / 8.0) * 2.0;  // exp(-|T|^2 / 2 sigma1^2) |T|
  EXPECT_NEAR(f.attractive.norm(), mag, 1e-12);
  EXPECT_NEAR(f.attractive.x(), mag * std::cos(45 * kDeg), 1e-12);
  EXPECT_NEAR(f.attractive.y(), -mag * std::sin(45 * kDeg), 1e-12);
  EXPECT_EQ(f.repulsive.norm(), 0.0);
}

TEST(PotentialField, RepulsionMatchesEq17ForOnePoint) {
  const std::vector<Eigen::Vector2d> pts{{0.0, 0.8}};
  const Forces f = potentialField(pts, Side::kLeft, PotentialFieldParams{});
  EXPECT_NEAR(f.repulsive.y(), std::exp(-0.64 / 2.0) * 0.8 / 1.0, 1e-12);  // K = 1, sigma2 = 1
}

TEST(PotentialField, CloseToLeftWallPushesRight) {
  // 0.5 m from the left wall of a 3 m corridor and alone by a wall: the planner's defaults
  // (beam window, target bearing) give a force pushing right, for both sides mirrored.
  for (double other : {2.5, 30.0}) {
    for (Side side : {Side::kLeft, Side::kRight}) {
      const double sg = side == Side::kLeft ? 1.0 : -1.0;
      const SyntheticScan s(side == Side::kLeft ? corridor(0.5, other) : corridor(other, 0.5));
      WallFollowParams p;
      p.side = side;
      WallFollower wf(p);
      wf.update(0.0, s.view, PlannerState{});
      const Forces& f = wf.debug().forces;
      EXPECT_LT(sg * f.total.y(), other > 10.0 ? -0.05 : 0.0) << other;  // away from the wall
      EXPECT_GT(sg * f.repulsive.y(), 0.0) << other;   // W points at the wall (subtracted)
      EXPECT_LT(sg * wf.debug().velocity_body.y(), 0.0) << other;
    }
  }
}

TEST(PotentialField, OutOfRangeBeamsDroppedFromK) {
  SyntheticScan s(corridor(1.0, 1.0));
  ScanPoints a;
  extractPoints(s.view, {}, -M_PI, M_PI, a);
  for (std::size_t i = 0; i < s.ranges.size(); i += 2) s.ranges[i] = kInf;
  ScanPoints b;
  extractPoints(s.view, {}, -M_PI, M_PI, b);
  EXPECT_NEAR(static_cast<double>(b.points.size()), a.points.size() / 2.0, 1.0);
  EXPECT_EQ(potentialField(b.points, Side::kLeft, {}).used, b.points.size());
}

TEST(WallLineFit, KnownAngleWithin05Deg) {
  for (double ang : {-30.0, 0.0, 12.0, 37.0}) {
    const double a = ang * kDeg;
    // A wall through (0, 1.2) at angle a, seen from the origin, plus a wall on the right.
    const Eigen::Vector2d p0(0.0, 1.2), d(std::cos(a), std::sin(a));
    const SyntheticScan s({{p0 - 8.0 * d, p0 + 8.0 * d}});
    std::vector<Eigen::Vector2d> side;
    for (const auto& q : points(s))
      if (std::atan2(q.y(), q.x()) > 10 * kDeg && q.norm() < 4.0) side.push_back(q);
    WallLineFit fit;
    const WallLine l = fit.fit(side);
    ASSERT_TRUE(l.valid) << ang;
    EXPECT_NEAR(std::atan2(l.direction.y(), l.direction.x()), a, 0.5 * kDeg) << ang;
    EXPECT_NEAR(l.distance, 1.2 * std::cos(a), 0.03) << ang;
  }
}

TEST(WallLineFit, KnownAngleWith20PercentOutliers) {
  const double a = 21.0 * kDeg;
  const Eigen::Vector2d p0(0.0, 1.0), d(std::cos(a), std::sin(a));
  const SyntheticScan s({{p0 - 8.0 * d, p0 + 8.0 * d}});
  std::vector<Eigen::Vector2d> side;
  for (const auto& q : points(s))
    if (q.norm() < 4.0) side.push_back(q);
  // 20% of the points are outliers scattered over the side (clutter, people, furniture).
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> ux(-3.0, 3.0), uy(-0.5, 3.0);
  const std::size_t n_out = side.size() / 4;  // 20% of the total
  for (std::size_t i = 0; i < n_out; ++i) side.emplace_back(ux(rng), uy(rng));
  std::shuffle(side.begin(), side.end(), rng);
  WallLineFit fit;
  const WallLine l = fit.fit(side);
  ASSERT_TRUE(l.valid);
  EXPECT_NEAR(std::atan2(l.direction.y(), l.direction.x()), a, 0.5 * kDeg);
  // Deterministic: the same points give the same line.
  WallLineFit fit2;
  const WallLine l2 = fit2.fit(side);
  EXPECT_EQ(l.direction, l2.direction);
}

TEST(WallLineFit, TooFewPointsNoLine) {
  WallLineFit fit;
  EXPECT_FALSE(fit.fit({{1, 1}, {2, 1}, {3, 1}}).valid);
}

TEST(WallFollower, NoValidPointsZeroRepulsionAndHover) {
  std::vector<float> r(1081, kInf);
  SyntheticScan s({});
  ASSERT_EQ(s.ranges, r);
  WallFollower wf;
  PlannerState st;
  st.position = {2.0, 3.0, 1.4};
  st.yaw = 0.3;
  const PlannerReference ref = wf.update(1.0, s.view, st);
  EXPECT_EQ(wf.debug().status, ScanStatus::kNoValidBeams);
  EXPECT_EQ(wf.debug().forces.repulsive.norm(), 0.0);
  EXPECT_EQ(potentialField({}, Side::kLeft, {}).repulsive.norm(), 0.0);
  EXPECT_TRUE(ref.hover);
  EXPECT_TRUE(finiteRef(ref));
  EXPECT_EQ(ref.velocity.norm(), 0.0);
  EXPECT_NEAR(ref.position.x(), 2.0, 1e-12);
  EXPECT_NEAR(ref.position.y(), 3.0, 1e-12);
  EXPECT_NEAR(ref.position.z(), 1.5, 1e-12);  // flight height
  EXPECT_NEAR(ref.yaw, 0.3, 1e-12);
}

TEST(WallFollower, BadInputGivesHoverNeverNaN) {
  WallFollower wf;
  PlannerState st;
  st.position = {1.0, -1.0, 1.5};
  SyntheticScan good(corridor(1.3, 1.7));
  // A few good scans first so that the reference moves.
  PlannerReference ref;
  for (int i = 0; i < 40; ++i) ref = wf.update(0.025 * i, good.view, st);
  ASSERT_FALSE(ref.hover);
  ASSERT_GT(ref.velocity.norm(), 0.0);
  const Eigen::Vector3d held = ref.position;

  SyntheticScan nan_scan = good;
  for (auto& v : nan_scan.ranges) v = std::numeric_limits<float>::quiet_NaN();
  nan_scan.view.ranges = nan_scan.ranges.data();
  ref = wf.update(1.0, nan_scan.view, st);
  EXPECT_EQ(wf.debug().status, ScanStatus::kNoValidBeams);
  EXPECT_TRUE(ref.hover);
  EXPECT_TRUE(finiteRef(ref));
  EXPECT_EQ(ref.velocity.norm(), 0.0);
  EXPECT_NEAR((ref.position - held).norm(), 0.0, 1e-9);

  SyntheticScan bad_inc = good;
  bad_inc.view.ranges = bad_inc.ranges.data();
  bad_inc.view.angle_increment *= 0.5;  // does not match 1081 beams over 270 deg
  ref = wf.update(1.025, bad_inc.view, st);
  EXPECT_EQ(wf.debug().status, ScanStatus::kBadGeometry);
  EXPECT_TRUE(ref.hover);
  EXPECT_TRUE(finiteRef(ref));

  ScanView empty;
  ref = wf.update(1.05, empty, st);
  EXPECT_EQ(wf.debug().status, ScanStatus::kEmpty);
  EXPECT_TRUE(ref.hover && finiteRef(ref));

  // Some NaN beams among good ones: they are dropped, the scan is used.
  SyntheticScan some_nan = good;
  for (std::size_t i = 0; i < some_nan.ranges.size(); i += 3) some_nan.ranges[i] = std::nanf("");
  some_nan.view.ranges = some_nan.ranges.data();
  ref = wf.update(1.075, some_nan.view, st);
  EXPECT_EQ(wf.debug().status, ScanStatus::kOk);
  EXPECT_FALSE(ref.hover);
  EXPECT_TRUE(finiteRef(ref));

  // A NaN state: hold, never NaN.
  PlannerState bad_state = st;
  bad_state.position.x() = std::nan("");
  ref = wf.update(1.1, good.view, bad_state);
  EXPECT_TRUE(ref.hover && finiteRef(ref));
}

TEST(WallFollower, SmoothReferenceAndSpeedLimit) {
  WallFollower wf;
  PlannerState st;
  SyntheticScan s(corridor(1.4, 1.6));
  PlannerReference prev = wf.update(0.0, s.view, st);
  double max_da = 0.0;
  for (int i = 1; i < 200; ++i) {
    const double t = 0.025 * i;
    const PlannerReference r = wf.update(t, s.view, st);
    ASSERT_TRUE(finiteRef(r));
    EXPECT_LE(r.velocity.head<2>().norm(), wf.params().max_speed + 1e-9);
    // Position reference = integral of the velocity reference; acceleration its derivative.
    EXPECT_NEAR((r.position - prev.position).norm(), (0.5 * (r.velocity + prev.velocity) * 0.025).norm(), 0.01);
    max_da = std::max(max_da, (r.acceleration - prev.acceleration).norm());
    EXPECT_NEAR(r.position.z(), 1.5, 1e-12);
    prev = r;
    st.position = r.position;  // a perfect vehicle
    st.velocity = r.velocity;
  }
  EXPECT_GT(prev.velocity.x(), 0.5);  // it flies forward along the corridor
  EXPECT_LT(max_da, 0.5);             // no acceleration jumps (continuous feed-forward)
}

TEST(WallFollower, HeadingMovesAPercentTowardWall) {
  // Wall on the left at +20 deg: the heading reference moves 5% of the difference per scan.
  const double a = 20.0 * kDeg;
  const Eigen::Vector2d p0(0.0, 1.5), d(std::cos(a), std::sin(a));
  SyntheticScan s({{p0 - 10.0 * d, p0 + 10.0 * d}});
  WallFollowParams p;
  p.corner_handling = false;
  WallFollower wf(p);
  PlannerState st;
  const PlannerReference r0 = wf.update(0.0, s.view, st);
  EXPECT_NEAR(r0.yaw, 0.05 * a, 0.05 * 0.5 * kDeg);
  const PlannerReference r1 = wf.update(0.025, s.view, st);
  EXPECT_NEAR(r1.yaw, r0.yaw + 0.05 * (a - r0.yaw), 0.05 * 0.5 * kDeg);
  EXPECT_NEAR(r1.yaw_rate, (r1.yaw - r0.yaw) / 0.025, 1e-9);
}

TEST(WallFollower, RightSideMirrorsLeft) {
  SyntheticScan l(corridor(1.2, 2.0)), r(corridor(2.0, 1.2));
  WallFollowParams pl, pr;
  pr.side = Side::kRight;
  WallFollower wl(pl), wr(pr);
  PlannerState st;
  const PlannerReference a = wl.update(0.0, l.view, st), b = wr.update(0.0, r.view, st);
  EXPECT_NEAR(wl.debug().forces.total.y(), -wr.debug().forces.total.y(), 1e-3);
  EXPECT_NEAR(wl.debug().side_line.distance, 1.2, 0.03);
  EXPECT_NEAR(wr.debug().side_line.distance, 1.2, 0.03);
  EXPECT_NEAR(a.yaw, -b.yaw, 1e-3);
}

TEST(WallFollower, WallAheadSlowsDown) {
  std::vector<Segment> segs = corridor(1.2, 3.0);
  segs.push_back({{1.2, -10}, {1.2, 10}});  // a wall 1.2 m ahead
  SyntheticScan s(segs);
  WallFollower wf;
  PlannerState st;
  wf.update(0.0, s.view, st);
  EXPECT_NEAR(wf.debug().front_clearance, 1.2, 0.01);
  EXPECT_LT(wf.debug().velocity_body.x(), 0.25);
  EXPECT_EQ(wf.debug().heading, PlannerDebug::Heading::kFrontWall);
  EXPECT_LT(wf.debug().heading_target, -80 * kDeg);  // turns right, away from the left wall
}

TEST(WallFollower, DoorwayIsBridged) {
  // Left wall at 1.2 m with a 1 m doorway beside the vehicle (x in [-0.5, 0.5]), a room behind
  // it: the fitted wall is still the wall, the heading does not turn into the door.
  std::vector<Segment> segs = {{{-10, 1.2}, {-0.5, 1.2}}, {{0.5, 1.2}, {10, 1.2}},
                               {{-0.5, 4.0}, {0.5, 4.0}}};
  segs.push_back({{-10, -2.5}, {10, -2.5}});
  SyntheticScan s(segs);
  WallFollower wf;
  PlannerState st;
  PlannerReference r;
  for (int i = 0; i < 80; ++i) {
    r = wf.update(0.025 * i, s.view, st);
    ASSERT_EQ(wf.debug().heading, PlannerDebug::Heading::kSideWall) << i;
    EXPECT_NEAR(wf.debug().side_line.distance, 1.2, 0.03);
  }
  EXPECT_NEAR(r.yaw, 0.0, 0.5 * kDeg);
}

TEST(WallFollower, LostWallGapThenConvexTurn) {
  // Corner handling: the followed wall ends (no wall on the left within lost_distance). For
  // gap_length of travel the heading holds (doorway); after that it turns toward the side.
  SyntheticScan wall({{{-10, 1.2}, {10, 1.2}}, {{-10, -2.5}, {10, -2.5}}});
  SyntheticScan open({{{-10, -2.5}, {10, -2.5}}});
  WallFollower wf;
  PlannerState st;
  wf.update(0.0, wall.view, st);  // a wall was followed
  st.velocity = {0.8, 0.0, 0.0};
  PlannerReference r;
  double t = 0.0;
  for (int i = 0; i < 60; ++i) {  // 1.2 m of travel at 0.8 m/s: still a gap
    r = wf.update(t += 0.025, open.view, st);
    ASSERT_EQ(wf.debug().heading, PlannerDebug::Heading::kGap) << i;
  }
  EXPECT_NEAR(r.yaw, 0.0, 1e-9);
  for (int i = 0; i < 60; ++i) r = wf.update(t += 0.025, open.view, st);
  EXPECT_EQ(wf.debug().heading, PlannerDebug::Heading::kWallLost);
  EXPECT_GT(r.yaw, 0.3);  // turning left, toward the followed side, at lost_turn_rate
  EXPECT_NEAR(r.yaw_rate, wf.params().lost_turn_rate, 0.05);
}

TEST(ScanGeometry, Checks) {
  SyntheticScan s({});
  EXPECT_EQ(checkScanGeometry(s.view), ScanStatus::kOk);
  ScanView v = s.view;
  v.count = 1000;
  EXPECT_EQ(checkScanGeometry(v), ScanStatus::kBadGeometry);
  v = s.view;
  v.angle_increment = std::nan("");
  EXPECT_EQ(checkScanGeometry(v), ScanStatus::kBadGeometry);
  v = s.view;
  v.range_max = 0.0;
  EXPECT_EQ(checkScanGeometry(v), ScanStatus::kBadGeometry);
}
