#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <limits>
#include <vector>

#include "uav_indoor_nav/common/frames.h"
#include "uav_indoor_nav/controller/closed_loop.h"
#include "uav_indoor_nav/controller/outer_loop_controller.h"

using namespace uav_indoor_nav;
using namespace uav_indoor_nav::controller;

namespace {
std::vector<std::complex<double>> sortedPoles(const Eigen::MatrixXd& a) {
  const Eigen::VectorXcd ev = a.eigenvalues();
  std::vector<std::complex<double>> s(ev.data(), ev.data() + ev.size());
  std::sort(s.begin(), s.end(), [](auto x, auto y) {
    return x.real() != y.real() ? x.real() < y.real() : x.imag() < y.imag();
  });
  return s;
}
void expectPoles(const Eigen::MatrixXd& a, std::vector<std::complex<double>> want, double tol) {
  std::sort(want.begin(), want.end(), [](auto x, auto y) {
    return x.real() != y.real() ? x.real() < y.real() : x.imag() < y.imag();
  });
  const auto got = sortedPoles(a);
  ASSERT_EQ(got.size(), want.size());
  for (size_t i = 0; i < got.size(); ++i) {
    EXPECT_NEAR(got[i].real(), want[i].real(), tol) << "pole " << i;
    EXPECT_NEAR(got[i].imag(), want[i].imag(), tol) << "pole " << i;
  }
}

struct Trace {
  std::vector<double> t;
  std::vector<VehicleState> s;
};

/// Closes the loop on the full model (1 ms physics, controller at 50 Hz with ZOH, as the
/// simulator does), the reference a function of time.
Trace fly(const OuterLoopController& c, const VehicleState& start, double duration, const ReferenceFunction& ref) {
  Trace tr;
  for (const ClosedLoopSample& k : simulateClosedLoop(c, start, duration, ref)) {
    EXPECT_TRUE(k.input_valid) << k.t;
    tr.t.push_back(k.t);
    tr.s.push_back(k.state);
  }
  return tr;
}
}  // namespace

TEST(DesignLoops, TableIGainsGiveThePaperPoles) {
  const OuterLoopController c;
  EXPECT_NEAR(c.k3(), 5.3275, 5e-3);
  expectPoles(c.horizontalDesignLoop().closedLoop(), {-1.280, -1.273}, 1e-2);
  expectPoles(c.heaveDesignLoop().closedLoop(), {{-0.660, 0.494}, {-0.660, -0.494}}, 1e-2);
  expectPoles(c.yawDesignLoop().closedLoop(), {-1.667}, 1e-2);
  expectPoles(c.horizontalFullModelLoop().closedLoop(),
              {{-4.33, 15.76}, {-4.33, -15.76}, -16.21, {-1.03, 2.43}, {-1.03, -2.43}, -0.85}, 1e-2);
}

TEST(DesignLoops, FlippedSignIsUnstable) {
  // The signs matter: the same gains on the other sign convention give an unstable loop.
  ControllerParams p;
  p.gains.f1 = -p.gains.f1;
  p.gains.f2 = -p.gains.f2;
  const Eigen::VectorXcd ev = OuterLoopController(p).horizontalDesignLoop().closedLoop().eigenvalues();
  EXPECT_GT(ev.real().maxCoeff(), 0.0);
}

class PositionStep : public ::testing::TestWithParam<std::tuple<double, double>> {};

