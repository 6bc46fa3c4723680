// Welch H1 estimate on simulated records of the paper's models: it matches the exact discrete
// (ZOH) response where the coherence is high, coherence is ~1 without noise and lower with it;
// bad records are refused with a line naming the problem; jittered stamps are resampled.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "uav_indoor_nav/ident/excitation.h"
#include "uav_indoor_nav/ident/frequency_response.h"
#include "uav_indoor_nav/ident/tf_fit.h"
#include "uav_indoor_nav/model/quadrotor_model.h"
#include "ident_test_util.h"

using namespace uav_indoor_nav;
using namespace uav_indoor_nav::ident;
using ident_test::sweep;
using Complex = std::complex<double>;

namespace {
constexpr double kFs = 100.0;

template <class Signal>
std::vector<double> sampled(const Signal& s) {
  std::vector<double> u(static_cast<size_t>(s.duration() * kFs));
  for (size_t k = 0; k < u.size(); ++k) u[k] = s.value(k / kFs);
  return u;
}

// y of tf driven by the held stick u (exact ZOH, as model::QuadrotorModel flies it), plus white
// noise of sigma.
std::vector<double> respond(const model::TransferFunction& tf, const std::vector<double>& u, double sigma,
                            unsigned seed = 3) {
  std::vector<double> y = simulate(tf, 0.0, u, kFs, true);
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, sigma);
  if (sigma > 0.0)
    for (double& v : y) v += noise(rng);
  return y;
}

// The exact response of the ZOH-discretised tf at f: C (zI - A)^-1 B + D, z = e^{j 2 pi f / fs}.
Complex discreteResponse(const model::TransferFunction& tf, double f_hz) {
  const model::StateSpace d = model::discretizeZoh(model::toStateSpace(tf), 1.0 / kFs);
  const Complex z = std::polar(1.0, 2.0 * M_PI * f_hz / kFs);
  const Eigen::MatrixXcd zi_a = z * Eigen::MatrixXcd::Identity(d.order(), d.order()) - d.A.cast<Complex>();
  return (d.C.cast<Complex>() * zi_a.inverse() * d.B.cast<Complex>())(0, 0) + d.D(0, 0);
}

double median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// Largest |H / H_exact - 1| over the points with coherence >= min_coherence; counts them.
double worstError(const FrequencyResponse& fr, const model::TransferFunction& tf, double min_coherence,
                  int* used) {
  double worst = 0.0;
  *used = 0;
  for (size_t k = 0; k < fr.f_hz.size(); ++k) {
    if (fr.coherence[k] < min_coherence) continue;
    ++*used;
    worst = std::max(worst, std::abs(fr.h[k] / discreteResponse(tf, fr.f_hz[k]) - 1.0));
  }
  return worst;
}

}  // namespace

TEST(FrequencyResponse, SweepOnH1MatchesTheDiscreteModel) {
  const model::TransferFunction h1 = model::ModelParams{}.h1;
  // The sweep goes an octave beyond the band each side: near its ends the estimate is biased.
  const std::vector<double> u = sampled(FrequencySweep(sweep(0.05, 8.0, 120.0)));
  SpectralConfig c;  // 2048-sample segments at 75 % overlap, 60 points in 0.1 .. 5 Hz
  const FrequencyResponse fr = estimateFrequencyResponse(u, respond(h1, u, 0.0), c);
  ASSERT_TRUE(fr.ok()) << fr.error;
  ASSERT_EQ(fr.f_hz.size(), 60u);
  EXPECT_DOUBLE_EQ(fr.f_hz.front(), 0.1);
  EXPECT_NEAR(fr.f_hz.back(), 5.0, 1e-12);
  EXPECT_EQ(fr.segments, 21);  // ceil((12000 - 2048) / 512) + 1
  int used = 0;
  const double worst = worstError(fr, h1, 0.99, &used);
  std::printf(
      "[ figures  ] H1 sweep, no noise: median coherence %.5f, %d/60 points >= 0.99, worst |H/H_exact - 1| "
      "%.4f\n",
      median(fr.coherence), used, worst);
  EXPECT_GT(median(fr.coherence), 0.99);
  EXPECT_GE(used, 50);
  EXPECT_LT(worst, 0.02);
}

