// Wall follower on synthetic scans: eq. 15-17, the PCL line fit, bad input. No ROS.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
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

// ---- Real floors: gap closing (doors), clearance guarantee, passages, islands, clutter ----
namespace {
// A wall across the way at x = 1.0 with a door of width w centred on y = 0.
std::vector<Segment> wallWithDoor(double w) {
  return {{{1.0, -10.0}, {1.0, -0.5 * w}}, {{1.0, 0.5 * w}, {1.0, 10.0}}, {{4.0, -10.0}, {4.0, 10.0}}};
}
// A small square obstacle (chair leg, 2 r wide) centred at c.
void addLeg(std::vector<Segment>& s, const Eigen::Vector2d& c, double r = 0.03) {
  const Eigen::Vector2d a(-r, -r), b(r, -r), d(r, r), e(-r, r);
  s.push_back({c + a, c + b});
  s.push_back({c + b, c + d});
  s.push_back({c + d, c + e});
  s.push_back({c + e, c + a});
}
// Segments seen from a body pose (x, y, yaw) in the world: world segments -> body frame.
std::vector<Segment> inBody(const std::vector<Segment>& world, const Eigen::Vector2d& p, double yaw) {
  const Eigen::Rotation2Dd r(-yaw);
  std::vector<Segment> out;
  for (const auto& s : world) out.push_back({r * (s.a - p), r * (s.b - p)});
  return out;
}
bool anyPointNear(const std::vector<Eigen::Vector2d>& pts, double x0, double x1, double y0, double y1) {
  for (const auto& q : pts)
    if (q.x() >= x0 && q.x() <= x1 && q.y() >= y0 && q.y() <= y1) return true;
  return false;
}
}  // namespace

TEST(RealFloors, DoorOf08Refused10Passed) {
  WallFollowParams p;
  const double min_width = 2.0 * p.body_radius + p.door_margin;  // 0.96 m
  ClearanceParams c;
  c.radius = p.body_radius + p.clearance_margin;
  const Eigen::Vector2d through(0.8, 0.0);  // straight through the door at full speed
  for (const double w : {0.8, 1.0}) {
    SyntheticScan s(wallWithDoor(w));
    const auto raw = points(s);
    std::vector<Eigen::Vector2d> closed = raw;
    const std::size_t n = closeNarrowGaps(raw, min_width, p.gap_range, 0.05, closed);
    const bool door_closed = anyPointNear(closed, 0.95, 1.05, -0.3 * w, 0.3 * w);
    if (w < min_width) {
      EXPECT_GE(n, 1u) << w;
      EXPECT_TRUE(door_closed) << w;
      EXPECT_FALSE(velocityAdmissible(through, closed, c)) << "a 0.8 m door is a wall";
      // Without gap closing the raw scan would have let it through (the jambs alone are 0.54 m
      // from the stopping path): the refusal is the gap closing's.
      EXPECT_TRUE(velocityAdmissible(through, raw, c));
    } else {
      EXPECT_FALSE(door_closed) << w;
      EXPECT_TRUE(velocityAdmissible(through, closed, c)) << "a 1.0 m door is passable";
    }
  }
  // The same through the planner: with the door 0.8 m the command never enters it.
  for (const double w : {0.8, 1.0}) {
    SyntheticScan s(wallWithDoor(w));
    WallFollower wf;
    PlannerState st;
    wf.update(0.0, s.view, st);
    EXPECT_EQ(wf.debug().gaps_closed >= 1, w < min_width) << w;
  }
}

