// IdentifySession: hold until steady, then per channel settle -> sweep -> PRBS -> settle with
// the excitation on that channel only; abort on the box and the tilt; amplitude limits; bad
// parameters named; NaN sticks passed through; the tilt governor.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "uav_indoor_nav/ident/identify_session.h"

using namespace uav_indoor_nav::ident;

namespace {

constexpr double kDt = 0.02;  // the controller's 50 Hz

SessionConfig shortConfig() {
  SessionConfig c;
  c.channels = {StickChannel::kLat, StickChannel::kCol};
  c.start_settle_s = 1.0;
  c.settle_s = 2.0;
  for (ChannelPlan& p : c.plan) {
    p.sweep.duration_s = 10.0;
    p.sweep.fade_s = 1.0;
    p.prbs.duration_s = 4.0;
  }
  return c;
}

struct Change {
  double t;
  std::string status;
};

// Flies the session at 50 Hz on a vehicle hovering still at (1, 2, 1.5).
std::vector<Change> fly(IdentifySession& s, double t_end, std::vector<SessionStep>* steps = nullptr,
                        const Sticks& stick = Sticks{0.1, -0.1, 0.0, 0.05}) {
  std::vector<Change> changes{{0.0, s.status()}};
  for (int k = 0; k * kDt <= t_end + 1e-9; ++k) {
    SessionSample in;
    in.t = k * kDt;
    in.position = {1.0, 2.0, 1.5};
    const SessionStep out = s.step(in, stick);
    if (out.status_changed) changes.push_back({in.t, s.status()});
    if (steps) steps->push_back(out);
  }
  return changes;
}

}  // namespace

TEST(IdentifySession, PhasesInOrderWithTheirDurations) {
  IdentifySession s(shortConfig());
  EXPECT_EQ(s.status(), "hold");
  const std::vector<Change> c = fly(s, 100.0);
  const std::vector<std::string> want{"hold",       "settle lat", "sweep lat", "prbs lat", "settle lat",
                                      "settle col", "sweep col",  "prbs col",  "settle col", "done"};
  ASSERT_EQ(c.size(), want.size());
  for (size_t i = 0; i < want.size(); ++i) EXPECT_EQ(c[i].status, want[i]) << i;
  // hold 1 s; per channel settle 2 + sweep 10 + prbs 4 + settle 2 = 18 s.
  const std::vector<double> at{0.0, 1.0, 3.0, 13.0, 17.0, 19.0, 21.0, 31.0, 35.0, 37.0};
  for (size_t i = 0; i < at.size(); ++i) EXPECT_NEAR(c[i].t, at[i], 0.5 * kDt) << c[i].status;
  EXPECT_DOUBLE_EQ(shortConfig().plannedDuration(), 37.0);
  EXPECT_TRUE(s.finished());
  EXPECT_EQ(s.start(), Eigen::Vector3d(1.0, 2.0, 1.5));
}

TEST(IdentifySession, ExcitationOnTheActiveChannelOnlyAndOnlyInSweepAndPrbs) {
  IdentifySession s(shortConfig());
  std::vector<SessionStep> steps;
  const Sticks stick{0.1, -0.1, 0.0, 0.05};
  fly(s, 40.0, &steps, stick);
  const SessionConfig c = shortConfig();
  const FrequencySweep lat_sweep(c.plan[0].sweep);
  const Prbs col_prbs(c.plan[2].prbs);
  for (size_t k = 0; k < steps.size(); ++k) {
    const double t = k * kDt;
    const SessionStep& o = steps[k];
    const bool lat = t >= 3.0 + 1e-9 && t < 17.0 - 1e-9, col = t >= 21.0 + 1e-9 && t < 35.0 - 1e-9;
    for (int i = 0; i < kStickChannels; ++i) {
      const bool active = (lat && i == 0) || (col && i == 2);
      if (!active) {
        EXPECT_EQ(o.excitation[i], 0.0) << "t " << t << " channel " << i;
        EXPECT_EQ(o.sticks[i], stick[i]) << "t " << t << " channel " << i;
      } else {
        EXPECT_DOUBLE_EQ(o.sticks[i], stick[i] + o.excitation[i]) << "t " << t;
      }
    }
    if (t > 3.0 + 1e-9 && t < 13.0 - 1e-9) {
      EXPECT_NEAR(o.excitation[0], lat_sweep.value(t - 3.0), 1e-12) << t;
    }
    if (t > 31.0 + 1e-9 && t < 35.0 - 1e-9) {
      EXPECT_NEAR(o.excitation[2], col_prbs.value(t - 31.0), 1e-12) << t;
    }
  }
  // The PRBS does excite (never zero in its span).
  EXPECT_NE(steps[static_cast<size_t>(14.0 / kDt)].excitation[0], 0.0);
}