TEST(FrequencyResponse, NoiseLowersCoherenceOnPrbs) {
  const model::TransferFunction h1 = model::ModelParams{}.h1;
  PrbsConfig p;
  p.amplitude = 0.2;
  p.duration_s = 180.0;
  const std::vector<double> u = sampled(Prbs(p));
  SpectralConfig c;
  double last_median = 1.01;
  int last_used = 61;
  for (double sigma : {0.0, 0.01, 0.04}) {  // rad, on a roll of 0.035 rad RMS
    const FrequencyResponse fr = estimateFrequencyResponse(u, respond(h1, u, sigma), c);
    ASSERT_TRUE(fr.ok()) << fr.error;
    int used = 0;
    const double worst = worstError(fr, h1, 0.9, &used);
    const double m = median(fr.coherence);
    std::printf(
        "[ figures  ] H1 PRBS, noise %.3f rad: median coherence %.4f, min %.4f, %d/60 points >= 0.9, "
        "worst |H/H_exact - 1| there %.4f\n",
        sigma, m, *std::min_element(fr.coherence.begin(), fr.coherence.end()), used, worst);
    if (sigma == 0.0) {
      EXPECT_GT(m, 0.99);
      EXPECT_EQ(used, 60);
    }
    EXPECT_LT(m, last_median);
    EXPECT_LT(used, last_used);
    EXPECT_LT(worst, 0.1);
    last_median = m;
    last_used = used;
  }
  EXPECT_LE(last_used, 45);  // the roll-off above 2 Hz drowns
}

TEST(FrequencyResponse, DriftingIntegratorOutputOnDifferences) {
  // H4: yaw stick -> yaw, K/s. The yaw wanders off after the sweep's first slow half cycles;
  // on the record itself that leaks into the lowest octaves, on differences much less.
  const model::TransferFunction h4{{model::ModelParams{}.h4_gain}, {1.0, 0.0}};
  const std::vector<double> u = sampled(FrequencySweep(sweep(0.05, 8.0, 120.0))), y = respond(h4, u, 0.0);
  SpectralConfig c;
  const FrequencyResponse plain = estimateFrequencyResponse(u, y, c);
  c.difference = true;
  const FrequencyResponse fr = estimateFrequencyResponse(u, y, c);
  ASSERT_TRUE(fr.ok()) << fr.error;
  int used = 0;
  double worst = 0.0, worst_plain = 0.0;  // on the points where the differences are coherent
  for (size_t k = 0; k < fr.f_hz.size(); ++k) {
    if (fr.coherence[k] < 0.99) continue;
    ++used;
    const Complex exact = discreteResponse(h4, fr.f_hz[k]);
    worst = std::max(worst, std::abs(fr.h[k] / exact - 1.0));
    worst_plain = std::max(worst_plain, std::abs(plain.h[k] / exact - 1.0));
  }
  std::printf(
      "[ figures  ] H4 sweep, %d/60 points >= 0.99 on differences; worst |H/H_exact - 1| there: "
      "differences %.4f, record %.4f\n",
      used, worst, worst_plain);
  EXPECT_GE(used, 40);
  EXPECT_LT(worst, 0.01);
  EXPECT_GT(worst_plain, 3.0 * worst);
}

