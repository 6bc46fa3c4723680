// Identification and gain design on data simulated from the exact models (no ROS).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>

#include "uav_indoor_nav/controller/gains_file.h"
#include "uav_indoor_nav/ident/excitation.h"
#include "uav_indoor_nav/ident/frequency_response.h"
#include "uav_indoor_nav/ident/gain_design.h"
#include "uav_indoor_nav/ident/identification.h"
#include "uav_indoor_nav/ident/synthetic_flight.h"
#include "uav_indoor_nav/ident/transfer_function_fit.h"

using namespace uav_indoor_nav;
using namespace uav_indoor_nav::ident;

namespace {
std::string vehicleFile(const std::string& name) { return std::string(UAV_SOURCE_DIR) + "/config/vehicles/" + name + ".yaml"; }

ExcitationConfig excitationFor(Channel ch) {
  ExcitationConfig e;
  e.channel = ch;
  e.fit_duration_s = 90.0;
  e.validation_s = 20.0;
  e.amplitude = ch == Channel::kCol ? 0.015 : 0.08;
  return e;
}

void expectWithin(const ChannelResult& r, const model::ModelParams& truth, double tol) {
  ASSERT_TRUE(r.ok()) << r.error;
  for (const auto& kv : compareWithVehicle(r, truth)) EXPECT_LT(kv.second, tol) << toString(r.channel) << " " << kv.first;
  for (const auto& p : r.pairs) EXPECT_GE(p.vaf_percent, 95.0) << toString(r.channel) << " " << p.name;
}
}  // namespace

TEST(Excitation, SweepCoversTheBandWithinTheLimit) {
  ExcitationConfig c;
  c.fit_duration_s = 60.0;
  c.validation_s = 10.0;
  c.settle_s = 1.0;
  EXPECT_NEAR(sweepFrequencyHz(c, 0.0), 0.1, 1e-9);
  EXPECT_NEAR(sweepFrequencyHz(c, 60.0), 5.0, 1e-9);
  EXPECT_NEAR(sweepFrequencyHz(c, 15.0), 0.1, 1e-9);  // two periods at f_min
  EXPECT_LT(sweepFrequencyHz(c, 40.0), 1.0);  // most of the time at the low end
  Excitation ex(c);
  ex.start(10.0, Eigen::Vector3d::Zero(), 0.0);
  double peak = 0.0;
  for (double t = 10.0; t < 10.0 + ex.totalDuration() + 1.0; t += 0.02) {
    peak = std::max(peak, std::abs(ex.update(t, Eigen::Vector3d::Zero(), 0.0)));
    if (t < 10.9) {
      EXPECT_EQ(ex.phase(), Phase::kWaiting);
    }
  }
  EXPECT_EQ(ex.phase(), Phase::kDone);
  EXPECT_LE(peak, c.amplitude + 1e-12);
  EXPECT_GT(peak, 0.9 * c.amplitude);
}

TEST(Excitation, StopsForGoodWhenTheVehicleLeavesTheBox) {
  ExcitationConfig c;
  c.settle_s = 0.0;
  Excitation ex(c);
  ex.start(0.0, Eigen::Vector3d(1.0, 2.0, 1.5), 0.3);
  ex.update(5.0, Eigen::Vector3d(2.0, 2.0, 1.5), 0.3);
  EXPECT_EQ(ex.phase(), Phase::kFit);
  EXPECT_EQ(ex.update(6.0, Eigen::Vector3d(1.0, 4.6, 1.5), 0.3), 0.0);
  EXPECT_EQ(ex.phase(), Phase::kStopped);
  EXPECT_NE(ex.stopReason().find("left the box"), std::string::npos) << ex.stopReason();
  EXPECT_EQ(ex.update(7.0, Eigen::Vector3d(1.0, 2.0, 1.5), 0.3), 0.0);  // back inside: still stopped
  Excitation ey(c);
  ey.start(0.0, Eigen::Vector3d::Zero(), 3.1);
  ey.update(5.0, Eigen::Vector3d::Zero(), -1.5);  // 1.68 rad across the wrap
  EXPECT_EQ(ey.phase(), Phase::kStopped);
}

