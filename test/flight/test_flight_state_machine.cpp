// Flight state machine and health monitor (ROS-free): every transition, every refused request.
#include <gtest/gtest.h>

#include <cmath>

#include "uav_indoor_nav/flight/flight_state_machine.h"
#include "uav_indoor_nav/flight/health_monitor.h"

using namespace uav_indoor_nav;
using namespace uav_indoor_nav::flight;

namespace {

controller::VehicleState at(double z, double vz = 0.0) {
  controller::VehicleState s;
  s.position = Eigen::Vector3d(1.0, 2.0, z);
  s.velocity = Eigen::Vector3d(0.0, 0.0, vz);
  s.yaw = 0.3;
  return s;
}

// The observable output of the machine: state, reference, sticks.
struct Snapshot {
  FlightMode mode;
  std::string reason;
  controller::ReferenceState ref;
  model::StickInput u;
};
Snapshot snap(const FlightStateMachine& m, double now) {
  const model::StickInput ctrl{0.1, 0.2, 0.3, 0.4};
  return {m.mode(), m.reason(), m.reference(now, nullptr), m.sticks(ctrl, nullptr)};
}
void expectUnchanged(const Snapshot& a, const Snapshot& b) {
  EXPECT_EQ(a.mode, b.mode);
  EXPECT_EQ(a.reason, b.reason);
  EXPECT_TRUE(a.ref.position.isApprox(b.ref.position) || (a.ref.position - b.ref.position).norm() < 1e-12);
  EXPECT_EQ(a.u.lat, b.u.lat);
  EXPECT_EQ(a.u.col, b.u.col);
}

// Expects `c` to be refused with a reason containing `why`, and nothing to change.
void expectRefusedAt(FlightStateMachine& m, Command c, double now, double stamp, const std::string& why,
                     double height = NAN) {
  const Snapshot before = snap(m, now);
  const Decision d = m.request(c, now, stamp, height);
  EXPECT_FALSE(d.accepted) << toString(c);
  EXPECT_NE(d.reason.find(why), std::string::npos) << "reason: " << d.reason;
  expectUnchanged(before, snap(m, now));
}
void expectRefused(FlightStateMachine& m, Command c, double now, const std::string& why, double height = NAN) {
  expectRefusedAt(m, c, now, now, why, height);
}

// Flies take-off on a perfect follower of the reference until hovering; returns the time.
double flyTakeoff(FlightStateMachine& m, double t) {
  for (int i = 0; i < 5000 && m.mode() == FlightMode::kTakingOff; ++i) {
    t += 0.02;
    const auto r = m.reference(t, nullptr);
    m.update(t, at(r.position.z(), r.velocity.z()), true);  // (still on the floor while spooling up)
  }
  return t;
}

}  // namespace