TEST(IdentifySession, HoldWaitsForReadyAndSteady) {
  IdentifySession s(shortConfig());
  SessionSample in;
  in.position = {0.0, 0.0, 1.5};
  const Sticks stick{};
  // Not ready for 5 s, then ready but moving at 0.5 m/s for 3 s, then still.
  for (int k = 0; k * kDt < 10.0; ++k) {
    in.t = k * kDt;
    in.ready = in.t >= 5.0;
    in.velocity = in.t < 8.0 ? Eigen::Vector3d(0.5, 0.0, 0.0) : Eigen::Vector3d::Zero();
    const SessionStep o = s.step(in, stick);
    if (o.status_changed) {
      EXPECT_NEAR(in.t, 8.0, 0.5 * kDt);
      EXPECT_EQ(s.status(), "settle lat");
    }
    if (in.t < 8.0 - 1e-9) {
      EXPECT_EQ(s.status(), "hold") << in.t;
    }
  }
  EXPECT_EQ(s.status(), "settle lat");
}

TEST(IdentifySession, LeavingTheBoxAbortsAndStopsTheExcitation) {
  SessionConfig c = shortConfig();
  c.box_horizontal_m = 0.5;
  IdentifySession s(c);
  SessionSample in;
  const Sticks stick{};
  bool aborted = false;
  for (int k = 0; k * kDt < 30.0; ++k) {
    in.t = k * kDt;
    // Drifts east at 0.1 m/s from t = 5 s (in the sweep): out of the 0.5 m box at t = 10 s.
    in.position = {in.t > 5.0 ? 0.1 * (in.t - 5.0) : 0.0, 0.0, 1.5};
    in.velocity = {in.t > 5.0 ? 0.1 : 0.0, 0.0, 0.0};
    const SessionStep o = s.step(in, stick);
    if (in.t > 10.0 + 2 * kDt) {
      EXPECT_EQ(o.excitation[0], 0.0);
      EXPECT_EQ(o.sticks[0], 0.0);
    }
    if (o.status_changed && s.phase() == Phase::kAborted) {
      aborted = true;
      EXPECT_NEAR(in.t, 10.0, 2 * kDt);
    }
  }
  EXPECT_TRUE(aborted);
  EXPECT_EQ(s.status().rfind("aborted: box (x +0.5", 0), 0u) << s.status();
  // Back inside: stays aborted.
  in.position = {0.0, 0.0, 1.5};
  in.t += kDt;
  s.step(in, stick);
  EXPECT_EQ(s.phase(), Phase::kAborted);
}

TEST(IdentifySession, VerticalBoxTiltAndNonFiniteStateAbort) {
  {
    IdentifySession s(shortConfig());
    fly(s, 5.0);  // in the lat sweep
    SessionSample in;
    in.t = 5.02;
    in.position = {1.0, 2.0, 1.5 - 0.6};  // 0.6 m below the start, box 0.5 m
    s.step(in, Sticks{});
    EXPECT_EQ(s.status().rfind("aborted: box (z -0.60", 0), 0u) << s.status();
  }
  {
    IdentifySession s(shortConfig());
    fly(s, 5.0);
    SessionSample in;
    in.t = 5.02;
    in.position = {1.0, 2.0, 1.5};
    in.tilt_rad = 30.0 * M_PI / 180.0;
    s.step(in, Sticks{});
    EXPECT_EQ(s.status(), "aborted: tilt (30.0 deg, limit 25.0 deg)");
  }
  {
    IdentifySession s(shortConfig());
    fly(s, 5.0);
    SessionSample in;
    in.t = 5.02;
    in.position = {1.0, std::nan(""), 1.5};
    const SessionStep o = s.step(in, Sticks{});
    EXPECT_EQ(s.status(), "aborted: state not finite");
    EXPECT_EQ(o.excitation[0], 0.0);
  }
  {
    IdentifySession s(shortConfig());
    fly(s, 5.0);
    EXPECT_TRUE(s.abort("flight state landing"));
    EXPECT_EQ(s.status(), "aborted: flight state landing");
    EXPECT_FALSE(s.abort("again"));
    EXPECT_EQ(s.status(), "aborted: flight state landing");
  }
}

