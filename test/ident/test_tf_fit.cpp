// Fits of the paper's structures to records flown on model::QuadrotorModel (the simulator's
// vehicle) with the paper's numbers and with config/vehicles/airframe_a.yaml (10-20 % off,
// 15 ms actuator delay): poles and DC gain within 5 % of the truth, VAF >= 95 % on held-out
// records, with and without output noise; too few coherent points are refused.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "uav_indoor_nav/ident/excitation.h"
#include "uav_indoor_nav/ident/frequency_response.h"
#include "uav_indoor_nav/ident/tf_fit.h"
#include "uav_indoor_nav/model/vehicle.h"
#include "ident_test_util.h"

using namespace uav_indoor_nav;
using namespace uav_indoor_nav::ident;
using ident_test::H1Truth;
using ident_test::rel;
using ident_test::sweep;
using ident_test::truthOf;

namespace {
constexpr double kFs = 100.0;

template <class Signal>
std::vector<double> sampled(const Signal& s) {
  std::vector<double> u(static_cast<size_t>(s.duration() * kFs));
  for (size_t k = 0; k < u.size(); ++k) u[k] = s.value(k / kFs);
  return u;
}

std::vector<double> prbs(unsigned seed, double duration, double bit_period = 0.05) {
  PrbsConfig c;
  c.seed = seed;
  c.duration_s = duration;
  c.bit_period_s = bit_period;
  c.amplitude = 0.2;
  return sampled(Prbs(c));
}

enum class Pair { kStickToRoll, kRollToVelocity, kPedalToYaw, kCollectiveToDownVelocity };  // input -> output

struct Record {
  std::vector<double> u, y;
};

// Flies the stick sequence (100 Hz, held) into one channel of the vehicle, stepped at 200 Hz
// with the stick delayed by delay_s (a multiple of 5 ms), and records the pair at 100 Hz (for
// kRollToVelocity the input is the roll the lateral stick gives), white noise of sigma on the
// output.
Record fly(const model::ModelParams& p, Pair ch, const std::vector<double>& stick, double delay_s = 0.0,
           double sigma = 0.0, unsigned seed = 11) {
  model::QuadrotorModel m(p, 0.005);
  const long lag = std::lround(delay_s / 0.005);
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, sigma);
  Record r;
  double yaw = 0.0;  // unwrapped
  for (size_t k = 0; k < stick.size(); ++k) {
    r.u.push_back(ch == Pair::kRollToVelocity ? m.roll() : stick[k]);
    const double out = ch == Pair::kStickToRoll      ? m.roll()
                       : ch == Pair::kRollToVelocity ? m.velocityNed().y()  // yaw 0: east is right
                       : ch == Pair::kPedalToYaw     ? yaw
                                                     : m.velocityNed().z();
    r.y.push_back(out + (sigma > 0.0 ? noise(rng) : 0.0));
    for (long j = 2 * static_cast<long>(k); j < 2 * static_cast<long>(k) + 2; ++j) {
      const double s = j - lag >= 0 ? stick[(j - lag) / 2] : 0.0;
      model::StickInput in;
      if (ch == Pair::kPedalToYaw)
        in.ped = s;
      else if (ch == Pair::kCollectiveToDownVelocity)
        in.col = s;
      else
        in.lat = s;
      const double yaw0 = m.yaw();
      m.step(in);
      yaw += std::remainder(m.yaw() - yaw0, 2.0 * M_PI);
    }
  }
  return r;
}

FrequencyResponse response(const Record& r, double f_min, double f_max, int segment = 2048,
                           bool difference = false) {
  SpectralConfig c;
  c.f_min_hz = f_min;
  c.f_max_hz = f_max;
  c.segment_samples = segment;
  c.difference = difference;
  return estimateFrequencyResponse(r.u, r.y, c);
}

// Fits H1 to a record and checks it against the truth; returns the held-out VAF.
double checkH1(const char* what, const Record& id, const Record& held_out, const H1Truth& t, bool fit_delay,
               double true_delay, double tol) {
  FitConfig c;
  c.fit_delay = fit_delay;
  const TfFit f = fitTransferFunction(response(id, 0.1, 5.0), c);
  EXPECT_TRUE(f.ok()) << f.error;
  const double vaf = varianceAccountedFor(held_out.y, simulate(f, held_out.u));
  std::printf(
      "[ figures  ] %s: wn %.3f (%.3f) zeta %.4f (%.4f) poles %.3f (%.3f) %.3f (%.3f) dc %.4f (%.4f) "
      "delay %.1f ms (%.1f), %d points, cost %.3g, VAF %.2f %%\n",
      what, f.natural_frequency.value, t.wn, f.damping.value, t.zeta, f.slow_pole.value, t.slow,
      f.fast_pole.value, t.fast, f.dc_gain, t.dc, 1e3 * f.delay.value, 1e3 * true_delay, f.points, f.cost,
      vaf);
  EXPECT_LT(rel(f.natural_frequency.value, t.wn), tol) << what;
  EXPECT_LT(rel(f.damping.value, t.zeta), tol) << what;
  EXPECT_LT(rel(f.slow_pole.value, t.slow), tol) << what;
  EXPECT_LT(rel(f.fast_pole.value, t.fast), tol) << what;
  EXPECT_LT(rel(f.dc_gain, t.dc), tol) << what;
  if (fit_delay) {
    EXPECT_NEAR(f.delay.value, true_delay, 0.003) << what;
  }
  for (const Estimate* e : {&f.natural_frequency, &f.damping, &f.slow_pole, &f.fast_pole, &f.gain})
    EXPECT_TRUE(e->lo95 <= e->value && e->value <= e->hi95) << what;
  return vaf;
}
}  // namespace