TEST(RealFloors, ClearanceGuaranteeOnCommand) {
  // Heading straight at a wall 0.9 m ahead at 0.8 m/s: stopping path 0.64 m + radius 0.48 m
  // reaches it; the admissible command keeps its distance, sliding along it if it can.
  SyntheticScan s({{{0.9, -10.0}, {0.9, 10.0}}});
  const auto pts = points(s);
  ClearanceParams c;
  c.radius = 0.48;
  const Eigen::Vector2d u(0.8, 0.0);
  EXPECT_FALSE(velocityAdmissible(u, pts, c));
  const Eigen::Vector2d a = admissibleVelocity(u, pts, c, 0.8);
  EXPECT_TRUE(velocityAdmissible(a, pts, c));
  const double vx = a.x(), v = a.norm();
  const double L = v * c.reaction_time + v * v / (2.0 * c.max_decel);
  EXPECT_LE(vx / std::max(v, 1e-9) * L, 0.9 - 0.48 + 1e-6);
  // Already too close (0.4 m): only moving away or along is admissible.
  SyntheticScan near({{{0.4, -10.0}, {0.4, 10.0}}});
  const auto pn = points(near);
  EXPECT_FALSE(velocityAdmissible({0.1, 0.0}, pn, c));
  EXPECT_TRUE(velocityAdmissible({-0.3, 0.0}, pn, c));
  EXPECT_TRUE(velocityAdmissible(admissibleVelocity({0.5, 0.1}, pn, c, 0.8), pn, c));
}

TEST(RealFloors, NarrowCorridorCentres) {
  // 1.6 m corridor, vehicle 0.3 m right of the centre: the lateral command moves it left;
  // literal: no centring (the APF alone).
  SyntheticScan s(corridor(1.1, 0.5));
  WallFollower wf;
  PlannerState st;
  wf.update(0.0, s.view, st);
  EXPECT_EQ(wf.debug().status_mode, PlannerStatus::kPassage);
  EXPECT_NEAR(wf.debug().passage_width, 1.6, 0.02);
  EXPECT_GT(wf.debug().velocity_body.y(), 0.1);
  EXPECT_GT(wf.debug().velocity_body.x(), 0.3);
  SyntheticScan wide(corridor(1.2, 1.8));  // 3 m: not a passage
  WallFollower wf2;
  wf2.update(0.0, wide.view, st);
  EXPECT_NE(wf2.debug().status_mode, PlannerStatus::kPassage);
}


TEST(RealFloors, IslandDetectedWithinTwoOrbits) {
  // The vehicle goes round a 1.0 m square island counter-clockwise at 1.3 m from its centre,
  // the island on the left (following it with the left side): detected before two full turns.
  // Clockwise (the island on the right, as when following a room's outer wall) it is not.
  std::vector<Segment> island = {{{-0.5, -0.5}, {0.5, -0.5}}, {{0.5, -0.5}, {0.5, 0.5}},
                                 {{0.5, 0.5}, {-0.5, 0.5}}, {{-0.5, 0.5}, {-0.5, -0.5}}};
  for (const double dir : {1.0, -1.0}) {
    WallFollower wf;  // left side
    const double radius = 1.3, speed = 0.6, dt = 0.025;
    int detected_at = -1;
    double angle_at = 0.0;
    for (int k = 0; k < 4000; ++k) {
      const double ang = dir * speed * dt * k / radius;  // travelled angle around the island
      if (std::abs(ang) > 4.0 * M_PI) break;
      PlannerState st;
      st.position = {radius * std::cos(ang), radius * std::sin(ang), 1.5};
      st.yaw = ang + dir * 0.5 * M_PI;
      st.velocity = {speed * std::cos(st.yaw), speed * std::sin(st.yaw), 0.0};
      SyntheticScan s(inBody(island, st.position.head<2>(), st.yaw));
      wf.update(dt * k, s.view, st);
      if (wf.debug().island_orbits > 0) {
        detected_at = k;
        angle_at = std::abs(ang);
        break;
      }
    }
    if (dir > 0) {
      ASSERT_GE(detected_at, 0) << "island orbit not detected within two orbits";
      EXPECT_LE(angle_at, 4.0 * M_PI);
      EXPECT_GE(angle_at, 1.8 * M_PI);  // not before a full turn
      EXPECT_EQ(wf.debug().status_mode, PlannerStatus::kLeaveIsland);
      EXPECT_NE(wf.debug().reason.find("island orbit"), std::string::npos) << wf.debug().reason;
    } else {
      EXPECT_EQ(detected_at, -1) << "a clockwise loop with the left side is a room's outer wall";
    }
  }
}