TEST(FrequencyResponse, ClosedLoopInstrumentRemovesTheFeedbackBias) {
  // H5's climb sense, G = 13.35 / (s + 2.32), under a proportional climb-rate hold u = r - K y
  // with K = 0.5, the output disturbed by low-passed noise d (gusts, ground effect) that the
  // feedback carries into u. Syu / Suu then tends to -1 / K where d dominates r's share of y;
  // the excitation r as instrument, Sry / Sru, stays on G (the exact ZOH response).
  const model::TransferFunction g{{13.35}, {1.0, 2.32}};
  const model::StateSpace d = model::discretizeZoh(model::toStateSpace(g), 1.0 / kFs);
  PrbsConfig p;
  p.amplitude = 0.2;
  p.duration_s = 1200.0;
  const std::vector<double> r = sampled(Prbs(p));
  std::mt19937 rng(29);
  std::normal_distribution<double> white(0.0, 1.0);
  const double k_fb = 0.5, alpha = std::exp(-2.0 * M_PI * 0.5 / kFs);  // d: 0.5 Hz low pass
  std::vector<double> u(r.size()), y(r.size());
  Eigen::VectorXd x = Eigen::VectorXd::Zero(d.order());
  double dist = 0.0;
  for (size_t k = 0; k < r.size(); ++k) {
    dist = alpha * dist + (1.0 - alpha) * 0.6 * white(rng);
    y[k] = (d.C * x)(0) + dist + 0.01 * white(rng);  // and a little sensor noise
    u[k] = r[k] - k_fb * y[k];
    x = d.A * x + d.B.col(0) * u[k];
  }
  SpectralConfig c;  // 10 s segments: many to average (the instrument's variance), band from 0.2 Hz
  c.segment_samples = 1000;
  c.f_min_hz = 0.2;
  const FrequencyResponse open = estimateFrequencyResponse(u, y, c);
  const FrequencyResponse iv = estimateFrequencyResponse(r, u, y, c);
  ASSERT_TRUE(open.ok()) << open.error;
  ASSERT_TRUE(iv.ok()) << iv.error;
  ASSERT_EQ(iv.input_coherence.size(), iv.f_hz.size());
  EXPECT_TRUE(open.input_coherence.empty());
  std::vector<double> err_open, err_iv;
  for (size_t k = 0; k < iv.f_hz.size(); ++k) {
    if (iv.coherence[k] < 0.6) continue;
    const Complex exact = discreteResponse(g, iv.f_hz[k]);
    err_iv.push_back(std::abs(iv.h[k] / exact - 1.0));
    err_open.push_back(std::abs(open.h[k] / exact - 1.0));
  }
  ASSERT_GE(err_iv.size(), 20u);
  const double worst_iv = *std::max_element(err_iv.begin(), err_iv.end()),
               worst_err_open = *std::max_element(err_open.begin(), err_open.end());
  std::printf(
      "[ figures  ] closed loop, %zu/60 points with r -> y coherence >= 0.6: |H/G - 1| median %.4f worst "
      "%.4f with Sry/Sru; median %.3f worst %.3f with Syu/Suu; Syu/Suu at 0.2 Hz %.3f (G %.3f) (-1/K = %.1f)\n",
      err_iv.size(), median(err_iv), worst_iv, median(err_open), worst_err_open, open.h.front().real(),
      discreteResponse(g, open.f_hz.front()).real(), -1.0 / k_fb);
  EXPECT_LT(median(err_iv), 0.04);
  EXPECT_LT(worst_iv, 0.1);
  EXPECT_GT(worst_err_open, 0.3);
  EXPECT_GT(median(err_open), 3.0 * median(err_iv));
  // Where d dominates (the lowest points), Syu / Suu is pulled from G towards -1 / K.
  const Complex g_low = discreteResponse(g, open.f_hz.front()), inverse(-1.0 / k_fb, 0.0);
  EXPECT_LT(std::abs(open.h.front() - inverse), 0.8 * std::abs(g_low - inverse));

  // Errors name the instrument.
  EXPECT_EQ(estimateFrequencyResponse(std::vector<double>(u.size(), 0.0), u, y, c).error,
            "r is constant (no excitation)");
  EXPECT_EQ(estimateFrequencyResponse(std::vector<double>(10, 0.0), u, y, c).error,
            "r has 10 samples, u has 120000 samples, y 120000");
}