TEST(TfFit, SimulateIsTheVehicleModel) {
  // simulate() on the true H1 reproduces QuadrotorModel's roll exactly; with a 15 ms delay
  // (1.5 samples, stepped as two 5 ms halves in the vehicle) to a small fraction.
  const model::ModelParams p;
  const std::vector<double> u = prbs(2, 30.0);
  for (double delay : {0.0, 0.015}) {
    const Record r = fly(p, Pair::kStickToRoll, u, delay);
    const std::vector<double> y = simulate(p.h1, delay, u, kFs, true);
    double worst = 0.0, rms = 0.0;
    for (size_t k = 0; k < y.size(); ++k) {
      worst = std::max(worst, std::abs(y[k] - r.y[k]));
      rms += r.y[k] * r.y[k] / y.size();
    }
    std::printf(
        "[ figures  ] simulate vs QuadrotorModel roll, delay %.0f ms: worst %.2e rad (roll RMS %.3f rad)\n",
        1e3 * delay, worst, std::sqrt(rms));
    EXPECT_LT(worst, delay == 0.0 ? 1e-9 : 0.01 * std::sqrt(rms));
  }
}

TEST(TfFit, H1PaperFromSweep) {
  const model::ModelParams p;
  const H1Truth t = truthOf(p.h1);
  const std::vector<double> u = sampled(FrequencySweep(sweep(0.05, 8.0, 150.0))), held = prbs(9, 60.0);
  const double vaf = checkH1("H1 paper, sweep, no noise", fly(p, Pair::kStickToRoll, u),
                             fly(p, Pair::kStickToRoll, held), t, false, 0.0, 0.02);
  EXPECT_GT(vaf, 99.0);
  // Output noise 0.01 rad (about 6 x the 0.1 deg AHRS floor of DESIGN.md) on the record, the
  // floor on the held-out one (the VAF then measures the model, not the noise).
  const double vaf_noisy =
      checkH1("H1 paper, sweep, noise 0.01 rad", fly(p, Pair::kStickToRoll, u, 0.0, 0.01),
              fly(p, Pair::kStickToRoll, held, 0.0, 0.00175, 12), t, false, 0.0, 0.05);
  EXPECT_GT(vaf_noisy, 95.0);
}

TEST(TfFit, H1AirframeWithActuatorDelayFromPrbs) {
  const model::VehicleParams v =
      model::readVehicle(std::string(UAV_SOURCE_DIR) + "/config/vehicles/airframe_a.yaml");
  const H1Truth t = truthOf(v.model.h1);
  const double delay = v.actuator_delay_s;  // 15 ms
  const Record id = fly(v.model, Pair::kStickToRoll, prbs(4, 180.0), delay, 0.005);
  const Record held = fly(v.model, Pair::kStickToRoll, prbs(5, 60.0), delay, 0.005, 13);
  const double vaf =
      checkH1("H1 airframe_a, PRBS, noise 0.005 rad, delay fitted", id, held, t, true, delay, 0.05);
  EXPECT_GT(vaf, 95.0);
  // Without the delay term the poles absorb the 15 ms: reported, not required to be within 5 %.
  FitConfig c;
  const TfFit f = fitTransferFunction(response(id, 0.1, 5.0), c);
  ASSERT_TRUE(f.ok()) << f.error;
  std::printf(
      "[ figures  ] H1 airframe_a, delay not fitted: wn %+.1f %% zeta %+.1f %% poles %+.1f %% %+.1f %% "
      "dc %+.1f %%, cost %.3g, VAF %.2f %%\n",
      100 * (f.natural_frequency.value / t.wn - 1), 100 * (f.damping.value / t.zeta - 1),
      100 * (f.slow_pole.value / t.slow - 1), 100 * (f.fast_pole.value / t.fast - 1),
      100 * (f.dc_gain / t.dc - 1), f.cost, varianceAccountedFor(held.y, simulate(f, held.u)));
}