TEST(RealFloors, ChairLegClusterAvoided) {
  // Left wall at y = 1.3; a chair (4 legs, 0.45 m apart) at (3.0, -0.1) in the way. The vehicle
  // follows the reference exactly (kinematic). With every rule on, it never comes within
  // body_radius + margin of a leg and the legs are closed into one obstacle.
  std::vector<Segment> world = {{{-10, 1.3}, {30, 1.3}}, {{-10, -2.2}, {30, -2.2}}};
  std::vector<Eigen::Vector2d> legs;
  for (const auto& o : {Eigen::Vector2d(-0.225, -0.225), Eigen::Vector2d(0.225, -0.225),
                        Eigen::Vector2d(0.225, 0.225), Eigen::Vector2d(-0.225, 0.225)}) {
    legs.push_back(Eigen::Vector2d(3.0, -0.1) + o);
    addLeg(world, legs.back());
  }
  WallFollower wf;
  const double dt = 0.025;
  Eigen::Vector2d p(0.0, 0.0);
  double yaw = 0.0, min_leg = std::numeric_limits<double>::infinity();
  std::size_t max_gaps = 0;
  Eigen::Vector2d v = Eigen::Vector2d::Zero();
  for (int k = 0; k < 600; ++k) {
    PlannerState st;
    st.position = {p.x(), p.y(), 1.5};
    st.yaw = yaw;
    st.velocity = {v.x(), v.y(), 0.0};
    SyntheticScan s(inBody(world, p, yaw));
    const PlannerReference r = wf.update(dt * k, s.view, st);
    ASSERT_TRUE(finiteRef(r));
    max_gaps = std::max(max_gaps, wf.debug().gaps_closed);
    v = r.velocity.head<2>();
    p += dt * v;
    yaw = r.yaw;
    for (const auto& l : legs) min_leg = std::min(min_leg, (p - l).norm() - 0.03);
  }
  EXPECT_GE(max_gaps, 2u);
  EXPECT_GE(min_leg, wf.params().body_radius + 0.02) << "touched a chair leg";
  EXPECT_GT(p.x(), 6.0) << "did not get past the chair";
}

TEST(RealFloors, LiteralTurnsEveryRuleOff) {
  WallFollowParams p;
  p.literal = true;
  const WallFollowParams e = p.effective();
  EXPECT_FALSE(e.gap_closing || e.clearance_check || e.passage_centring || e.orbit_escape || e.stuck_recovery);
  EXPECT_EQ(e.max_yaw_rate, 0.0);
  SyntheticScan s(wallWithDoor(0.8));
  WallFollower wf(p);
  PlannerState st;
  wf.update(0.0, s.view, st);
  EXPECT_EQ(wf.debug().gaps_closed, 0u);
}

TEST(RealFloors, StuckDetectedAndReasonGiven) {
  // A vehicle that does not move for stuck_window while wall following: a recovery with a reason.
  SyntheticScan s(corridor(1.2, 1.8));
  WallFollower wf;
  PlannerState st;
  for (int k = 0; k <= static_cast<int>(wf.params().stuck_window / 0.025) + 40; ++k) wf.update(0.025 * k, s.view, st);
  EXPECT_EQ(wf.debug().stuck_events, 1);
  EXPECT_EQ(wf.debug().status_mode, PlannerStatus::kStuckRecovery);
  EXPECT_NE(wf.debug().reason.find("stuck"), std::string::npos);
}