TEST(Excitation, BadParametersNameThemselves) {
  ExcitationConfig c;
  c.amplitude = 0.5;  // above max_amplitude 0.3
  EXPECT_NE(c.validate().find("amplitude"), std::string::npos);
  c = ExcitationConfig{};
  c.kind = "chirp";
  EXPECT_NE(c.validate().find("kind"), std::string::npos);
  c = ExcitationConfig{};
  c.f_min_hz = 6.0;
  EXPECT_NE(c.validate().find("f_min_hz"), std::string::npos);
  EXPECT_THROW(Excitation{c}, std::invalid_argument);
}

TEST(FrequencyResponse, FirstOrderFromWhiteInputAndItsFit) {
  // y = 3 / (s + 2) u, ZOH-exact, white input; then the fit gets k, p back.
  const model::TransferFunction tf{{3.0}, {1.0, 2.0}};
  const model::StateSpace sd = model::discretizeZoh(model::toStateSpace(tf), 0.02);
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0.0, 1.0);
  Record r;
  r.dt = 0.02;
  Eigen::VectorXd x = Eigen::VectorXd::Zero(1);
  for (int k = 0; k < 12000; ++k) {
    const double u = n(rng);
    r.u.push_back(u);
    r.y.push_back((sd.C * x)(0, 0));
    x = sd.A * x + sd.B * u;
  }
  const FrequencyResponse f = estimateFrequencyResponse(r, FrfConfig{});
  for (std::size_t i = 0; i < f.size(); ++i) {
    // The ZOH's half-sample lag is part of the exact discrete system.
    const std::complex<double> h = tf.evaluate({0.0, f.w[i]}) * std::polar(1.0, -0.5 * f.w[i] * r.dt);
    EXPECT_NEAR(std::abs(f.H[i]) / std::abs(h), 1.0, 0.05) << f.w[i];
    EXPECT_GT(f.coherence[i], 0.95);
  }
  FitConfig fc;
  fc.structure = Structure::kFirstOrder;
  const FitResult fit = fitTransferFunction(f, fc);
  ASSERT_TRUE(fit.ok) << fit.error;
  EXPECT_NEAR(fit.value("k"), 3.0, 0.03);
  EXPECT_NEAR(fit.value("p"), 2.0, 0.04);
  EXPECT_NEAR(fit.delay_s, 0.01, 0.003);  // the half-sample of the ZOH
  EXPECT_GT(fit.interval("p"), 0.0);
  EXPECT_GT(varianceAccountedFor(fit.tf, fit.delay_s, r, 9000, 12000), 99.0);
  EXPECT_THROW(estimateFrequencyResponse(Record{0.02, {1.0}, {}}, FrfConfig{}), std::invalid_argument);
}

TEST(Identification, PaperVehicleEveryChannelWithin5Percent) {
  const model::VehicleParams v = model::readVehicle(vehicleFile("paper"));
  for (Channel ch : {Channel::kLat, Channel::kLon, Channel::kCol, Channel::kPed}) {
    SyntheticFlightConfig c;
    c.vehicle = v;
    c.excitation = excitationFor(ch);
    const ChannelResult r = identifyChannel(syntheticIdentificationFlight(c));
    expectWithin(r, v.model, 0.05);
  }
}