TEST(TfFit, H2AngleToVelocity) {
  // The angle is a sampled continuous signal (input_held false); the velocity drifts over the
  // 0.095 1/s pole, so the estimate runs on differences; long segments for the low band.
  const model::ModelParams p;
  const std::vector<double> u = sampled(FrequencySweep(sweep(0.01, 2.0, 400.0)));
  for (double sigma : {0.0, 0.02}) {
    const Record id = fly(p, Pair::kRollToVelocity, u, 0.0, sigma);
    const Record held = fly(p, Pair::kRollToVelocity, prbs(6, 120.0, 0.5), 0.0, sigma, 14);
    FitConfig c;
    c.structure = TfStructure::kFirstOrder;
    c.input_held = false;
    const TfFit f = fitTransferFunction(response(id, 0.025, 1.0, 8192, true), c);
    ASSERT_TRUE(f.ok()) << f.error;
    const double vaf = varianceAccountedFor(held.y, simulate(f, held.u));
    std::printf(
        "[ figures  ] H2, noise %.2f m/s: K %.4f [%.4f, %.4f] (%.4f) a %.5f [%.5f, %.5f] (%.5f) dc %.2f "
        "(%.2f), %d points, VAF %.2f %%\n",
        sigma, f.gain.value, f.gain.lo95, f.gain.hi95, p.h2_gain, f.pole.value, f.pole.lo95, f.pole.hi95,
        p.h2_pole, f.dc_gain, p.h2_gain / p.h2_pole, f.points, vaf);
    EXPECT_LT(rel(f.gain.value, p.h2_gain), 0.05);
    EXPECT_LT(rel(f.pole.value, p.h2_pole), 0.05);
    EXPECT_LT(rel(f.dc_gain, p.h2_gain / p.h2_pole), 0.05);
    EXPECT_GT(vaf, 95.0);
  }
}

TEST(TfFit, H4YawIntegrator) {
  const model::ModelParams p;
  const Record id = fly(p, Pair::kPedalToYaw, sampled(FrequencySweep(sweep(0.05, 8.0, 120.0))), 0.0, 0.01);
  const Record held = fly(p, Pair::kPedalToYaw, prbs(7, 60.0), 0.0, 0.01, 15);
  FitConfig c;
  c.structure = TfStructure::kIntegrator;
  const TfFit f = fitTransferFunction(response(id, 0.1, 5.0, 2048, true), c);
  ASSERT_TRUE(f.ok()) << f.error;
  const double vaf = varianceAccountedFor(held.y, simulate(f, held.u));
  std::printf("[ figures  ] H4, noise 0.01 rad: K %.4f [%.4f, %.4f] (%.4f), %d points, VAF %.2f %%\n",
              f.gain.value, f.gain.lo95, f.gain.hi95, p.h4_gain, f.points, vaf);
  EXPECT_LT(rel(f.gain.value, p.h4_gain), 0.05);
  EXPECT_DOUBLE_EQ(f.dc_gain, f.gain.value);
  ASSERT_EQ(f.poles().size(), 1u);
  EXPECT_EQ(f.poles()[0], 0.0);
  EXPECT_GT(vaf, 95.0);
}

TEST(TfFit, H5CollectiveToDownVelocityNegativeGain) {
  const model::VehicleParams v =
      model::readVehicle(std::string(UAV_SOURCE_DIR) + "/config/vehicles/airframe_a.yaml");
  const model::ModelParams& p = v.model;
  const Record id =
      fly(p, Pair::kCollectiveToDownVelocity, sampled(FrequencySweep(sweep(0.05, 8.0, 120.0))), 0.0, 0.05);
  const Record held = fly(p, Pair::kCollectiveToDownVelocity, prbs(8, 60.0), 0.0, 0.05, 16);
  FitConfig c;
  c.structure = TfStructure::kFirstOrder;
  const TfFit f = fitTransferFunction(response(id, 0.1, 5.0), c);
  ASSERT_TRUE(f.ok()) << f.error;
  const double vaf = varianceAccountedFor(held.y, simulate(f, held.u));
  std::printf(
      "[ figures  ] H5 airframe_a, noise 0.05 m/s: K %.3f [%.3f, %.3f] (%.3f) a %.4f [%.4f, %.4f] (%.4f), "
      "%d points, VAF %.2f %%\n",
      f.gain.value, f.gain.lo95, f.gain.hi95, p.h5_gain, f.pole.value, f.pole.lo95, f.pole.hi95, p.h5_pole,
      f.points, vaf);
  EXPECT_LT(f.gain.value, 0.0);
  EXPECT_LT(rel(f.gain.value, p.h5_gain), 0.05);
  EXPECT_LT(rel(f.pole.value, p.h5_pole), 0.05);
  EXPECT_LT(rel(f.dc_gain, p.h5_gain / p.h5_pole), 0.05);
  EXPECT_GT(vaf, 95.0);
}