TEST_P(PositionStep, FullModelSettlesWithin5cmIn5sWithoutOvershoot) {
  // 1 m step in a world direction (ENU bearing), vehicle heading 'yaw' (ENU).
  const double bearing = std::get<0>(GetParam()), yaw = std::get<1>(GetParam());
  const OuterLoopController c;
  VehicleState start;
  start.position = {2.0, -1.0, 1.5};
  start.yaw = yaw;
  ReferenceState r = ReferenceState::holdAt(start);
  const Eigen::Vector3d dir(std::cos(bearing), std::sin(bearing), 0.0);
  r.position += dir;
  const Trace tr = fly(c, start, 8.0, [&](double) { return r; });
  double overshoot = -1.0, worst_after_5s = 0.0, settle = 0.0;
  for (size_t i = 0; i < tr.t.size(); ++i) {
    const Eigen::Vector3d e = tr.s[i].position - r.position;
    overshoot = std::max(overshoot, e.dot(dir));  // past the target along the step
    if (tr.t[i] >= 5.0) worst_after_5s = std::max(worst_after_5s, e.head<2>().norm());
    if (e.head<2>().norm() > 0.05) settle = tr.t[i] + 0.02;
    EXPECT_NEAR(tr.s[i].position.z(), 1.5, 1e-9);
    EXPECT_NEAR(frames::wrapAngle(tr.s[i].yaw - yaw), 0.0, 1e-9);
  }
  EXPECT_LT(overshoot, 0.05);
  EXPECT_LT(worst_after_5s, 0.05);
  std::printf("[ figures  ] 1 m step, bearing %.2f, yaw %.2f: settled (5 cm) at %.2f s, overshoot %.1f mm, "
              "worst error after 5 s %.1f mm\n", bearing, yaw, settle, overshoot * 1e3, worst_after_5s * 1e3);
}

INSTANTIATE_TEST_SUITE_P(Headings, PositionStep,
                         ::testing::Values(std::make_tuple(0.0, 0.0), std::make_tuple(M_PI_2, 0.0),
                                           std::make_tuple(0.0, 0.6), std::make_tuple(2.5, -2.0),
                                           std::make_tuple(-M_PI_2, M_PI)));

TEST(YawStep, NinetyDegreesWithin4s) {
  const OuterLoopController c;
  for (double sign : {1.0, -1.0}) {
    VehicleState start;
    start.position = {0.0, 0.0, 1.5};
    start.yaw = 0.3;
    ReferenceState r = ReferenceState::holdAt(start);
    r.yaw = frames::wrapAngle(start.yaw + sign * M_PI_2);
    const Trace tr = fly(c, start, 6.0, [&](double) { return r; });
    double settle = 0.0;
    for (size_t i = 0; i < tr.t.size(); ++i) {
      const double e = frames::wrapAngle(tr.s[i].yaw - r.yaw);
      EXPECT_LT(sign * e, 1e-6) << "overshoot at " << tr.t[i];  // first-order: no overshoot
      if (tr.t[i] >= 4.0) {
        EXPECT_LT(std::abs(e), 2.0 * M_PI / 180.0) << tr.t[i];
      }
      if (std::abs(e) > 2.0 * M_PI / 180.0) settle = tr.t[i] + 0.02;
      EXPECT_LT(tr.s[i].position.head<2>().norm(), 1e-9);
    }
    std::printf("[ figures  ] 90 deg yaw step (%+.0f): within 2 deg at %.2f s\n", sign, settle);
  }
}

TEST(YawStep, WrapsTheShortWay) {
  const OuterLoopController c;
  VehicleState s;
  s.yaw = frames::wrapAngle(M_PI - 0.1);
  ReferenceState r = ReferenceState::holdAt(s);
  r.yaw = frames::wrapAngle(-M_PI + 0.1);  // 0.2 rad counter-clockwise across +-pi
  const ControlOutput out = c.compute(s, r);
  // Counter-clockwise (ENU) is anticlockwise = negative pedal; magnitude F5 * 0.2.
  EXPECT_NEAR(out.u.ped, -0.4943 * 0.2, 1e-9);
}