TEST(Identification, NoiseAndLatencyOnTheLighterVehicle) {
  // Sensor noise of the AHRS / velocity estimate and 25 ms of measurement latency; the
  // latency goes into the fitted delay, the poles stay.
  const model::VehicleParams v = model::readVehicle(vehicleFile("light"));
  for (Channel ch : {Channel::kLat, Channel::kCol, Channel::kPed}) {
    SyntheticFlightConfig c;
    c.vehicle = v;
    c.excitation = excitationFor(ch);
    c.angle_noise_rad = 0.002;
    c.velocity_noise_mps = 0.01;
    c.yaw_noise_rad = 0.003;
    c.measurement_delay_s = 0.02;
    c.seed = 7;
    // Its attitude poles sit at 3.2-3.5 Hz: the sweep goes to 8 Hz to see past them.
    c.excitation.f_max_hz = 8.0;
    IdentifyConfig ic;
    ic.frf.f_max_hz = 8.0;
    const ChannelResult r = identifyChannel(syntheticIdentificationFlight(c), ic);
    for (const auto& p : r.pairs)
      for (std::size_t i = 0; i < p.fit.names.size(); ++i)
        std::printf("%s %s %s = %.4f +- %.4f\n", toString(ch), p.name.c_str(), p.fit.names[i].c_str(), p.fit.values[i], p.fit.ci95[i]);
    expectWithin(r, v.model, 0.05);
    if (!r.ok()) continue;
    // The delay: actuator + measurement + half a 20 ms sample (the zero-order hold).
    EXPECT_NEAR(r.pairs[0].fit.delay_s, v.actuator_delay_s + 0.02 + 0.01, 0.006) << toString(ch);
  }
}

TEST(Identification, TooShortOrTooSmallSweepIsRefusedWithOneLine) {
  const model::VehicleParams v = model::readVehicle(vehicleFile("paper"));
  SyntheticFlightConfig c;
  c.vehicle = v;
  c.excitation = excitationFor(Channel::kLat);
  c.excitation.fit_duration_s = 6.0;
  c.excitation.fade_s = 1.0;
  ChannelResult r = identifyChannel(syntheticIdentificationFlight(c));
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error.find("too short"), std::string::npos) << r.error;
  EXPECT_EQ(r.error.find('\n'), std::string::npos);
  // A tiny sweep under sensor noise: no coherence.
  c.excitation = excitationFor(Channel::kLat);
  c.excitation.amplitude = 0.0005;
  c.angle_noise_rad = 0.01;
  c.velocity_noise_mps = 0.05;
  r = identifyChannel(syntheticIdentificationFlight(c));
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error.find("too small for coherence"), std::string::npos) << r.error;
}

TEST(GainDesign, PaperTargetsOnThePaperModelGiveTableI) {
  GainDesign d = designGains(model::ModelParams{}, 0.0, DesignTargets::paper());
  const controller::Gains t;
  EXPECT_NEAR(d.gains.f1, t.f1, 2e-3);
  EXPECT_NEAR(d.gains.f2, t.f2, 2e-3);
  EXPECT_NEAR(d.gains.f3, t.f3, 2e-3);
  EXPECT_NEAR(d.gains.f4, t.f4, 2e-3);
  EXPECT_NEAR(d.gains.f5, t.f5, 2e-3);
  // DESIGN.md's full-model poles: -4.33 +- 15.76i, -16.21, -1.03 +- 2.43i, -0.85.
  double slowest = -1e9;
  for (int i = 0; i < d.xy.full_poles.size(); ++i) slowest = std::max(slowest, d.xy.full_poles[i].real());
  EXPECT_NEAR(slowest, -0.85, 0.02);
  // The heave loop's margin (7.3 dB: gain x 2.32 makes p5 - k f4 k5 = 0).
  EXPECT_NEAR(d.z.margins.gain_margin_db, 20.0 * std::log10(2.32), 0.1);
  EXPECT_NEAR(d.yaw.margins.phase_margin_deg, 90.0, 0.5);
  std::printf("Table I on the paper model:\n%s", describe(d).c_str());
  // Its x/y phase margin on the full model is 33 deg: below the 35 deg bar, so refused.
  EXPECT_NEAR(d.xy.margins.phase_margin_deg, 33.2, 0.3);
  EXPECT_NE(d.margin_failure.find("x/y loop has a phase margin of 33.2 deg"), std::string::npos) << d.margin_failure;
}