TEST(FlightStateMachine, WholeFlight) {
  FlightStateMachine m;
  EXPECT_EQ(m.mode(), FlightMode::kDisarmed);
  m.update(0.0, at(0.0), true);
  // Disarmed: idle sticks whatever the controller says.
  EXPECT_EQ(m.sticks({0.5, 0.5, 0.5, 0.5}, nullptr).col, -1.0);
  ASSERT_TRUE(m.request(Command::kArm, 1.0, 1.0).accepted);
  EXPECT_EQ(m.mode(), FlightMode::kArmed);
  EXPECT_EQ(m.sticks({0.5, 0.5, 0.5, 0.5}, nullptr).col, -1.0);  // armed, idle
  ASSERT_TRUE(m.request(Command::kTakeoff, 2.0, 2.0).accepted);
  EXPECT_EQ(m.mode(), FlightMode::kTakingOff);
  // Spool-up: rotors turning, held on the floor (open loop), until the estimate is still.
  EXPECT_EQ(m.stickSource(false), StickSource::kOpenLoop);
  EXPECT_EQ(m.sticks({0.5, 0.5, 0.5, 0.5}, nullptr).col, m.config().spoolup_col);
  EXPECT_EQ(m.sticks({0.5, 0.5, 0.5, 0.5}, nullptr).lat, 0.0);
  m.update(2.5, at(-0.2, -0.3), true);  // the estimate sinks (ground effect): no climb yet
  EXPECT_TRUE(m.spoolingUp());
  EXPECT_NEAR(m.reference(2.5, nullptr).position.z(), -0.2, 1e-9);  // holds the estimate
  m.update(3.5, at(-0.2, 0.01), true);  // still, after spoolup_min_s: the climb starts from it
  EXPECT_FALSE(m.spoolingUp());
  EXPECT_EQ(m.sticks({0.5, 0.5, 0.5, 0.5}, nullptr).col, 0.5);  // the controller flies
  // The climb reference is smooth: starts at rest, monotonic, never above the climb speed,
  // never past the target, ends at rest at the target.
  double prev = m.reference(3.5, nullptr).position.z();
  EXPECT_NEAR(prev, -0.2, 1e-9);
  EXPECT_NEAR(m.reference(3.5, nullptr).velocity.z(), 0.0, 1e-9);
  double prev_v = 0.0;
  for (double t = 3.52; t < 20.0; t += 0.02) {
    const auto r = m.reference(t, nullptr);
    EXPECT_GE(r.position.z(), prev - 1e-12);
    EXPECT_LE(r.position.z(), 1.5 + 1e-12);
    EXPECT_LE(r.velocity.z(), m.config().climb_speed_mps + 1e-9);
    EXPECT_LE(std::fabs(r.velocity.z() - prev_v), 0.02 * 0.7) << t;  // bounded acceleration
    EXPECT_NEAR((r.position.z() - prev) / 0.02, 0.5 * (r.velocity.z() + prev_v), 0.01) << t;  // consistent
    prev = r.position.z();
    prev_v = r.velocity.z();
  }
  EXPECT_NEAR(prev, 1.5, 1e-3);
  EXPECT_NEAR(m.reference(3.5 + 30.0, nullptr).velocity.z(), 0.0, 1e-6);
  double t = flyTakeoff(m, 3.5);
  ASSERT_EQ(m.mode(), FlightMode::kHovering);
  EXPECT_EQ(m.reason(), "take-off complete");
  EXPECT_NEAR(m.reference(t, nullptr).position.z(), 1.5, 1e-9);
  EXPECT_NEAR(m.reference(t, nullptr).position.x(), 1.0, 1e-9);  // holds where it took off
  // Mission: the planner's reference passes through.
  ASSERT_TRUE(m.request(Command::kMissionStart, t, t).accepted);
  controller::ReferenceState planner;
  planner.position = Eigen::Vector3d(5.0, 6.0, 1.5);
  EXPECT_NEAR(m.reference(t, &planner).position.x(), 5.0, 1e-12);
  ASSERT_TRUE(m.request(Command::kMissionStop, t, t).accepted);
  EXPECT_EQ(m.mode(), FlightMode::kHovering);
  EXPECT_NEAR(m.reference(t, &planner).position.x(), 1.0, 1e-12);  // planner ignored
  ASSERT_TRUE(m.request(Command::kMissionStart, t, t).accepted);
  // Landing at the set rates, then touchdown when still, low and pressing down.
  ASSERT_TRUE(m.request(Command::kLand, t, t).accepted);
  EXPECT_EQ(m.mode(), FlightMode::kLanding);
  const double t_land = t;
  EXPECT_NEAR(m.reference(t_land + 0.5, nullptr).velocity.z(), -m.config().land_speed_mps, 1e-12);
  // The descent near the floor is the slow rate.
  const double z_land = m.reference(t_land, nullptr).position.z();
  const double slow_z = m.config().ground_height_m + m.config().land_slow_height_m;
  EXPECT_NEAR(m.reference(t_land + (z_land - slow_z) / m.config().land_speed_mps + 0.5, nullptr).velocity.z(),
              -m.config().land_slow_speed_mps, 1e-12);
  double z = 1.5;
  for (int i = 0; i < 3000 && m.mode() == FlightMode::kLanding; ++i) {
    t += 0.02;
    const auto r = m.reference(t, nullptr);
    const double zn = std::max(0.0, r.position.z());  // the floor stops it
    m.update(t, at(zn, (zn - z) / 0.02), true);
    z = zn;
  }
  ASSERT_EQ(m.mode(), FlightMode::kLanded);
  EXPECT_NE(m.reason().find("touchdown"), std::string::npos);
  EXPECT_EQ(m.sticks({0.5, 0.5, 0.5, 0.5}, nullptr).col, -1.0);
  for (int i = 0; i < 100; ++i) m.tick(t += 0.02);
  EXPECT_EQ(m.mode(), FlightMode::kDisarmed);
  EXPECT_EQ(m.reason(), "disarmed after landing");
}