// Stuck facing what stopped it (a desk's end 1 m ahead, open behind): the recovery flies its
// escape heading; it ended on its first step while it looked for clearance along the vehicle's
// heading, where the desk is (office right: recoveries every 15 s for a minute, no escape).
TEST(RealFloors, StuckFacingAnObstacleTheRecoveryFliesItsEscape) {
  const std::vector<Segment> desk = {{{1.0, -0.8}, {1.0, 0.8}}, {{1.0, 0.8}, {3.0, 0.8}}, {{1.0, -0.8}, {3.0, -0.8}}};
  SyntheticScan s(desk);
  WallFollowParams p;
  p.side = Side::kRight;
  WallFollower wf(p);
  PlannerState st;
  const int trigger = static_cast<int>(p.stuck_window / 0.025) + 40;
  for (int k = 0; k <= trigger; ++k) wf.update(0.025 * k, s.view, st);
  ASSERT_EQ(wf.debug().stuck_events, 1);
  EXPECT_LT(wf.debug().front_clearance, p.stop_distance + 0.3) << "the desk is in the way ahead";
  for (int k = trigger + 1; k <= trigger + 80; ++k) {
    wf.update(0.025 * k, s.view, st);
    ASSERT_EQ(wf.debug().status_mode, PlannerStatus::kStuckRecovery) << "escape ended after " << k - trigger << " steps";
  }
  EXPECT_GT(wf.debug().escape_clearance, p.stop_distance + 0.3);
}

// ---- Real floors: junctions in narrow passages, the stall escape ----
namespace {
double segmentDistance(const Eigen::Vector2d& q, const Segment& s) {
  const Eigen::Vector2d e = s.b - s.a;
  const double u = std::max(0.0, std::min(1.0, (q - s.a).dot(e) / e.squaredNorm()));
  return (q - s.a - u * e).norm();
}
struct KinematicRun {
  Eigen::Vector2d p;
  double yaw = 0.0, min_clearance = std::numeric_limits<double>::infinity();
  double y_min = std::numeric_limits<double>::infinity();  // [m] lowest y of the path
  double x_max = -std::numeric_limits<double>::infinity();  // [m] farthest x of the path
};
// The vehicle follows the reference velocity and yaw exactly (kinematic) for `steps` scans.
KinematicRun flyKinematic(const std::vector<Segment>& world, WallFollowParams params, Eigen::Vector2d p, double yaw,
                          int steps) {
  WallFollower wf(params);
  const double dt = 0.025;
  KinematicRun run;
  Eigen::Vector2d v = Eigen::Vector2d::Zero();
  for (int k = 0; k < steps; ++k) {
    PlannerState st;
    st.position = {p.x(), p.y(), 1.5};
    st.yaw = yaw;
    st.velocity = {v.x(), v.y(), 0.0};
    SyntheticScan s(inBody(world, p, yaw));
    const PlannerReference r = wf.update(dt * k, s.view, st);
    EXPECT_TRUE(finiteRef(r));
    v = r.velocity.head<2>();
    p += dt * v;
    yaw = r.yaw;
    if (std::getenv("KDEBUG") && k % 10 == 0)
      std::printf("k %d p (%.2f %.2f) yaw %.2f %s front %.2f side %.2f..%.2f other %.2f..%.2f stalled %d v (%.2f %.2f)\n", k,
                  p.x(), p.y(), yaw, toString(wf.debug().status_mode), wf.debug().front_clearance,
                  wf.debug().side_opening.first, wf.debug().side_opening.end, wf.debug().other_opening.first,
                  wf.debug().other_opening.end, wf.debug().stalled, v.x(), v.y());
    for (const auto& seg : world) run.min_clearance = std::min(run.min_clearance, segmentDistance(p, seg));
    run.y_min = std::min(run.y_min, p.y());
    run.x_max = std::max(run.x_max, p.x());
  }
  run.p = p;
  run.yaw = yaw;
  return run;
}
// A 1.6 m corridor along +x (y = -0.8 .. 0.8) ending at x = 2.6; at its end a 1.6 m branch
// goes north (x = 1.0 .. 2.6): an L junction, the left wall ends before the wall ahead.
std::vector<Segment> lJunction() {
  return {{{-12.0, 0.8}, {1.0, 0.8}}, {{1.0, 0.8}, {1.0, 12.0}}, {{-12.0, -0.8}, {2.6, -0.8}},
          {{2.6, -0.8}, {2.6, 12.0}}};
}
}  // namespace