TEST(FrequencyResponse, BadRecordsNamed) {
  const SpectralConfig c;
  std::vector<double> u = sampled(FrequencySweep(sweep(0.05, 8.0, 60.0))), y = u;
  auto error = [&](const std::vector<double>& a, const std::vector<double>& b, const SpectralConfig& cc) {
    return estimateFrequencyResponse(a, b, cc).error;
  };
  EXPECT_EQ(error(u, y, c), "");
  EXPECT_EQ(error(u, std::vector<double>(y.begin(), y.end() - 1), c), "u has 6000 samples, y 5999");
  const std::vector<double> short_u(u.begin(), u.begin() + 3000);
  EXPECT_EQ(error(short_u, short_u, c),
            "only 3000 samples, need 2 x segment_samples = 4096 (coherence needs several segments)");
  y[17] = std::nan("");
  EXPECT_EQ(error(u, y, c), "y[17] is not finite");
  EXPECT_EQ(error(std::vector<double>(u.size(), 0.2), u, c), "u is constant (no input power)");
  std::vector<double> ramp(u.size());
  for (size_t k = 0; k < ramp.size(); ++k) ramp[k] = 1e-3 * k;  // the line removal takes all of it
  EXPECT_NE(error(ramp, u, c).find("u has no power in [0.1"), std::string::npos) << error(ramp, u, c);
  SpectralConfig bad = c;
  bad.f_max_hz = 50.0;
  EXPECT_NE(error(u, u, bad).find("f_max_hz = 50"), std::string::npos) << error(u, u, bad);
  bad = c;
  bad.f_min_hz = 0.05;
  EXPECT_NE(error(u, u, bad).find("f_min_hz = 0.05"), std::string::npos) << error(u, u, bad);
  EXPECT_NE(error(u, u, bad).find("2 fs / segment_samples = 0.097"), std::string::npos) << error(u, u, bad);
}

TEST(Resample, JitteredStampsOntoTheGrid) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> jitter(-0.003, 0.003);
  std::vector<double> t, v;
  for (int i = 0; i < 2000; ++i) {
    t.push_back(10.0 + 0.01 * i + jitter(rng));
    v.push_back(std::sin(2.0 * M_PI * t.back()));
  }
  const UniformSeries r = resampleUniform(t, v, 10.5, 29.5, kFs, 0.05);
  ASSERT_TRUE(r.ok()) << r.error;
  ASSERT_EQ(r.values.size(), 1901u);
  double worst = 0.0;
  for (size_t k = 0; k < r.values.size(); ++k)
    worst = std::max(worst, std::abs(r.values[k] - std::sin(2.0 * M_PI * (10.5 + k / kFs))));
  EXPECT_LT(worst, 2e-3);  // linear interpolation of a 1 Hz sine over <= 16 ms
}

TEST(Resample, RefusesGapsAndBadStamps) {
  std::vector<double> t, v;
  for (int i = 0; i < 1000; ++i) {
    if (i >= 400 && i < 430) continue;  // 0.3 s dropout after t = 3.99 s
    t.push_back(0.01 * i);
    v.push_back(i);
  }
  EXPECT_EQ(resampleUniform(t, v, 0.0, 9.0, kFs, 0.1).error,
            "gap of 0.310000 s at t = 3.990000 s exceeds max_gap_s = 0.100000");
  EXPECT_TRUE(resampleUniform(t, v, 0.0, 9.0, kFs, 0.5).ok());
  EXPECT_TRUE(resampleUniform(t, v, 4.5, 9.0, kFs, 0.1).ok());  // after the gap
  EXPECT_NE(resampleUniform(t, v, 0.0, 12.0, kFs, 0.5).error.find("not inside the stamps"),
            std::string::npos);
  std::vector<double> t_back = t;
  t_back[10] = t_back[9];
  EXPECT_EQ(resampleUniform(t_back, v, 0.0, 9.0, kFs, 0.5).error,
            "stamps not increasing at t[10] = 0.090000");
  v.pop_back();
  EXPECT_EQ(resampleUniform(t, v, 0.0, 9.0, kFs, 0.5).error, "stamps have 970 entries, values 969");
}