TEST(FlightStateMachine, InvalidRequestsRefusedNothingMoves) {
  FlightStateMachine m;
  expectRefused(m, Command::kArm, 0.0, "no finite estimate");
  m.update(0.0, at(0.0), true);
  expectRefused(m, Command::kTakeoff, 0.5, "disarmed (arm first)");
  expectRefused(m, Command::kMissionStart, 0.5, "take off first");
  expectRefused(m, Command::kMissionStop, 0.5, "no mission");
  expectRefused(m, Command::kLand, 0.5, "not flying");
  expectRefused(m, Command::kDisarm, 0.5, "already disarmed");
  // Stale, future and non-finite stamps.
  expectRefusedAt(m, Command::kArm, 10.0, 8.0, "stale request");
  expectRefusedAt(m, Command::kArm, 10.0, 11.0, "stale request");
  expectRefusedAt(m, Command::kArm, 10.0, NAN, "stale request");
  m.setPreflight(false, "imu: no IMU");
  expectRefused(m, Command::kArm, 1.0, "pre-flight check failed: imu: no IMU");
  m.setPreflight(true, "");
  ASSERT_TRUE(m.request(Command::kArm, 1.0, 1.0).accepted);
  expectRefused(m, Command::kArm, 1.0, "already armed");
  expectRefused(m, Command::kMissionStart, 1.0, "take off first");
  // NaN and out-of-range take-off heights.
  expectRefused(m, Command::kTakeoff, 1.0, "height", INFINITY);
  expectRefused(m, Command::kTakeoff, 1.0, "is not in [0.5, 4]", 10.0);
  expectRefused(m, Command::kTakeoff, 1.0, "is not in", 0.1);
  ASSERT_TRUE(m.request(Command::kTakeoff, 1.0, 1.0, 2.0).accepted);
  // Flying: arm, take off again and disarm are refused.
  expectRefused(m, Command::kArm, 1.5, "already armed");
  expectRefused(m, Command::kTakeoff, 1.5, "not on the ground");
  expectRefused(m, Command::kDisarm, 1.5, "flying (land first)");
  expectRefused(m, Command::kMissionStart, 1.5, "not hovering");
  const double t = flyTakeoff(m, 1.0);
  ASSERT_EQ(m.mode(), FlightMode::kHovering);
  EXPECT_NEAR(m.reference(t, nullptr).position.z(), 2.0, 1e-9);
  expectRefused(m, Command::kDisarm, t, "flying (land first)");
  ASSERT_TRUE(m.request(Command::kMissionStart, t, t).accepted);
  expectRefused(m, Command::kMissionStart, t, "already running");
  ASSERT_TRUE(m.request(Command::kLand, t, t).accepted);
  expectRefused(m, Command::kLand, t, "already landing");
  expectRefused(m, Command::kMissionStart, t, "not hovering");
}

TEST(FlightStateMachine, ManualAlwaysWinsWhileArmedAndBadOutputsNeverPass) {
  FlightStateMachine m;
  m.update(0.0, at(0.0), true);
  const model::StickInput manual{0.2, -0.2, 0.1, 0.0}, bad{NAN, 0.0, 0.0, 0.0}, big{0.0, 0.0, 2.0, 0.0};
  EXPECT_EQ(m.sticks({}, &manual).col, -1.0);  // disarmed: nothing moves, not even manually
  ASSERT_TRUE(m.request(Command::kArm, 0.1, 0.1).accepted);
  EXPECT_EQ(m.sticks({}, &manual).lat, 0.2);  // armed: manual wins
  EXPECT_EQ(m.sticks({}, &bad).col, -1.0);    // a bad manual input is no manual input
  ASSERT_TRUE(m.request(Command::kTakeoff, 0.1, 0.1).accepted);
  EXPECT_EQ(m.sticks({0.5, 0.5, 0.5, 0.5}, &manual).lon, -0.2);  // over the spool-up too
  m.update(1.2, at(0.0), true);                                   // still: the climb starts
  ASSERT_FALSE(m.spoolingUp());
  // Non-finite or out-of-range controller output: neutral sticks, never the bad value.
  EXPECT_EQ(m.sticks(bad, nullptr).lat, 0.0);
  EXPECT_EQ(m.sticks(big, nullptr).col, 0.0);
  m.failsafe(FailsafeAction::kLandOpenLoop, "imu: gone", 0.5);
  EXPECT_EQ(m.sticks({}, &manual).lat, 0.2);  // over a failsafe too
  EXPECT_EQ(m.stickSource(false), StickSource::kOpenLoop);
}