TEST(RealFloors, SideOpeningProbe) {
  // From (0, 0) in the L junction's corridor, 1.0 m before the branch: the left side opens
  // from x = 1.0 + 0.48 (the corner kept at the radius) to the wall ahead less the radius.
  const auto pts = points(SyntheticScan(lJunction()));
  const SideOpening left = sideOpening(pts, 1.0, 0.48, 2.6 - 0.48, 1.5);
  ASSERT_TRUE(left.found());
  EXPECT_NEAR(left.first, 1.5, 0.1);
  EXPECT_NEAR(left.end, 2.1, 0.1);
  EXPECT_NEAR(left.turnAt(), 1.8, 0.1);
  EXPECT_FALSE(sideOpening(pts, -1.0, 0.48, 2.6 - 0.48, 1.5).found()) << "the right wall runs into the wall ahead";
  // A side door: 0.8 m (closed by the gap closing) is no opening, 1.2 m is.
  for (const double w : {0.8, 1.2}) {
    const std::vector<Segment> door = {{{-12.0, 0.8}, {1.5 - 0.5 * w, 0.8}}, {{1.5 + 0.5 * w, 0.8}, {12.0, 0.8}},
                                       {{-12.0, -0.8}, {12.0, -0.8}}, {{-12.0, 4.0}, {12.0, 4.0}}};
    const auto raw = points(SyntheticScan(door));
    std::vector<Eigen::Vector2d> closed = raw;
    closeNarrowGaps(raw, 0.96, 4.0, 0.05, closed);
    EXPECT_EQ(sideOpening(closed, 1.0, 0.48, 3.0, 1.5).found(), w > 0.96) << w;
  }
}

TEST(RealFloors, JunctionTurnsIntoTheOpening) {
  // Following the left wall into the L junction: the left-hand rule takes the branch (the left
  // wall ends before the wall ahead). Following the right wall: a concave corner, the turn
  // waits for the branch to be abeam. Without the junction rule both turn 2 m early.
  for (const Side side : {Side::kLeft, Side::kRight}) {
    WallFollowParams p;
    p.side = side;
    const KinematicRun on = flyKinematic(lJunction(), p, {-6.0, 0.0}, 0.0, 1000);
    EXPECT_GT(on.p.y(), 3.0) << (side == Side::kLeft ? "left" : "right") << ": not into the branch, at ("
                             << on.p.x() << ", " << on.p.y() << ")";
    EXPECT_NEAR(on.yaw, 0.5 * M_PI, 0.3);
    EXPECT_GE(on.min_clearance, p.body_radius + 0.02);
    if (side == Side::kLeft) {
      p.junction_turns = false;  // the wall ahead first: turned right, back down the corridor
      const KinematicRun off = flyKinematic(lJunction(), p, {-6.0, 0.0}, 0.0, 1000);
      EXPECT_LT(off.p.y(), 1.0) << "without the junction rule it took the branch too";
    }
  }
}