TEST(IdentifySession, TiltGovernorScalesTheExcitationDownAndBackUp) {
  // In the lat sweep the vehicle tilts 20 deg (above 0.7 x 25 = 17.5 deg) from 4 to 5 s: the
  // excitation shrinks by (17.5 / 20) per 0.1 s, to 0.26 after the second, then comes back with
  // the 5 s time constant; no abort. With the governor off the same flight is the plan's.
  const auto flyTilted = [](SessionConfig c, std::vector<SessionStep>* steps) {
    IdentifySession s(c);
    for (int k = 0; k * kDt <= 12.0 + 1e-9; ++k) {
      SessionSample in;
      in.t = k * kDt;
      in.position = {1.0, 2.0, 1.5};
      in.tilt_rad = (in.t > 4.0 && in.t <= 5.0 ? 20.0 : 2.0) * M_PI / 180.0;
      steps->push_back(s.step(in, Sticks{}));
    }
    return s.minExcitationGain();
  };
  SessionConfig c = shortConfig();
  c.channels = {StickChannel::kLat};
  std::vector<SessionStep> gov, plan;
  const double min_gain = flyTilted(c, &gov);
  c.soft_tilt_fraction = 1.0;
  EXPECT_EQ(flyTilted(c, &plan), 1.0);
  const auto at = [](const std::vector<SessionStep>& v, double t) { return v[static_cast<size_t>(std::lround(t / kDt))]; };
  EXPECT_EQ(at(gov, 3.9).excitation_gain, 1.0);
  EXPECT_NEAR(at(gov, 5.0).excitation_gain, std::pow(17.5 / 20.0, 10.0), 0.01);
  EXPECT_NEAR(min_gain, std::pow(17.5 / 20.0, 10.0), 0.01);
  EXPECT_NEAR(at(gov, 10.0).excitation_gain, 1.0 - (1.0 - min_gain) * std::exp(-1.0), 0.02);
  for (double t : {3.0, 4.5, 5.0, 7.0, 10.0}) {  // the excitation is the plan's times the gain
    const SessionStep g = at(gov, t), p = at(plan, t);
    EXPECT_NEAR(g.excitation[0], p.excitation[0] * g.excitation_gain, 1e-12) << t;
  }
  EXPECT_EQ(at(plan, 5.0).excitation_gain, 1.0);
}

TEST(IdentifySession, AmplitudeCappedAndSumSaturated) {
  SessionConfig c = shortConfig();
  c.channels = {StickChannel::kLat};
  c.plan[0].sweep.amplitude = 0.3;
  c.plan[0].prbs.amplitude = 0.3;
  c.max_amplitude = 0.3;
  IdentifySession s(c);
  std::vector<SessionStep> steps;
  fly(s, 20.0, &steps, Sticks{0.9, 0.0, 0.0, 0.0});
  bool any_saturated = false;
  double peak = 0.0;
  for (const SessionStep& o : steps) {
    EXPECT_LE(o.sticks[0], 1.0);
    EXPECT_GE(o.sticks[0], -1.0);
    EXPECT_LE(std::abs(o.excitation[0]), 0.3 + 1e-12);
    peak = std::max(peak, o.excitation[0]);
    if (o.saturated) {
      any_saturated = true;
      EXPECT_EQ(o.sticks[0], 1.0);
    }
  }
  EXPECT_TRUE(any_saturated);
  EXPECT_GT(peak, 0.29);
  // An amplitude above the cap is refused by name.
  c.plan[0].prbs.amplitude = 0.4;
  EXPECT_EQ(c.check(), "lat.prbs.amplitude = 0.4 above max_amplitude = 0.3");
  EXPECT_THROW(IdentifySession{c}, std::invalid_argument);
}

TEST(IdentifySession, NonFiniteStickPassedThroughWithoutExcitation) {
  IdentifySession s(shortConfig());
  fly(s, 5.0);  // in the lat sweep
  SessionSample in;
  in.t = 5.02;
  in.position = {1.0, 2.0, 1.5};
  const Sticks bad{std::nan(""), 0.2, 0.0, 0.0};
  const SessionStep o = s.step(in, bad);
  EXPECT_TRUE(o.stick_not_finite);
  EXPECT_TRUE(std::isnan(o.sticks[0]));
  EXPECT_EQ(o.sticks[1], 0.2);
  for (double e : o.excitation) EXPECT_EQ(e, 0.0);
  EXPECT_EQ(s.status(), "sweep lat");  // the session goes on
}