TEST(FlightStateMachine, FailsafesEscalateAndHoverResumesMission) {
  FlightStateMachine m;
  m.update(0.0, at(0.0), true);
  ASSERT_TRUE(m.request(Command::kArm, 0.0, 0.0).accepted);
  // Armed on the ground: a failsafe disarms.
  EXPECT_TRUE(m.failsafe(FailsafeAction::kHover, "laser: lost", 0.1));
  EXPECT_EQ(m.mode(), FlightMode::kDisarmed);
  EXPECT_NE(m.reason().find("failsafe: laser: lost"), std::string::npos);
  ASSERT_TRUE(m.request(Command::kArm, 0.2, 0.2).accepted);  // arming clears the failsafe
  ASSERT_TRUE(m.request(Command::kTakeoff, 0.2, 0.2).accepted);
  double t = flyTakeoff(m, 0.2);
  ASSERT_TRUE(m.request(Command::kMissionStart, t, t).accepted);
  // Hover pauses the mission; clearing resumes it.
  EXPECT_TRUE(m.failsafe(FailsafeAction::kHover, "laser: lost", t));
  EXPECT_EQ(m.mode(), FlightMode::kHovering);
  expectRefused(m, Command::kMissionStart, t, "failsafe hover in force");
  EXPECT_FALSE(m.failsafe(FailsafeAction::kHover, "laser: lost", t));  // no re-entry
  EXPECT_TRUE(m.clearHover("laser back", t + 1.0));
  EXPECT_EQ(m.mode(), FlightMode::kMission);
  // Land, then open loop: escalation; a hover request afterwards changes nothing.
  EXPECT_TRUE(m.failsafe(FailsafeAction::kLand, "baro: gone", t + 2.0));
  EXPECT_EQ(m.mode(), FlightMode::kLanding);
  EXPECT_FALSE(m.openLoop());
  EXPECT_FALSE(m.failsafe(FailsafeAction::kHover, "flow", t + 2.1));
  EXPECT_FALSE(m.clearHover("flow back", t + 2.1));
  EXPECT_EQ(m.mode(), FlightMode::kLanding);
  EXPECT_TRUE(m.failsafe(FailsafeAction::kLandNoHeight, "baro: gone", t + 2.5));
  const model::StickInput nh = m.sticks({0.3, 0.3, 0.5, 0.1}, nullptr, t + 2.6);
  EXPECT_EQ(nh.lat, 0.3);  // horizontal control kept
  EXPECT_EQ(nh.col, m.config().open_loop_descent_col);
  EXPECT_FALSE(m.openLoop());
  EXPECT_TRUE(m.failsafe(FailsafeAction::kLandOpenLoop, "imu: gone", t + 3.0));
  EXPECT_TRUE(m.openLoop());
  const model::StickInput u = m.sticks({0.5, 0.5, 0.5, 0.5}, nullptr);
  EXPECT_EQ(u.lat, 0.0);
  EXPECT_LT(u.col, 0.0);
  // Open-loop descent ends on time (no estimate needed), then disarms.
  for (int i = 0; i < 2000; ++i) m.tick(t += 0.02);
  EXPECT_EQ(m.mode(), FlightMode::kDisarmed);
}

TEST(FlightStateMachine, ArmAndTakeOffRefusedWhileTheEstimateMovesOnTheGround) {
  FlightStateMachine m;
  controller::VehicleState s = at(0.1);
  s.velocity = Eigen::Vector3d(0.5, 0.3, 0.0);  // drifting: no flow on the floor
  m.update(0.0, s, true);
  expectRefused(m, Command::kArm, 0.5, "the estimate moves on the ground (horizontally 0.58 m/s, limit 0.20 m/s)");
  m.update(1.0, at(0.1), true);
  ASSERT_TRUE(m.request(Command::kArm, 1.0, 1.0).accepted);
  m.update(2.0, s, true);
  expectRefused(m, Command::kTakeoff, 2.0, "takeoff refused: the estimate moves on the ground");
  EXPECT_EQ(m.mode(), FlightMode::kArmed);
}

TEST(FlightStateMachine, SpoolUpEndsAtItsLongestAndShortClimbsAreSlower) {
  FlightStateMachine m;
  m.update(0.0, at(0.1), true);
  ASSERT_TRUE(m.request(Command::kArm, 0.0, 0.0).accepted);
  ASSERT_TRUE(m.request(Command::kTakeoff, 0.0, 0.0, 0.5).accepted);
  // The estimate never comes to rest: the climb starts at spoolup_max_s anyway.
  m.update(m.config().spoolup_max_s - 0.01, at(0.0, -0.2), true);
  EXPECT_TRUE(m.spoolingUp());
  m.update(m.config().spoolup_max_s, at(0.0, -0.2), true);
  EXPECT_FALSE(m.spoolingUp());
  // 0.5 m climb: too short for the cruise speed, the peak is lower; it still ends at rest there.
  double vmax = 0.0;
  for (double t = 3.0; t < 20.0; t += 0.02) vmax = std::max(vmax, m.reference(t, nullptr).velocity.z());
  EXPECT_LT(vmax, m.config().climb_speed_mps);
  EXPECT_GT(vmax, 0.1);
  EXPECT_NEAR(m.reference(30.0, nullptr).position.z(), 0.5, 1e-3);
  // The estimate stays 0.3 m low (a height loop that does not settle): hovering anyway, after
  // takeoff_settle_s past the end of the climb, saying how far off.
  for (double t = 3.0; t < 40.0 && m.mode() == FlightMode::kTakingOff; t += 0.02) m.update(t, at(0.2), true);
  EXPECT_EQ(m.mode(), FlightMode::kHovering);
  EXPECT_EQ(m.reason(), "take-off complete (estimate -0.30 m from the target after 3 s)");
  EXPECT_NEAR(m.reference(40.0, nullptr).position.z(), 0.5, 1e-9);
}