TEST(RealFloors, SearchMeetsAWallAcrossAndTurnsAwayFromTheSide) {
  // The hall's start for a right follower: the north wall 1.5 m on the left, nothing on the
  // right within the laser's fit range, the east wall ahead. Met from the search, the east wall
  // (seen on the right's front, across the way) is a corner: turned left, north, then west along
  // the north wall, the walls on the right. (The junction rule took it for a followed wall that
  // ends and turned right into the open hall, the walls on the left.)
  const std::vector<Segment> room = {{{-10.0, 1.5}, {6.0, 1.5}}, {{6.0, 1.5}, {6.0, -12.0}},
                                     {{6.0, -12.0}, {-10.0, -12.0}}, {{-10.0, -12.0}, {-10.0, 1.5}}};
  WallFollowParams p;
  p.side = Side::kRight;
  const KinematicRun run = flyKinematic(room, p, {0.0, 0.0}, 0.0, 500);  // 12.5 s: before out-and-back is "stuck"
  EXPECT_GT(run.y_min, -1.5) << "turned into the open, ended at (" << run.p.x() << ", " << run.p.y() << ")";
  EXPECT_LT(run.p.x(), 3.0) << "not back west along the north wall";
  EXPECT_NEAR(std::abs(std::remainder(run.yaw, 2.0 * M_PI)), M_PI, 0.3);
  EXPECT_GE(run.min_clearance, p.body_radius + 0.02);
}

TEST(RealFloors, JunctionTurnNotAtTheFarEndOfTheOpening) {
  // corridor_loop's corner: a 3 m corridor along +x, the followed (left) wall ends at x = 0 and
  // the branch goes north between x = 0 and the outer wall at x = 3. The wall ahead comes within
  // turn_distance only when the vehicle is already past the wall's end (the probe's start is
  // abeam): the turn comes at the travel fixed then, not when the far end of the opening is
  // reached (it went on to 0.9 m from the outer wall).
  const std::vector<Segment> corner = {{{-12.0, 1.2}, {0.0, 1.2}}, {{0.0, 1.2}, {0.0, 14.0}},
                                       {{3.0, -1.8}, {3.0, 14.0}}, {{-12.0, -1.8}, {3.0, -1.8}}};
  WallFollowParams p;
  const KinematicRun run = flyKinematic(corner, p, {-6.0, 0.0}, 0.0, 1000);
  EXPECT_GT(run.p.y(), 4.0) << "not into the branch, at (" << run.p.x() << ", " << run.p.y() << ")";
  EXPECT_LT(run.x_max, 1.9) << "turned next to the wall ahead";
  EXPECT_GE(run.min_clearance, 0.9);
}

TEST(RealFloors, ARowOfPillarsIsNoFollowedWall) {
  // Searching (a right follower with no wall yet), two 0.6 m pillars 4.4 m apart on the right:
  // the side line fitted through their faces is 5 m long but no wall (its longest run of
  // inliers is a pillar's face). When they are out of view the planner still searches: it did
  // not take them for a followed wall that ended (then it turned toward the side, lost).
  auto pillar = [](double x, double y) {
    const double h = 0.3;
    return std::vector<Segment>{{{x - h, y - h}, {x + h, y - h}}, {{x + h, y - h}, {x + h, y + h}},
                                {{x + h, y + h}, {x - h, y + h}}, {{x - h, y + h}, {x - h, y - h}}};
  };
  std::vector<Segment> row = pillar(-2.2, -2.6);
  for (const auto& seg : pillar(2.2, -2.6)) row.push_back(seg);
  row.push_back({{20.0, -10.0}, {20.0, 10.0}});  // a wall far ahead
  WallFollowParams p;
  p.side = Side::kRight;
  WallFollower wf(p);
  PlannerState st;
  st.velocity = {0.5, 0.0, 0.0};
  const SyntheticScan pillars(row);
  for (int k = 0; k < 8; ++k) wf.update(0.025 * k, pillars.view, st);
  ASSERT_TRUE(wf.debug().side_line.valid);
  EXPECT_GT((wf.debug().side_line.last - wf.debug().side_line.first).norm(), 3.0) << "the line through both";
  const SyntheticScan open({{{20.0, -10.0}, {20.0, 10.0}}});
  for (int k = 8; k < 16; ++k) wf.update(0.025 * k, open.view, st);
  EXPECT_EQ(wf.debug().status_mode, PlannerStatus::kSearch) << toString(wf.debug().status_mode);
}

