// Excitation: the sweep's instantaneous frequency runs f0 -> f1 exponentially and fades in and
// out; the PRBS is a maximum-length sequence of +-amplitude; the excursion box.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "uav_indoor_nav/ident/excitation.h"

using namespace uav_indoor_nav::ident;

TEST(FrequencySweep, InstantaneousFrequencyFromStartToEnd) {
  SweepConfig c;  // 0.1 .. 5 Hz over 90 s, 2 s fade
  const FrequencySweep sweep(c);
  EXPECT_DOUBLE_EQ(sweep.frequency(0.0), 0.1);
  EXPECT_NEAR(sweep.frequency(c.duration_s), 5.0, 1e-12);
  EXPECT_NEAR(sweep.frequency(0.5 * c.duration_s), std::sqrt(0.1 * 5.0),
              1e-12);  // exponential: geometric mean
  // Frequency from the zero crossings (half periods) matches frequency(t) everywhere, fades
  // included; the crossings count the cycles, f0 T (f1/f0 - 1) / ln(f1/f0) = 112.7.
  const double dt = 1e-4;
  double last_crossing = -1.0, last_f = 0.0, worst = 0.0;
  int crossings = 0;
  for (double t = dt; t <= c.duration_s; t += dt) {
    const double a = sweep.value(t - dt), b = sweep.value(t);
    if (!((a < 0.0) != (b < 0.0)) || a == 0.0) continue;
    const double crossing = t - dt + dt * a / (a - b);
    ++crossings;
    if (last_crossing > 0.0) {
      last_f = 0.5 / (crossing - last_crossing);
      worst = std::max(worst, std::abs(last_f / sweep.frequency(0.5 * (crossing + last_crossing)) - 1.0));
    }
    last_crossing = crossing;
  }
  EXPECT_LT(worst, 0.01);
  EXPECT_NEAR(last_f, 5.0, 0.05);
  EXPECT_NEAR(crossings, 2 * 0.1 * 90.0 * 49.0 / std::log(50.0), 1.0);
}

TEST(FrequencySweep, FadesInAndOutWithinAmplitude) {
  SweepConfig c;
  c.amplitude = 0.3;
  const FrequencySweep sweep(c);
  EXPECT_EQ(sweep.value(0.0), 0.0);
  EXPECT_NEAR(sweep.value(c.duration_s), 0.0, 1e-12);
  EXPECT_EQ(sweep.value(-1.0), 0.0);
  EXPECT_EQ(sweep.value(c.duration_s + 1.0), 0.0);
  double peak_fade = 0.0, peak = 0.0;
  for (double t = 0.0; t <= c.duration_s; t += 1e-3) {
    const double v = std::abs(sweep.value(t));
    EXPECT_LE(v, c.amplitude + 1e-12);
    if (t < 0.5)
      peak_fade = std::max(peak_fade, v);
    else
      peak = std::max(peak, v);
  }
  EXPECT_LT(peak_fade, 0.15 * c.amplitude);  // 0.5 s into a 2 s fade: 0.5 (1 - cos(pi / 4)) = 0.146
  EXPECT_GT(peak, 0.999 * c.amplitude);
}

TEST(FrequencySweep, BadParametersNamed) {
  SweepConfig c;
  EXPECT_EQ(c.check(), "");
  c.f0_hz = 6.0;
  EXPECT_NE(c.check().find("f0_hz = 6"), std::string::npos) << c.check();
  EXPECT_THROW(FrequencySweep{c}, std::invalid_argument);
  c = SweepConfig{};
  c.f1_hz = 80.0;
  EXPECT_NE(c.check().find("f1_hz = 80"), std::string::npos) << c.check();
  c = SweepConfig{};
  c.fade_s = 50.0;
  EXPECT_NE(c.check().find("fade_s = 50"), std::string::npos) << c.check();
  c = SweepConfig{};
  c.amplitude = std::nan("");
  EXPECT_NE(c.check().find("amplitude = nan outside (0"), std::string::npos) << c.check();
}

TEST(Prbs, MaximumLengthSequenceOfPlusMinusAmplitude) {
  PrbsConfig c;
  c.bit_period_s = 0.01;
  c.amplitude = 0.15;
  c.duration_s = 32767 * 2 * c.bit_period_s;  // two periods of the 15-bit register
  const Prbs prbs(c);
  double sum = 0.0;
  int changes = 0;
  for (int i = 0; i < 32767; ++i) {
    const double v = prbs.value((i + 0.5) * c.bit_period_s);
    ASSERT_EQ(std::abs(v), c.amplitude);
    EXPECT_EQ(v, prbs.value((i + 0.01) * c.bit_period_s));         // held over the bit
    EXPECT_EQ(v, prbs.value((i + 32767 + 0.5) * c.bit_period_s));  // period 2^15 - 1
    if (i > 0 && v != prbs.value((i - 0.5) * c.bit_period_s)) ++changes;
    sum += v;
  }
  EXPECT_NEAR(sum / 32767, c.amplitude / 32767, 1e-12);  // one more +1 than -1 in a full period
  EXPECT_NEAR(changes / 32767.0, 0.5, 0.01);
  EXPECT_EQ(prbs.value(c.duration_s), 0.0);
  EXPECT_EQ(prbs.value(-0.1), 0.0);
}

TEST(Prbs, SeededMeanNearZero) {
  PrbsConfig c;  // 90 s of 50 ms bits: 1800 bits
  double mean_a = 0.0;
  int differ = 0;
  PrbsConfig d = c;
  d.seed = 7;
  const Prbs a(c), a2(c), b(d);
  for (double t = 0.025; t < c.duration_s; t += c.bit_period_s) {
    mean_a += a.value(t);
    EXPECT_EQ(a.value(t), a2.value(t));
    if (a.value(t) != b.value(t)) ++differ;
  }
  mean_a /= c.duration_s / c.bit_period_s;
  EXPECT_LT(std::abs(mean_a), 0.1 * c.amplitude);
  EXPECT_GT(differ, 500);
}

TEST(Prbs, BadParametersNamed) {
  PrbsConfig c;
  EXPECT_EQ(c.check(), "");
  c.bit_period_s = 0.0;
  EXPECT_NE(c.check().find("bit_period_s = 0"), std::string::npos) << c.check();
  EXPECT_THROW(Prbs{c}, std::invalid_argument);
  c = PrbsConfig{};
  c.amplitude = 1.5;
  EXPECT_NE(c.check().find("amplitude = 1.5"), std::string::npos) << c.check();
  c = PrbsConfig{};
  c.duration_s = -1.0;
  EXPECT_NE(c.check().find("duration_s = -1"), std::string::npos) << c.check();
}

TEST(ExcursionBox, LeavesOnAnyAxis) {
  const ExcursionBox box({1.0, 2.0, 1.5}, {2.0, 1.0, 0.5});
  EXPECT_FALSE(box.outside({1.0, 2.0, 1.5}));
  EXPECT_FALSE(box.outside({3.0, 1.0, 2.0}));  // on the boundary
  EXPECT_TRUE(box.outside({3.01, 2.0, 1.5}));
  EXPECT_TRUE(box.outside({1.0, 0.99, 1.5}));
  EXPECT_TRUE(box.outside({1.0, 2.0, 0.9}));
  EXPECT_TRUE(box.outside({std::nan(""), 2.0, 1.5}));
  EXPECT_THROW(ExcursionBox({0.0, 0.0, 0.0}, {1.0, 0.0, 1.0}), std::invalid_argument);
  EXPECT_THROW(ExcursionBox({0.0, std::nan(""), 0.0}, {1.0, 1.0, 1.0}), std::invalid_argument);
}