TEST(HeightStep, ClimbsOneMetreWithLittleOvershoot) {
  const OuterLoopController c;
  VehicleState start;
  start.position = {0.0, 0.0, 1.0};
  ReferenceState r = ReferenceState::holdAt(start);
  r.position.z() = 2.0;
  const Trace tr = fly(c, start, 12.0, [&](double) { return r; });
  double peak = 0.0;
  for (size_t i = 0; i < tr.t.size(); ++i) {
    peak = std::max(peak, tr.s[i].position.z());
    if (tr.t[i] >= 10.0) {
      EXPECT_NEAR(tr.s[i].position.z(), 2.0, 0.05) << tr.t[i];
    }
  }
  std::printf("[ figures  ] 1 m height step: peak %.3f m\n", peak);
  EXPECT_GT(tr.s[50].velocity.z(), 0.0);  // climbs (up positive)
  EXPECT_LT(peak, 2.05);                   // zeta ~ 0.8: ~1.5 % overshoot
}

namespace {
/// Worst tracking error over the last 5 s of a 15 s ramp: horizontal, height, yaw.
struct RampErrors {
  double horizontal = 0.0, height = 0.0, yaw = 0.0;
};
RampErrors flyRamp(bool feed_forward) {
  ControllerParams p;
  p.feed_forward = feed_forward;
  const OuterLoopController c(p);
  VehicleState start;
  start.position = {0.0, 0.0, 1.0};
  start.yaw = 0.2;
  const Eigen::Vector3d v(0.4, -0.3, 0.2);
  const double yaw_rate = 0.25;
  auto ref = [&](double t) {
    ReferenceState r;
    r.position = start.position + v * t;
    r.velocity = v;
    r.yaw = frames::wrapAngle(start.yaw + yaw_rate * t);
    r.yaw_rate = yaw_rate;
    return r;
  };
  const Trace tr = fly(c, start, 15.0, ref);
  RampErrors e;
  for (size_t i = 0; i < tr.t.size(); ++i) {
    if (tr.t[i] < 10.0) continue;
    const ReferenceState r = ref(tr.t[i]);
    e.horizontal = std::max(e.horizontal, (tr.s[i].position - r.position).head<2>().norm());
    e.height = std::max(e.height, std::abs(tr.s[i].position.z() - r.position.z()));
    e.yaw = std::max(e.yaw, std::abs(frames::wrapAngle(tr.s[i].yaw - r.yaw)));
  }
  return e;
}
}  // namespace

TEST(FeedForward, TracksARampWithSmallError) {
  // Climbing, turning ramp while flying 0.5 m/s: with the H3/H4/H5 inverses the loops only see
  // the model mismatch (H1's lag, the turning heading frame); without them the type-1 loops
  // lag by v*p/(k F) (about 0.05 m horizontally, 0.9 m in height, 0.15 rad in yaw).
  const RampErrors with = flyRamp(true), without = flyRamp(false);
  std::printf("[ figures  ] ramp error with / without feed-forward: horizontal %.4f / %.4f m, height %.4f / "
              "%.4f m, yaw %.5f / %.4f rad\n", with.horizontal, without.horizontal, with.height, without.height,
              with.yaw, without.yaw);
  EXPECT_LT(with.horizontal, 0.01);
  EXPECT_LT(with.height, 0.01);
  EXPECT_LT(with.yaw, 1e-3);
  EXPECT_GT(without.horizontal, 5.0 * with.horizontal);
  EXPECT_GT(without.height, 0.5);
  EXPECT_GT(without.yaw, 0.1);
}

TEST(FeedForward, IsTheInverseOfTheDesignModels) {
  const OuterLoopController c;
  VehicleState s;
  s.yaw = M_PI_2;  // facing north (ENU +y): forward = north
  ReferenceState r = ReferenceState::holdAt(s);
  r.velocity = {0.0, 1.0, 0.5};       // north 1 m/s, climbing 0.5 m/s
  r.acceleration = {0.0, 0.2, 0.1};
  r.yaw_rate = 0.5;                   // counter-clockwise
  s.velocity = r.velocity;            // on the reference: only the feed-forward acts
  const ControlOutput out = c.compute(s, r);
  EXPECT_NEAR(out.u.lon, (0.2 + 0.09508 * 1.0) / c.k3(), 1e-12);
  EXPECT_NEAR(out.u.lat, 0.0, 1e-12);
  EXPECT_NEAR(out.u.col, (0.1 + 2.32 * 0.5) / 13.35, 1e-12);
  EXPECT_NEAR(out.u.ped, -0.5 / 3.372, 1e-12);
}