TEST(TfFit, IntervalsCoverTheTruth) {
  // H5 with 20 noise seeds: the 95 % intervals hold the true gain and pole most of the time
  // (the spectral estimate's own bias of a few 0.1 % is not in them).
  const model::ModelParams p;
  const Record clean =
      fly(p, Pair::kCollectiveToDownVelocity, sampled(FrequencySweep(sweep(0.05, 8.0, 120.0))));
  std::mt19937 rng(17);
  std::normal_distribution<double> noise(0.0, 0.2);
  int gain_in = 0, pole_in = 0;
  for (int i = 0; i < 20; ++i) {
    Record r = clean;
    for (double& v : r.y) v += noise(rng);
    FitConfig c;
    c.structure = TfStructure::kFirstOrder;
    const TfFit f = fitTransferFunction(response(r, 0.1, 5.0), c);
    ASSERT_TRUE(f.ok()) << f.error;
    gain_in += f.gain.lo95 <= p.h5_gain && p.h5_gain <= f.gain.hi95;
    pole_in += f.pole.lo95 <= p.h5_pole && p.h5_pole <= f.pole.hi95;
  }
  std::printf(
      "[ figures  ] H5, noise 0.2 m/s, 20 seeds: 95 %% interval holds the gain %d, the pole %d times\n",
      gain_in, pole_in);
  EXPECT_GE(gain_in, 15);
  EXPECT_GE(pole_in, 15);
}

TEST(TfFit, RefusesTooFewCoherentPoints) {
  // The output is noise unrelated to the input: nothing is coherent.
  const std::vector<double> u = prbs(3, 120.0);
  std::mt19937 rng(21);
  std::normal_distribution<double> noise(0.0, 0.1);
  Record r{u, std::vector<double>(u.size())};
  for (double& v : r.y) v = noise(rng);
  const TfFit f = fitTransferFunction(response(r, 0.1, 5.0), FitConfig{});
  EXPECT_FALSE(f.ok());
  EXPECT_NE(f.error.find("points have coherence >= 0.6"), std::string::npos) << f.error;
  EXPECT_NE(f.error.find("needs 10"), std::string::npos) << f.error;
  EXPECT_TRUE(simulate(f, u).empty());

  FrequencyResponse bad;
  bad.error = "u is constant (no input power)";
  EXPECT_EQ(fitTransferFunction(bad, FitConfig{}).error,
            "frequency response: u is constant (no input power)");
  FitConfig c;
  c.min_coherence = 1.0;
  EXPECT_NE(fitTransferFunction(bad, c).error.find("min_coherence = 1"), std::string::npos);
}

TEST(TfFit, TransferFunctionAndPolesOfTheFit) {
  TfFit f;
  f.structure = TfStructure::kFourthOrder;
  const H1Truth t = truthOf(model::ModelParams{}.h1);
  f.gain.value = 9688.0;
  f.natural_frequency.value = t.wn;
  f.damping.value = t.zeta;
  f.slow_pole.value = t.slow;
  f.fast_pole.value = t.fast;
  const model::TransferFunction tf = f.transferFunction(), paper = model::ModelParams{}.h1;
  ASSERT_EQ(tf.den.size(), 5u);
  for (size_t i = 0; i < 5; ++i) EXPECT_NEAR(tf.den[i], paper.den[i], 2e-3 * paper.den[i]) << i;
  const std::vector<std::complex<double>> poles = f.poles();
  EXPECT_NEAR(poles[0].real(), -4.0977, 1e-3);
  EXPECT_NEAR(std::abs(poles[0].imag()), 15.8272, 1e-3);
  EXPECT_NEAR(poles[2].real(), -3.7433, 1e-3);
  EXPECT_NEAR(poles[3].real(), -15.7414, 1e-3);
}

TEST(Vaf, PercentOfVarianceExplained) {
  const std::vector<double> y{1.0, -1.0, 1.0, -1.0};
  EXPECT_DOUBLE_EQ(varianceAccountedFor(y, y), 100.0);
  EXPECT_DOUBLE_EQ(varianceAccountedFor(y, {0.5, -0.5, 0.5, -0.5}), 75.0);
  EXPECT_DOUBLE_EQ(varianceAccountedFor(y, {1.5, -0.5, 1.5, -0.5}), 100.0);  // an offset is not variance
  EXPECT_TRUE(std::isnan(varianceAccountedFor(y, {1.0})));
  EXPECT_TRUE(std::isnan(varianceAccountedFor({2.0, 2.0}, {1.0, 3.0})));
}