TEST(FlightStateMachine, AirborneStartAndBadConfig) {
  FlightStateMachine m;
  EXPECT_FALSE(m.startAirborne(0.0, at(NAN)).accepted);
  EXPECT_EQ(m.mode(), FlightMode::kDisarmed);
  ASSERT_TRUE(m.startAirborne(0.0, at(1.5)).accepted);
  EXPECT_EQ(m.mode(), FlightMode::kHovering);
  EXPECT_FALSE(m.startAirborne(0.0, at(1.5)).accepted);
  FlightConfig c;
  c.flight_height_m = NAN;
  EXPECT_NE(c.validate().find("flight_height_m"), std::string::npos);
  EXPECT_THROW(FlightStateMachine{c}, std::invalid_argument);
  c = FlightConfig{};
  c.touchdown_speed_mps = 0.5;
  EXPECT_NE(c.validate().find("touchdown_speed_mps"), std::string::npos);
  c = FlightConfig{};
  c.spoolup_max_s = 0.5;  // below spoolup_min_s
  EXPECT_NE(c.validate().find("spoolup_max_s"), std::string::npos);
  c = FlightConfig{};
  c.spoolup_col = 0.1;  // would lift off
  EXPECT_NE(c.validate().find("spoolup_col"), std::string::npos);
  c = FlightConfig{};
  c.climb_approach_time_s = NAN;
  EXPECT_NE(c.validate().find("climb_approach_time_s"), std::string::npos);
  HealthConfig h;
  h.imu_timeout_s = -1.0;
  EXPECT_NE(h.validate().find("imu_timeout_s"), std::string::npos);
  EXPECT_THROW(HealthMonitor{h}, std::invalid_argument);
}

TEST(HealthMonitor, EachCheckHasItsAction) {
  HealthMonitor h;
  h.start(0.0);
  auto feed = [&](double t, bool imu, bool odom, bool flow, bool scan, bool baro, bool sat, double vel_sigma = 0.05) {
    if (imu) h.imu(t);
    if (odom) h.estimate(t, 0.5, vel_sigma);
    h.flow(t, flow);
    h.scan(t, scan);
    if (baro) h.baro(t);
    h.control(t, sat);
  };
  double t = 0.0;
  for (; t < 1.0; t += 0.02) feed(t, true, true, true, true, true, false);
  EXPECT_TRUE(h.evaluate(t, true).all_ok());
  const double t0 = t;
  struct Case {
    Check check;
    double after;
    FailsafeAction want;
  };
  auto run = [&](int which, std::initializer_list<Case> cases) {
    HealthMonitor m;
    m.start(0.0);
    h = m;
    double tt = 0.0;
    for (; tt < t0; tt += 0.02) feed(tt, true, true, true, true, true, false);
    const double start = tt;
    for (const Case& c : cases) {
      for (; tt < start + c.after; tt += 0.02)
        feed(tt, which != 0, which != 1, which != 2, which != 3, which != 4, which == 5, which == 6 ? 2.0 : 0.05);
      const HealthVerdict v = h.evaluate(tt, true);
      EXPECT_EQ(v.checks[static_cast<size_t>(c.check)].action, c.want) << toString(c.check) << " after " << c.after;
      EXPECT_FALSE(v.checks[static_cast<size_t>(c.check)].ok);
      EXPECT_EQ(v.action, c.want);
      EXPECT_EQ(v.reason.rfind(toString(c.check), 0), 0u) << v.reason;
    }
  };
  run(0, {{Check::kImu, 0.3, FailsafeAction::kLandOpenLoop}});
  run(1, {{Check::kEstimateStale, 0.4, FailsafeAction::kLandOpenLoop}});
  run(2, {{Check::kFlow, 1.5, FailsafeAction::kHover}, {Check::kFlow, 6.5, FailsafeAction::kLand}});
  run(3, {{Check::kLaser, 0.7, FailsafeAction::kHover}, {Check::kLaser, 6.5, FailsafeAction::kLand}});
  run(4, {{Check::kBaro, 0.7, FailsafeAction::kLandNoHeight}});
  run(5, {{Check::kSaturation, 3.5, FailsafeAction::kLand}});
  run(6, {{Check::kEstimateDiverged, 1.5, FailsafeAction::kLandOpenLoop}});
  // On the ground the in-flight checks are not judged.
  HealthMonitor g;
  g.start(0.0);
  for (double tt = 0.0; tt < 10.0; tt += 0.02) {
    g.imu(tt);
    g.baro(tt);
    g.estimate(tt, 0.1, 0.01);
    g.flow(tt, false);
  }
  EXPECT_TRUE(g.evaluate(10.0, false).all_ok());
  EXPECT_FALSE(g.evaluate(10.0, true).all_ok());
}