TEST(GainDesign, DesignedGainsPlaceTheTargetsOnTheHeavyVehicle) {
  const model::VehicleParams heavy = model::readVehicle(vehicleFile("heavy"));
  // Table I's targets leave the heavy vehicle's x/y loop 32 deg of phase margin (the paper's own
  // gains have 32-33 deg on the paper's model): refused; a slower, better damped target passes.
  const GainDesign table_i = designGains(heavy.model, heavy.actuator_delay_s + 0.01, DesignTargets::paper());
  EXPECT_NE(table_i.margin_failure.find("x/y loop has a phase margin"), std::string::npos) << table_i.margin_failure;
  const DesignTargets t = DesignTargets::fromBandwidth(1.1, 0.9);
  const GainDesign d = designGains(heavy.model, heavy.actuator_delay_s + 0.01, t);
  std::printf("heavy, designed:\n%s", describe(d).c_str());
  auto has = [](const Eigen::VectorXcd& p, std::complex<double> target) {
    for (int i = 0; i < p.size(); ++i)
      if (std::abs(p[i] - target) < 0.01 * std::abs(target)) return true;
    return false;
  };
  EXPECT_TRUE(has(d.xy.design_poles, t.xy[0]) && has(d.xy.design_poles, t.xy[1]));
  EXPECT_TRUE(has(d.z.design_poles, t.z[0]) && has(d.z.design_poles, t.z[1]));
  EXPECT_TRUE(has(d.yaw.design_poles, t.yaw));
  EXPECT_TRUE(d.margin_failure.empty()) << d.margin_failure;
}

TEST(GainDesign, MarginsBelowTheLimitAreRefused) {
  const GainDesign d = designGains(model::ModelParams{}, 0.035, DesignTargets::fromBandwidth(6.0, 0.7));
  EXPECT_NE(d.margin_failure.find("margins fail"), std::string::npos) << describe(d);
  EXPECT_EQ(d.margin_failure.find('\n'), std::string::npos);
}

TEST(GainDesign, PaperGainsAreClearlyWorseOnTheLighterVehicle) {
  const model::VehicleParams light = model::readVehicle(vehicleFile("light"));
  const GainDesign paper_on_light = analyseGains(controller::Gains{}, light.model, light.actuator_delay_s);
  const GainDesign paper = analyseGains(controller::Gains{}, model::ModelParams{}, 0.0);
  EXPECT_LT(paper_on_light.xy.margins.phase_margin_deg, 0.6 * paper.xy.margins.phase_margin_deg) << describe(paper_on_light);
  const GainDesign designed = designGains(light.model, light.actuator_delay_s, DesignTargets::paper());
  EXPECT_TRUE(designed.margin_failure.empty()) << designed.margin_failure;
}

TEST(GainsFile, WrittenGainsLoadAndBadFilesNameTheProblem) {
  const model::VehicleParams heavy = model::readVehicle(vehicleFile("heavy"));
  const GainDesign d = designGains(heavy.model, heavy.actuator_delay_s, DesignTargets::fromBandwidth(1.1, 0.9));
  const std::string path = testing::TempDir() + "gains_heavy.yaml";
  writeGainsFile(path, "heavy", d, heavy.model, "test");
  const controller::GainsFile g = controller::readGainsFile(path);
  EXPECT_NEAR(g.gains.f1, d.gains.f1, 1e-9);
  EXPECT_NEAR(g.gains.f5, d.gains.f5, 1e-9);
  EXPECT_NEAR(g.model.h2_pole, heavy.model.h2_pole, 1e-9);
  const controller::GainsFile paper = controller::readGainsFile(std::string(UAV_SOURCE_DIR) + "/config/gains/paper.yaml");
  EXPECT_NEAR(paper.gains.f1, -0.3059, 1e-9);
  auto expectError = [](const std::string& text, const std::string& what) {
    const std::string p = testing::TempDir() + "bad_gains.yaml";
    std::ofstream(p) << text;
    try {
      controller::readGainsFile(p);
      ADD_FAILURE() << "no error for " << text;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  expectError("f1: -0.3\nf2: -0.46\nf4: 0.07\nf5: -0.49\n", "missing key f3");
  expectError("f1: -0.3\nf2: -0.46\nf3: -0.05\nf4: 0.07\nf5: .nan\n", "f5");
  expectError("f1: 0.3\nf2: -0.46\nf3: -0.05\nf4: 0.07\nf5: -0.49\n", "x/y loop is unstable");
  expectError("f1: [", "not valid YAML");
}