TEST(IdentifySession, SettleTimeoutAbortsWhenNotSteady) {
  SessionConfig c = shortConfig();
  c.settle_timeout_s = 6.0;
  IdentifySession s(c);
  SessionSample in;
  in.position = {0.0, 0.0, 1.5};
  for (int k = 0; k * kDt < 20.0 && !s.finished(); ++k) {
    in.t = k * kDt;
    in.velocity = in.t > 1.5 ? Eigen::Vector3d(0.3, 0.0, 0.0) : Eigen::Vector3d::Zero();  // moving in the settle
    s.step(in, Sticks{});
  }
  EXPECT_EQ(s.status().rfind("aborted: settle timeout (0.30 m/s", 0), 0u) << s.status();
  EXPECT_NEAR(in.t, 1.0 + 6.0, 2 * kDt);
}

TEST(IdentifySession, BadParametersNamed) {
  const auto bad = [](auto edit) {
    SessionConfig c;
    edit(c);
    return c.check();
  };
  EXPECT_EQ(SessionConfig().check(), "");
  EXPECT_LE(SessionConfig().plannedDuration(), 5.0 + 4 * 120.0);
  EXPECT_EQ(bad([](SessionConfig& c) { c.channels.clear(); }), "channels: 0 entries, need 1..8");
  EXPECT_EQ(bad([](SessionConfig& c) { c.settle_s = -1.0; }), "settle_s = -1 outside [0, 60]");
  EXPECT_EQ(bad([](SessionConfig& c) { c.box_horizontal_m = 0.0; }), "box_horizontal_m = 0 outside (0, 50]");
  EXPECT_EQ(bad([](SessionConfig& c) { c.box_vertical_m = std::nan(""); }), "box_vertical_m = nan outside (0, 10]");
  EXPECT_EQ(bad([](SessionConfig& c) { c.max_tilt_deg = 90.0; }), "max_tilt_deg = 90 outside (0, 80]");
  EXPECT_EQ(bad([](SessionConfig& c) { c.max_amplitude = 1.5; }), "max_amplitude = 1.5 outside (0, 1]");
  EXPECT_EQ(bad([](SessionConfig& c) { c.settle_timeout_s = 1.0; }), "settle_timeout_s = 1 outside [settle_s = 5, 600]");
  EXPECT_EQ(bad([](SessionConfig& c) { c.soft_tilt_fraction = 0.0; }), "soft_tilt_fraction = 0 outside (0, 1]");
  EXPECT_EQ(bad([](SessionConfig& c) { c.min_excitation_gain = -0.1; }), "min_excitation_gain = -0.1 outside [0, 1]");
  EXPECT_EQ(bad([](SessionConfig& c) { c.excitation_recover_s = 0.0; }), "excitation_recover_s = 0 outside (0, 600]");
  EXPECT_EQ(bad([](SessionConfig& c) { c.plan[2].sweep.f0_hz = 6.0; }).rfind("col.sweep.f0_hz = ", 0), 0u);
  EXPECT_EQ(bad([](SessionConfig& c) { c.plan[3].prbs.bit_period_s = 0.0; }).rfind("ped.prbs.bit_period_s = ", 0), 0u);
  EXPECT_EQ(bad([](SessionConfig& c) { c.plan[0].sweep.duration_s = 200.0; }),
            "lat: 2 settle_s + sweep.duration_s + prbs.duration_s = 235 s above max_channel_s = 120 s");
  // Every default channel fits the 120 s budget.
  for (StickChannel ch : {StickChannel::kLat, StickChannel::kLon, StickChannel::kCol, StickChannel::kPed}) {
    const ChannelPlan p = defaultPlan(ch);
    EXPECT_LE(2 * 5.0 + p.sweep.duration_s + p.prbs.duration_s, 120.0) << toString(ch);
  }
  StickChannel ch;
  EXPECT_TRUE(parseStickChannel("col", &ch));
  EXPECT_EQ(ch, StickChannel::kCol);
  EXPECT_FALSE(parseStickChannel("roll", &ch));
}