TEST(RealFloors, StallEscapeFromLocalMinimum) {
  // A 2.4 m corridor (y = -1.2 .. 1.2) narrows to 1.6 m (y = -0.4 .. 1.2) at a cabinet from
  // x = 1.0; the vehicle comes along the centre line, the cabinet's end ahead inside the
  // frontal corridor: the field stops it there (a local minimum). freeDirection finds the way
  // in (to the left of the heading); the kinematic run gets through with the stall escape
  // and stays in front of the cabinet without it.
  const std::vector<Segment> world = {{{-12.0, 1.2}, {12.0, 1.2}}, {{-12.0, -1.2}, {12.0, -1.2}},
                                      {{1.0, -1.2}, {1.0, -0.4}}, {{1.0, -0.4}, {8.0, -0.4}},
                                      {{8.0, -0.4}, {8.0, -1.2}}};
  const auto pts = points(SyntheticScan(inBody(world, {0.1, 0.0}, 0.0)));
  const double dir = freeDirection(pts, 0.0, -1.0, 0.48, 1.2, 120.0 * kDeg);
  ASSERT_TRUE(std::isfinite(dir));
  EXPECT_GT(dir, 5.0 * kDeg) << "the free way in is to the left of the heading";
  EXPECT_FALSE(std::isfinite(freeDirection(pts, 0.0, -1.0, 0.48, 1.2, 0.0))) << "straight on is blocked";
  WallFollowParams p;
  p.side = Side::kRight;
  const KinematicRun on = flyKinematic(world, p, {-4.0, 0.0}, 0.0, 1200);
  EXPECT_GT(on.p.x(), 4.0) << "stalled in front of the cabinet at (" << on.p.x() << ", " << on.p.y() << ")";
  EXPECT_GE(on.min_clearance, p.body_radius + 0.02);
  p.stall_escape = false;
  p.stuck_recovery = false;
  const KinematicRun off = flyKinematic(world, p, {-4.0, 0.0}, 0.0, 1200);
  EXPECT_LT(off.p.x(), 1.0) << "without the stall escape it got in too";
}

TEST(RealFloors, OwnMotionBrakedBeforeContact) {
  // The vehicle drifts toward the wall 0.7 m on its left at 0.6 m/s (the filter and the vehicle
  // lag a reversed command): the published velocity and the lead have no component toward it.
  SyntheticScan s({{{-10.0, 0.7}, {10.0, 0.7}}, {{-10.0, -3.0}, {10.0, -3.0}}});
  WallFollower wf;
  PlannerState st;
  st.velocity = {0.0, 0.6, 0.0};
  const PlannerReference r = wf.update(0.0, s.view, st);
  EXPECT_LE(r.velocity.y(), 1e-9);
  EXPECT_LE(r.position.y(), 1e-9);
  EXPECT_TRUE(wf.debug().clearance_limited);
  // Drifting along the wall instead is left alone.
  WallFollower wf2;
  st.velocity = {0.6, 0.0, 0.0};
  wf2.update(0.0, s.view, st);
  EXPECT_FALSE(wf2.debug().clearance_limited);
}

TEST(RealFloors, OwnMotionBrakedTowardTheThreatTheWayOnKept) {
  // A 1.36 m passage (0.2 m of slack each side of the 0.48 m radius), the vehicle moving on at
  // 0.7 m/s and drifting toward the left wall at 0.3 m/s: the reference brakes the drift (no
  // velocity or lead toward the wall) and keeps the way on. (Braking along the motion instead
  // took the forward reference away with the drift and gave it a kick toward the other wall:
  // the vehicle wove from wall to wall in passages.)
  SyntheticScan s(corridor(0.68, 0.68));
  WallFollower wf;
  PlannerState st;
  st.velocity = {0.7, 0.3, 0.0};
  PlannerReference r;
  for (int k = 0; k < 40; ++k) {
    st.position.x() = 0.0;  // the scan stays the same: the vehicle stays where the walls are
    r = wf.update(0.025 * k, s.view, st);
  }
  EXPECT_TRUE(wf.debug().clearance_limited);
  EXPECT_LE(r.velocity.y(), 1e-9);
  EXPECT_LE(r.position.y(), 1e-9);
  EXPECT_GT(r.velocity.x(), 0.3);
  EXPECT_NEAR(r.velocity.y(), 0.0, 0.05);  // no kick toward the right wall either
}