TEST(FlightStateMachine, OpenLoopBrakesTheLastVelocity) {
  FlightStateMachine m;
  controller::VehicleState s = at(1.5);
  s.yaw = 0.0;
  s.velocity = Eigen::Vector3d(0.5, 0.2, 0.0);  // forward and left
  ASSERT_TRUE(m.startAirborne(0.0, s).accepted);
  m.update(0.0, s, true);
  ASSERT_TRUE(m.failsafe(FailsafeAction::kLandOpenLoop, "imu: gone", 1.0));
  const model::StickInput u = m.sticks({}, nullptr, 1.2);
  EXPECT_LT(u.lon, 0.0);  // pitch back against forward motion
  EXPECT_GT(u.lat, 0.0);  // roll right against leftward motion
  EXPECT_NEAR(u.lon, -0.5 / 5.33, 1e-9);
  const model::StickInput later = m.sticks({}, nullptr, 2.5);
  EXPECT_EQ(later.lon, 0.0);
  EXPECT_EQ(later.lat, 0.0);
  EXPECT_LT(later.col, 0.0);
}

// The IMU came back: the open-loop landing becomes a closed-loop one from the estimate, and a
// second loss opens it again. Nothing else closes a loop it did not open.
TEST(FlightStateMachine, OpenLoopLandingClosesTheLoopAgain) {
  FlightStateMachine m;
  const model::StickInput ctrl{0.1, 0.2, 0.3, 0.4};
  EXPECT_FALSE(m.closeLoopAgain("back", 0.0));  // disarmed
  ASSERT_TRUE(m.startAirborne(0.0, at(1.5)).accepted);
  m.update(0.0, at(1.5), true);
  EXPECT_FALSE(m.closeLoopAgain("back", 0.5));  // no failsafe
  ASSERT_TRUE(m.failsafe(FailsafeAction::kLand, "laser: gone", 0.5));
  EXPECT_FALSE(m.closeLoopAgain("back", 0.6));  // a closed-loop landing already
  ASSERT_TRUE(m.failsafe(FailsafeAction::kLandOpenLoop, "imu: gone", 1.0));
  EXPECT_EQ(m.stickSource(false), StickSource::kOpenLoop);
  m.update(3.0, at(1.2), true);
  ASSERT_TRUE(m.closeLoopAgain("IMU back", 3.0));
  EXPECT_EQ(m.mode(), FlightMode::kLanding);
  EXPECT_EQ(m.failsafeInForce(), FailsafeAction::kLand);
  EXPECT_EQ(m.stickSource(false), StickSource::kController);
  EXPECT_EQ(m.sticks(ctrl, nullptr, 3.1).lat, ctrl.lat);
  EXPECT_NEAR(m.reference(3.0, nullptr).position.z(), 1.2, 0.05);  // from where the estimate is
  EXPECT_LT(m.reference(4.0, nullptr).position.z(), 1.2);          // and down
  EXPECT_NE(m.reason().find("IMU back"), std::string::npos);
  EXPECT_FALSE(m.closeLoopAgain("IMU back", 3.5));
  ASSERT_TRUE(m.failsafe(FailsafeAction::kLandOpenLoop, "imu: gone again", 4.0));
  EXPECT_EQ(m.stickSource(false), StickSource::kOpenLoop);
}