TEST(Signs, StickSenseInTheHeadingFrame) {
  const OuterLoopController c;
  VehicleState s;
  s.position = {0.0, 0.0, 1.5};
  s.yaw = 0.0;  // facing east (ENU +x)
  ReferenceState r = ReferenceState::holdAt(s);
  r.position = {1.0, 0.0, 1.5};  // target ahead: pitch forward
  EXPECT_GT(c.compute(s, r).u.lon, 0.0);
  r.position = {0.0, -1.0, 1.5};  // target to the right (south when facing east): roll right
  ControlOutput o = c.compute(s, r);
  EXPECT_GT(o.u.lat, 0.0);
  EXPECT_NEAR(o.u.lon, 0.0, 1e-12);
  r.position = {0.0, 0.0, 2.5};  // target above: climb
  EXPECT_GT(c.compute(s, r).u.col, 0.0);
  r = ReferenceState::holdAt(s);
  r.yaw = -0.5;  // clockwise of the heading: yaw right
  EXPECT_GT(c.compute(s, r).u.ped, 0.0);
}

TEST(Robustness, NonFiniteInputsGiveFiniteNeutralSticks) {
  const OuterLoopController c;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  VehicleState s;
  s.position = {1.0, 2.0, 1.5};
  ReferenceState r = ReferenceState::holdAt(s);
  r.position.x() += 1.0;
  r.position.z() += 0.5;

  VehicleState bad = s;
  bad.position.x() = nan;
  ControlOutput o = c.compute(bad, r);
  EXPECT_FALSE(o.state_finite);
  EXPECT_TRUE(o.u.valid());
  EXPECT_EQ(o.u.lon, 0.0);
  EXPECT_EQ(o.u.lat, 0.0);
  EXPECT_GT(o.u.col, 0.0);  // height channel unaffected

  bad = s;
  bad.yaw = std::numeric_limits<double>::infinity();
  o = c.compute(bad, r);
  EXPECT_TRUE(o.u.valid());
  EXPECT_EQ(o.u.ped, 0.0);
  EXPECT_EQ(o.u.lon, 0.0);

  ReferenceState rbad = r;
  rbad.acceleration.z() = nan;
  rbad.yaw_rate = nan;
  o = c.compute(s, rbad);
  EXPECT_FALSE(o.reference_finite);
  EXPECT_TRUE(o.u.valid());
  EXPECT_EQ(o.u.col, 0.0);
  EXPECT_EQ(o.u.ped, 0.0);
  EXPECT_NE(o.u.lon, 0.0);

  bad.position.setConstant(nan);
  bad.velocity.setConstant(nan);
  bad.yaw = nan;
  o = c.compute(bad, rbad);
  EXPECT_TRUE(o.u.valid());
}

TEST(Robustness, SaturatesToTheLimits) {
  ControllerParams p;
  p.limit_lon = 0.3;
  const OuterLoopController c(p);
  VehicleState s;
  ReferenceState r = ReferenceState::holdAt(s);
  r.position = {100.0, 0.0, -100.0};
  r.yaw = 3.0;
  const ControlOutput o = c.compute(s, r);
  EXPECT_TRUE(o.saturated);
  EXPECT_DOUBLE_EQ(o.u.lon, 0.3);
  EXPECT_DOUBLE_EQ(o.u.col, -1.0);
  EXPECT_GT(o.unsaturated.lon, 30.0);
  EXPECT_LE(std::abs(o.u.ped), 1.0);
}