TEST(RealFloors, BlindSectorRemembersWhatWasSeen) {
  // A post 0.9 m ahead is seen; the vehicle turns round (180 deg), so the post is behind it, in
  // the 270 deg laser's blind rear sector, and backs toward it at 0.8 m/s. With the memory the
  // command is braked before it (nothing of the post is in the scan); without it, not.
  auto post = [](double cx) {
    std::vector<Segment> segs;
    for (int k = 0; k < 8; ++k) {
      const double a = k * M_PI / 4.0, b = (k + 1) * M_PI / 4.0;
      segs.push_back({{cx + 0.05 * std::cos(a), 0.05 * std::sin(a)}, {cx + 0.05 * std::cos(b), 0.05 * std::sin(b)}});
    }
    return segs;
  };
  auto walls = corridor(3.0, 3.0);  // far side walls: the scan is never empty
  auto ahead = walls, none = walls;
  for (const auto& sg : post(0.9)) ahead.push_back(sg);
  SyntheticScan seen(ahead), behind(none);
  for (double memory : {2.0, 0.0}) {
    WallFollowParams p;
    p.blind_memory_s = memory;
    WallFollower wf(p);
    PlannerState st;
    wf.update(0.0, seen.view, st);  // the post at (0.9, 0) in the world
    st.yaw = M_PI;                  // turned round: the post is now at the body's (-0.9, 0)
    st.velocity = {0.8, 0.0, 0.0};  // world +x: backing toward it
    wf.update(0.2, behind.view, st);
    if (memory > 0.0) {
      EXPECT_GT(wf.debug().remembered, 0u);
      EXPECT_TRUE(wf.debug().clearance_limited);
    } else {
      EXPECT_EQ(wf.debug().remembered, 0u);
      EXPECT_FALSE(wf.debug().clearance_limited);  // blind: nothing in the way as far as it knows
    }
    // A remembered point in view again is not added twice: facing it, the scan has it.
    if (memory > 0.0) {
      st.yaw = 0.0;
      st.velocity.setZero();
      wf.update(0.4, seen.view, st);
      EXPECT_EQ(wf.debug().remembered, 0u);
      wf.update(2.7, behind.view, st);  // older than the memory: forgotten
      EXPECT_EQ(wf.debug().remembered, 0u);
    }
  }
}

TEST(RealFloors, InsideTheRadiusAlongIsAdmissibleCloserIsNot) {
  // 0.45 m from a wall (inside the 0.48 m radius): moving along it keeps the clearance one has
  // and is admissible; any approach, and toward it, is not; away is.
  SyntheticScan s({{{-10.0, 0.45}, {10.0, 0.45}}});
  const auto pts = points(s);
  ClearanceParams c;
  c.radius = 0.48;
  EXPECT_TRUE(velocityAdmissible({0.6, 0.0}, pts, c));
  EXPECT_FALSE(velocityAdmissible({0.6, 0.1}, pts, c));
  EXPECT_FALSE(velocityAdmissible({0.0, 0.2}, pts, c));
  EXPECT_TRUE(velocityAdmissible({0.3, -0.2}, pts, c));
  Eigen::Vector2d threat;
  ASSERT_TRUE(velocityThreat({0.6, 0.1}, pts, c, &threat));
  EXPECT_NEAR(threat.y(), 0.45, 0.01);  // the nearest point it would come closer to: abeam
  EXPECT_LT(std::abs(threat.x()), 0.2);
}