TEST(HealthMonitor, FlowInnovationFailsOnlyForMostOfTheWindowInFlight) {
  HealthMonitor h;
  h.start(0.0);
  double t = 0.0;
  for (int i = 0; i < 30; ++i) h.flowInnovation(t += 0.033, true);  // the first second of flow: grace
  EXPECT_TRUE(h.evaluate(t, true).checks[static_cast<size_t>(Check::kFlowInnovation)].ok);
  t += 3.0;  // a 3 s outage: the estimate ran on the IMU; its first second of flow is not judged
  for (int i = 0; i < 29; ++i) h.flowInnovation(t += 0.033, true);
  EXPECT_TRUE(h.evaluate(t, true).checks[static_cast<size_t>(Check::kFlowInnovation)].ok);
  for (int i = 0; i < 6; ++i) h.flowInnovation(t += 0.033, true);  // judged again from 1 s on
  EXPECT_FALSE(h.evaluate(t, true).checks[static_cast<size_t>(Check::kFlowInnovation)].ok);
  for (int i = 0; i < 6; ++i) h.flowInnovation(t += 0.033, false);
  for (int i = 0; i < 20; ++i) h.flowInnovation(t += 0.033, i % 3 == 0);  // a third fail: ok
  EXPECT_TRUE(h.evaluate(t, true).checks[static_cast<size_t>(Check::kFlowInnovation)].ok);
  EXPECT_TRUE(std::isfinite(h.flowInnovationSince()));
  for (int i = 0; i < 2; ++i) h.flowInnovation(t += 0.033, true);
  EXPECT_TRUE(h.evaluate(t, true).checks[static_cast<size_t>(Check::kFlowInnovation)].ok);  // 3 of the last 6
  h.flowInnovation(t += 0.033, true);
  const HealthVerdict v = h.evaluate(t, true);  // 4 of the last 6
  const CheckStatus& f = v.checks[static_cast<size_t>(Check::kFlowInnovation)];
  EXPECT_EQ(f.action, FailsafeAction::kLandLevel);
  EXPECT_EQ(f.message, "4 of the last 6 flow frames fail the innovation test against the estimate");
  EXPECT_TRUE(h.evaluate(t, false).checks[static_cast<size_t>(Check::kFlowInnovation)].ok);  // on the ground: not judged
  for (int i = 0; i < 6; ++i) h.flowInnovation(t += 0.033, false);
  EXPECT_TRUE(h.evaluate(t, true).checks[static_cast<size_t>(Check::kFlowInnovation)].ok);
  EXPECT_TRUE(std::isnan(h.flowInnovationSince()));
  HealthConfig c;
  c.flow_innovation_failures = 7;  // more than the window
  EXPECT_NE(c.validate().find("flow_innovation_failures"), std::string::npos);
}

// The statistic itself. Flow and estimate variances as the onboard side gives them in flight
// (flow sd 0.011 m/s, estimate sd 0.004 m/s).
TEST(HealthMonitor, FlowInnovationAllowsAHeightScaleErrorNotAWrongFlow) {
  const Eigen::Vector2d fv(1.2e-4, 1.2e-4), ev(1.6e-5, 1.6e-5);
  HealthConfig c;
  const HealthMonitor h(c);
  // A door event forced 0.34 m into a 1.46 m height estimate: the flow reads 25 % fast (hall
  // seed 6, 9.0 s: flow 2.14 m/s, estimate 1.64 m/s). Without the scale term it failed (d^2 24.9).
  EXPECT_LT(h.flowInnovationD2({2.136, 0.142}, fv, {1.638, 0.077}, ev), c.flow_innovation_gate_chi2);
  c.flow_innovation_scale = 0.0;
  EXPECT_GT(HealthMonitor(c).flowInnovationD2({2.136, 0.142}, fv, {1.638, 0.077}, ev), c.flow_innovation_gate_chi2);
  // A frozen image while the vehicle moves: the derotated flow is wild (metres per second off).
  EXPECT_GT(h.flowInnovationD2({3.9, -1.5}, fv, {1.0, 0.05}, ev), HealthConfig{}.flow_innovation_gate_chi2);
  // The flow says still while the estimate moves at 1 m/s, and the other way round.
  EXPECT_GT(h.flowInnovationD2({0.0, 0.0}, fv, {1.0, 0.1}, ev), HealthConfig{}.flow_innovation_gate_chi2);
  // Twice the estimate's speed: more than a height error can make.
  EXPECT_GT(h.flowInnovationD2({2.0, 0.0}, fv, {1.0, 0.0}, ev), HealthConfig{}.flow_innovation_gate_chi2);
  // Sideways to the estimate at the same speed: a scale does not turn a velocity.
  EXPECT_GT(h.flowInnovationD2({0.0, 1.0}, fv, {1.0, 0.0}, ev), HealthConfig{}.flow_innovation_gate_chi2);
  EXPECT_GT(h.flowInnovationD2({0.6, 0.6}, fv, {0.0, 0.0}, ev), HealthConfig{}.flow_innovation_gate_chi2);
  // Hover: the absolute sigma alone.
  EXPECT_LT(h.flowInnovationD2({0.1, -0.1}, fv, {0.0, 0.0}, ev), HealthConfig{}.flow_innovation_gate_chi2);
  c.flow_innovation_scale = 1.5;
  EXPECT_NE(c.validate().find("flow_innovation_scale"), std::string::npos);
}

TEST(HealthMonitor, HeightJumpIsAHeightTheClimbRateNeverMade) {
  HealthConfig c;
  HealthMonitor h(c);
  h.start(0.0);
  double t = 0.0, z = 1.5;
  auto fly = [&](double until, double vz) {
    for (; t < until; t += 0.02) {
      z += vz * 0.02;
      h.height(t, z, vz);
    }
  };
  fly(5.0, 0.0);
  fly(8.0, 0.5);   // a real climb of 1.5 m: no gap
  fly(10.0, -0.5);
  EXPECT_TRUE(h.evaluate(t, true).checks[static_cast<size_t>(Check::kHeightJump)].ok);
  // A spike: the height jumps 4 m for 0.2 s and comes back (the estimator's forced updates).
  z -= 4.0;
  fly(10.2, 0.0);
  EXPECT_TRUE(h.evaluate(t, true).checks[static_cast<size_t>(Check::kHeightJump)].ok);  // not yet for long
  z += 4.0;
  fly(12.0, 0.0);
  EXPECT_TRUE(h.evaluate(t, true).checks[static_cast<size_t>(Check::kHeightJump)].ok);
  // A step of 1 m that stays: fails after height_jump_time_s, then the climb that follows does
  // not hide it.
  z -= 1.0;
  fly(12.0 + 0.5 * c.height_jump_time_s, 0.0);
  EXPECT_TRUE(h.evaluate(t, true).checks[static_cast<size_t>(Check::kHeightJump)].ok);
  fly(12.0 + c.height_jump_time_s + 0.1, 0.3);
  const HealthVerdict v = h.evaluate(t, true);
  EXPECT_EQ(v.checks[static_cast<size_t>(Check::kHeightJump)].action, FailsafeAction::kLand);
  EXPECT_NE(v.checks[static_cast<size_t>(Check::kHeightJump)].message.find("off its own climb rate"), std::string::npos);
  // The gap fades (height_jump_decay_s): a lasting offset is not failed for ever.
  fly(30.0, 0.0);
  EXPECT_TRUE(h.evaluate(t, true).checks[static_cast<size_t>(Check::kHeightJump)].ok);
  h.height(t + 0.02, NAN, 0.0);  // ignored
  EXPECT_TRUE(h.evaluate(t, true).checks[static_cast<size_t>(Check::kHeightJump)].ok);
}

TEST(FlightStateMachine, LandLevelBrakesTheTrustedVelocityAndKeepsTheHeightLoop) {
  FlightStateMachine m;
  controller::VehicleState s = at(1.5);
  s.yaw = 0.0;
  ASSERT_TRUE(m.startAirborne(0.0, s).accepted);
  m.update(0.0, s, true);
  ASSERT_TRUE(m.request(Command::kMissionStart, 0.1, 0.1).accepted);
  controller::VehicleState trusted = s;
  trusted.velocity = Eigen::Vector3d(0.5, 0.0, 0.0);  // before the fault: forward
  controller::VehicleState bad = s;
  bad.velocity = Eigen::Vector3d(-2.0, 1.0, 0.0);     // what the poisoned estimate says now
  m.update(1.0, bad, true);
  ASSERT_TRUE(m.failsafe(FailsafeAction::kLandLevel, "flow_innovation: bad", 1.0, &trusted));
  EXPECT_EQ(m.mode(), FlightMode::kLanding);
  EXPECT_EQ(m.stickSource(false), StickSource::kController);
  const model::StickInput u = m.sticks({0.3, 0.3, 0.05, 0.1}, nullptr, 1.2);
  EXPECT_NEAR(u.lon, -0.5 / 5.33, 1e-9);  // brakes the trusted velocity, not the bad one
  EXPECT_EQ(u.lat, 0.0);
  EXPECT_EQ(u.col, 0.05);  // the height loop is the controller's
  EXPECT_EQ(u.ped, 0.1);
  const model::StickInput later = m.sticks({0.3, 0.3, 0.05, 0.1}, nullptr, 2.5);
  EXPECT_EQ(later.lon, 0.0);  // then level
  EXPECT_EQ(later.lat, 0.0);
  EXPECT_EQ(later.col, 0.05);
  // Then the barometer goes too: nothing is left to close a loop on.
  ASSERT_TRUE(m.failsafe(FailsafeAction::kLandNoHeight, "baro: gone", 3.0));
  EXPECT_EQ(m.failsafeInForce(), FailsafeAction::kLandOpenLoop);
  EXPECT_EQ(m.stickSource(false), StickSource::kOpenLoop);
}

TEST(FlightStateMachine, LandingPressesBelowAnEstimateThatReadsBelowTheFloor) {
  FlightStateMachine m;
  ASSERT_TRUE(m.startAirborne(0.0, at(1.5)).accepted);
  m.update(0.0, at(1.5), true);
  ASSERT_TRUE(m.request(Command::kLand, 0.1, 0.1).accepted);
  // The height source jumped: the estimate reads 1 m below the floor while the vehicle descends.
  double t = 0.1;
  for (; t < 30.0 && m.mode() == FlightMode::kLanding; t += 0.02) {
    const double ref = m.reference(t, nullptr).position.z();
    EXPECT_LT(ref, 10.0);
    m.update(t, at(std::max(-1.0, ref), 0.0), true);  // stops at -1.0 (the floor, as it reads)
  }
  EXPECT_EQ(m.mode(), FlightMode::kLanded);  // still detected: the reference kept pressing below
}
