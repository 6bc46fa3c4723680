// Gain design: Table I back from its poles on the paper's model; the targets placed on other
// vehicles where Table I misses them; margins two ways; fragile gains refused; the gains file;
// the full-model default (Table I's slow poles, nearest within the margins) and its fallback.
#include <gtest/gtest.h>

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "uav_indoor_nav/ident/gain_design.h"
#include "uav_indoor_nav/model/vehicle.h"

using namespace uav_indoor_nav;
using namespace uav_indoor_nav::ident;
using Complex = std::complex<double>;

namespace {
const Channel kChannels[] = {Channel::kHorizontal, Channel::kHeave, Channel::kYaw};

const std::vector<Complex>& targetsOf(const DesignTargets& t, Channel c) {
  return c == Channel::kHorizontal ? t.horizontal : c == Channel::kHeave ? t.heave : t.yaw;
}

/// |pole - target| / |target| per target, each target matched to the nearest pole not yet used.
std::vector<double> relativeErrors(const Eigen::VectorXcd& poles, const std::vector<Complex>& targets) {
  std::vector<bool> used(poles.size(), false);
  std::vector<double> err;
  for (const Complex& t : targets) {
    int best = -1;
    for (int i = 0; i < poles.size(); ++i)
      if (!used[i] && (best < 0 || std::abs(poles[i] - t) < std::abs(poles[best] - t))) best = i;
    used[best] = true;
    err.push_back(std::abs(poles[best] - t) / std::abs(t));
  }
  return err;
}
double worst(const std::vector<double>& v) { return *std::max_element(v.begin(), v.end()); }

/// The paper's model with H1 `frequency` times as fast (same DC gain), H4/H5 gains times
/// `authority`, drag poles (H2, H5) times `drag`.
model::ModelParams scaled(double frequency, double authority, double drag) {
  model::ModelParams m;
  for (size_t k = 0; k < m.h1.den.size(); ++k) m.h1.den[k] *= std::pow(frequency, double(k));
  m.h1.num[0] *= std::pow(frequency, 4.0);
  m.h4_gain *= authority;
  m.h5_gain *= authority;
  m.h2_pole *= drag;
  m.h5_pole *= drag;
  return m;
}

struct Vehicle {
  std::string name;
  model::ModelParams model;
  double delay_s;
};
std::vector<Vehicle> vehicles() {
  const model::VehicleParams a =
      model::readVehicle(std::string(UAV_SOURCE_DIR) + "/config/vehicles/airframe_a.yaml");
  return {{"airframe_a", a.model, a.actuator_delay_s},
          {"lighter (H1 x1.4, authority x1.3, drag x1.2)", scaled(1.4, 1.3, 1.2), 0.010},
          {"heavier (H1 x0.7, authority x0.75, drag x0.8)", scaled(0.7, 0.75, 0.8), 0.025}};
}
}  // namespace

TEST(GainDesign, PaperModelGivesTableI) {
  const model::ModelParams paper;
  const controller::Gains table_i, g = designGains(paper);
  // DESIGN.md rounds the poles to 3 decimals (+-5e-4 on each coordinate) and Table I the gains
  // to 4 (+-5e-5). Through f1 = -s1 s2 / k3, f2 = (p2 + s1 + s2) / k3, f3 = -|s|^2 / k5,
  // f4 = (p5 + 2 Re s) / k5, f5 = s / k4 that bounds the gains' difference by, in order:
  const double tolerance[] = {3.0e-4, 2.4e-4, 1.4e-4, 1.25e-4, 2.0e-4};
  const double designed[] = {g.f1, g.f2, g.f3, g.f4, g.f5};
  const double paper_gains[] = {table_i.f1, table_i.f2, table_i.f3, table_i.f4, table_i.f5};
  for (int k = 0; k < 5; ++k) {
    std::printf("[ figures  ] f%d designed %+.5f, Table I %+.4f, difference %.1e (tolerance %.1e)\n", k + 1,
                designed[k], paper_gains[k], designed[k] - paper_gains[k], tolerance[k]);
    EXPECT_NEAR(designed[k], paper_gains[k], tolerance[k]) << "f" << k + 1;
  }
  const DesignTargets targets;
  for (Channel c : kChannels) {
    const double mine = worst(relativeErrors(closedLoopPoles(c, g, paper), targetsOf(targets, c)));
    const double theirs = worst(relativeErrors(closedLoopPoles(c, table_i, paper), targetsOf(targets, c)));
    std::printf("[ figures  ] %s design-model poles off the targets: designed %.1e, Table I %.1e\n",
                toString(c), mine, theirs);
    EXPECT_LT(mine, 1e-9);
    EXPECT_LT(theirs, 5e-3);
  }
  // On the full 5th-order x/y model they give the poles DESIGN.md lists for Table I.
  const Eigen::VectorXcd full = closedLoopPoles(Channel::kHorizontal, g, paper, DesignModel::kFull);
  const std::vector<Complex> design_md{{-4.33, 15.76}, {-4.33, -15.76}, -16.21,
                                       {-1.03, 2.43},  {-1.03, -2.43},  -0.85};
  for (double e : relativeErrors(full, design_md)) EXPECT_LT(e, 1e-2);
}

TEST(GainDesign, PlacesTheTargetsOnOtherVehicles) {
  const DesignTargets targets;
  const controller::Gains table_i;
  for (const Vehicle& v : vehicles()) {
    // kPaper: the vehicle's own design models (H3, H5, H4, no delay), as the paper designed;
    // kFull: its full model with its actuator delay, the targets as the dominant poles.
    for (DesignModel on : {DesignModel::kPaper, DesignModel::kFull}) {
      const double delay = on == DesignModel::kFull ? v.delay_s : 0.0;
      // Exact placement; designGains keeps it unless, on the full model, the result would be refused.
      const controller::Gains g = placePoles(v.model, targets, on, delay);
      const controller::Gains designed = designGains(v.model, targets, on, delay);
      double paper_worst = 0.0;
      for (Channel c : kChannels) {
        const std::vector<double> mine =
            relativeErrors(closedLoopPoles(c, g, v.model, on, delay), targetsOf(targets, c));
        const std::vector<double> theirs =
            relativeErrors(closedLoopPoles(c, table_i, v.model, on, delay), targetsOf(targets, c));
        std::printf(
            "[ figures  ] %s, %s model, %s: poles off the targets by placed %.2g %%, Table I %.1f %%\n",
            v.name.c_str(), on == DesignModel::kPaper ? "design" : "full", toString(c), 100.0 * worst(mine),
            100.0 * worst(theirs));
        EXPECT_LT(worst(mine), 0.05) << v.name << " " << toString(c);
        paper_worst = std::max(paper_worst, worst(theirs));
        GainAnalysis only_c = analyzeGains(g, v.model, delay);
        only_c.channels = {only_c.channels[static_cast<int>(c)]};
        const bool placed_accepted = checkGains(only_c).ok;
        const bool kept = closedLoopPoles(c, designed, v.model, on, delay) == closedLoopPoles(c, g, v.model, on, delay);
        if (on == DesignModel::kPaper || placed_accepted) {
          EXPECT_TRUE(kept) << v.name << " " << toString(c);
        } else {
          only_c = analyzeGains(designed, v.model, delay);
          only_c.channels = {only_c.channels[static_cast<int>(c)]};
          std::printf("[ figures  ]   placed: %s; designed instead: %s\n",
                      checkGains(analyzeGains(g, v.model, delay)).message.c_str(), checkGains(only_c).message.c_str());
          EXPECT_FALSE(kept) << v.name << " " << toString(c);
          EXPECT_TRUE(checkGains(only_c).ok) << v.name << " " << toString(c);
        }
      }
      EXPECT_GT(paper_worst, 0.05) << v.name;
      std::printf("[ figures  ] %s, %s model: f1..f5 = %+.4f %+.4f %+.4f %+.4f %+.4f; %s\n", v.name.c_str(),
                  on == DesignModel::kPaper ? "design" : "full", g.f1, g.f2, g.f3, g.f4, g.f5,
                  checkGains(analyzeGains(g, v.model, v.delay_s)).message.c_str());
      if (on == DesignModel::kFull) EXPECT_TRUE(checkGains(analyzeGains(designed, v.model, delay)).ok) << v.name;
    }
  }
}

TEST(GainDesign, TableIMarginsAgreeWithASweepAndTheClosedLoop) {
  const model::ModelParams paper;
  const controller::Gains g;
  // The loop transfers written out from the transfer functions, independent of the state space.
  auto T = [&](Channel c, double delay, double w) {
    const Complex s(0.0, w);
    Complex t;
    if (c == Channel::kHorizontal)
      t = -(g.f1 + g.f2 * s) * paper.h1.evaluate(s) * paper.h2_gain / (s + paper.h2_pole) / s;
    if (c == Channel::kHeave) t = -(g.f3 + g.f4 * s) * -paper.h5_gain / (s + paper.h5_pole) / s;
    if (c == Channel::kYaw) t = -g.f5 * paper.h4_gain / s;
    return t * std::exp(-s * delay);
  };
  for (double delay : {0.0, 0.015}) {
    for (Channel c : kChannels) {
      const Margins m = loopMargins(c, g, paper, delay);
      // Brute force: 10^6 log-spaced frequencies, 1e-3..1e3 rad/s. Gain margin at the largest |T|
      // where arg T is within 1e-4 rad of 180 deg, phase margin where |T| is within 1e-4 of 1.
      double gm_t = 0.0, gm_w = NAN, pm = INFINITY, pm_w = NAN;
      const int n = 1000000;
      for (int i = 0; i <= n; ++i) {
        const double w = std::pow(10.0, -3.0 + 6.0 * i / n);
        const Complex t = T(c, delay, w);
        if (std::abs(std::arg(-t)) < 1e-4 && std::abs(t) > gm_t) gm_t = std::abs(t), gm_w = w;
        const double p = 180.0 + std::arg(t) * 180.0 / M_PI;
        if (std::abs(std::abs(t) - 1.0) < 1e-4 && std::abs(p) < std::abs(pm)) pm = p, pm_w = w;
      }
      const double gm = gm_t > 0.0 ? -20.0 * std::log10(gm_t) : INFINITY;
      std::printf(
          "[ figures  ] Table I, %s, delay %2.0f ms: gain margin %.3f dB at %.4f rad/s (sweep %.3f at %.4f), "
          "phase margin %.3f deg at %.4f rad/s (sweep %.3f at %.4f)\n",
          toString(c), 1e3 * delay, m.gain_margin_db, m.phase_crossover_rad_s, gm, gm_w, m.phase_margin_deg,
          m.gain_crossover_rad_s, pm, pm_w);
      EXPECT_NEAR(m.phase_margin_deg, pm, 1e-2);
      EXPECT_NEAR(m.gain_crossover_rad_s, pm_w, 1e-3 * pm_w);
      if (std::isinf(gm)) {
        EXPECT_TRUE(std::isinf(m.gain_margin_db));
        continue;
      }
      EXPECT_NEAR(m.gain_margin_db, gm, 1e-2);
      EXPECT_NEAR(m.phase_crossover_rad_s, gm_w, 1e-3 * gm_w);
      // The closed loop agrees: the channel's gains times the gain margin put a pole pair on the
      // imaginary axis at the phase crossover; the delay that uses up the phase margin does too
      // at the gain crossover. Tolerances relative to the crossover: a closed loop with a delay
      // has its (3,3) Pade approximant, off by up to 1e-4 rad at w delay = pi/2.
      const double tol_gm = delay > 0.0 ? 1e-4 : 1e-6, tol_pm = 1e-4;
      controller::Gains k = g;
      const double scale = std::pow(10.0, m.gain_margin_db / 20.0);
      if (c == Channel::kHorizontal) k.f1 *= scale, k.f2 *= scale;
      if (c == Channel::kHeave) k.f3 *= scale, k.f4 *= scale;
      if (c == Channel::kYaw) k.f5 *= scale;
      const Eigen::VectorXcd at_gm = closedLoopPoles(c, k, paper, DesignModel::kFull, delay);
      Eigen::Index i_gm = 0;
      EXPECT_NEAR(at_gm.real().maxCoeff(&i_gm), 0.0, tol_gm * m.phase_crossover_rad_s);
      EXPECT_NEAR(std::abs(at_gm[i_gm].imag()), m.phase_crossover_rad_s, tol_gm * m.phase_crossover_rad_s);
      const double delay_margin = m.phase_margin_deg * M_PI / 180.0 / m.gain_crossover_rad_s;
      const Eigen::VectorXcd at_pm = closedLoopPoles(c, g, paper, DesignModel::kFull, delay + delay_margin);
      Eigen::Index i_pm = 0;
      EXPECT_NEAR(at_pm.real().maxCoeff(&i_pm), 0.0, tol_pm * m.gain_crossover_rad_s);
      EXPECT_NEAR(std::abs(at_pm[i_pm].imag()), m.gain_crossover_rad_s, tol_pm * m.gain_crossover_rad_s);
      std::printf(
          "[ figures  ]   closed loop at the margins: max Re %.1e (gain x%.3f), %.1e (delay +%.0f ms)\n",
          at_gm.real().maxCoeff(), scale, at_pm.real().maxCoeff(), 1e3 * delay_margin);
    }
  }
}

TEST(GainDesign, AggressiveDesignWithALongDelayIsRefused) {
  // x/y at 2 rad/s, damping 0.7, designed on H3 as the paper did, flown with a 50 ms delay.
  const model::ModelParams paper;
  DesignTargets fast;
  fast.horizontal = polePair(2.0, 0.7);
  const double delay = 0.050;
  const GainAnalysis a = analyzeGains(designGains(paper, fast), paper, delay);
  const GainCheck check = checkGains(a);
  std::printf("[ figures  ] %s\n", check.message.c_str());
  EXPECT_FALSE(check.ok);
  EXPECT_EQ(check.message.find('\n'), std::string::npos);
  EXPECT_EQ(check.message.find("gains refused: x/y gain margin"), 0u);
  try {
    gainsYaml(a);
    ADD_FAILURE() << "a refused design gave a gains file";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(e.what(), check.message);
  }
  // The same targets designed on the full model with the delay pass; gains that are not numbers never do.
  const GainCheck full =
      checkGains(analyzeGains(designGains(paper, fast, DesignModel::kFull, delay), paper, delay));
  std::printf("[ figures  ] full-model design: %s\n", full.message.c_str());
  EXPECT_TRUE(full.ok);
  controller::Gains broken;
  broken.f1 = NAN;
  const GainCheck nan_check = checkGains(analyzeGains(broken, paper));
  std::printf("[ figures  ] %s\n", nan_check.message.c_str());
  EXPECT_EQ(nan_check.message, "gains refused: x/y gain f1 = nan is not finite");
}

TEST(GainDesign, GainsFileHasTheControllersParameters) {
  const Vehicle a = vehicles().front();
  const GainAnalysis analysis =
      analyzeGains(designGains(a.model, {}, DesignModel::kFull, a.delay_s), a.model, a.delay_s);
  const std::string text = gainsYaml(analysis);
  std::printf("%s", text.c_str());
  std::ifstream cfg_file(std::string(UAV_SOURCE_DIR) + "/cfg/Controller.cfg");
  std::stringstream cfg;
  cfg << cfg_file.rdbuf();
  const YAML::Node root = YAML::Load(text);
  ASSERT_TRUE(root.IsMap());
  EXPECT_EQ(root.size(), 5u);
  const controller::Gains& g = analysis.gains;
  const std::pair<const char*, double> expected[] = {
      {"f1", g.f1}, {"f2", g.f2}, {"f3", g.f3}, {"f4", g.f4}, {"f5", g.f5}};
  for (const auto& [key, value] : expected) {
    EXPECT_NE(cfg.str().find(std::string("add(\"") + key + "\", double_t"), std::string::npos) << key;
    ASSERT_TRUE(root[key]) << key;
    EXPECT_NEAR(root[key].as<double>(), value, 1e-8) << key;
  }
}

TEST(GainDesign, FullModelTargetsAreTableIsSlowPolesOnThePaper) {
  const DesignTargets t = fullModelTargets();
  ASSERT_EQ(t.horizontal.size(), 3u);
  const std::vector<Complex> design_md{{-1.03, 2.43}, {-1.03, -2.43}, -0.85};  // DESIGN.md, rounded
  for (double e : relativeErrors(Eigen::Map<const Eigen::VectorXcd>(t.horizontal.data(), 3), design_md))
    EXPECT_LT(e, 1e-2);
  EXPECT_EQ(t.heave, DesignTargets{}.heave);
  EXPECT_EQ(t.yaw, DesignTargets{}.yaw);
  // Mismatch is the sum of squared relative distances: 0 on Table I's own loop.
  const model::ModelParams paper;
  EXPECT_LT(poleMismatch(closedLoopPoles(Channel::kHorizontal, controller::Gains{}, paper, DesignModel::kFull),
                         t.horizontal),
            1e-20);
}

TEST(GainDesign, NearestPolesWithinTheMarginsOnTheVehicleFiles) {
  // Three targets, two gains: the nearest gains whose loop keeps 6.5 dB / 36 deg with the delay.
  // On the paper vehicle Table I itself is nearest but has 33 deg; on light the nearest keeps
  // its margins; heavy (H1 x0.8 and 25 ms) cannot come near with 36 deg.
  const DesignTargets t = fullModelTargets();
  const controller::Gains table_i;
  struct Expect {
    const char* name;
    double max_mismatch;
  };
  for (const Expect& e : {Expect{"paper", 0.02}, Expect{"light", 0.08}, Expect{"heavy", 0.30},
                          Expect{"airframe_a", 0.02}}) {
    const model::VehicleParams v =
        model::readVehicle(std::string(UAV_SOURCE_DIR) + "/config/vehicles/" + e.name + ".yaml");
    const controller::Gains g = designGains(v.model, t, DesignModel::kFull, v.actuator_delay_s);
    const GainAnalysis a = analyzeGains(g, v.model, v.actuator_delay_s);
    const GainCheck check = checkGains(a);
    const Margins& xy = a.channels[0].margins;
    const double mine = poleMismatch(a.channels[0].poles, t.horizontal);
    const double theirs = poleMismatch(closedLoopPoles(Channel::kHorizontal, table_i, v.model, DesignModel::kFull,
                                                       v.actuator_delay_s),
                                       t.horizontal);
    std::printf("[ figures  ] %s: f1 %+.4f f2 %+.4f, x/y %.2f dB / %.1f deg, mismatch %.4f (Table I %.4f); %s\n",
                e.name, g.f1, g.f2, xy.gain_margin_db, xy.phase_margin_deg, mine, theirs, check.message.c_str());
    EXPECT_TRUE(check.ok) << e.name;
    for (const ChannelAnalysis& ch : a.channels) {
      EXPECT_GE(std::abs(ch.margins.gain_margin_db), kMinGainMarginDb) << e.name << " " << toString(ch.channel);
      EXPECT_GE(ch.margins.phase_margin_deg, kMinPhaseMarginDeg) << e.name << " " << toString(ch.channel);
    }
    EXPECT_GE(xy.phase_margin_deg, kDesignPhaseMarginDeg - 0.05) << e.name;
    EXPECT_LT(mine, e.max_mismatch) << e.name;
  }
  // On the paper vehicle the design is Table I moved just enough for 36 deg: within 20 %.
  const controller::Gains g = designGains(model::ModelParams{}, t, DesignModel::kFull, 0.0);
  EXPECT_NEAR(g.f1 / table_i.f1, 1.0, 0.2);
  EXPECT_NEAR(g.f2 / table_i.f2, 1.0, 0.2);
}

TEST(GainDesign, ExactPlacementThatFailsTheMarginsFallsBackToTheNearest) {
  // light's z: H5 -17.4 / (s + 2.78) with 10 ms; placing Table I's z poles exactly leaves 5.7 dB.
  const model::VehicleParams v = model::readVehicle(std::string(UAV_SOURCE_DIR) + "/config/vehicles/light.yaml");
  const DesignTargets t;
  const controller::Gains exact = placePoles(v.model, t, DesignModel::kFull, v.actuator_delay_s);
  const Margins before = loopMargins(Channel::kHeave, exact, v.model, v.actuator_delay_s);
  const controller::Gains g = designGains(v.model, t, DesignModel::kFull, v.actuator_delay_s);
  const Margins after = loopMargins(Channel::kHeave, g, v.model, v.actuator_delay_s);
  const double err =
      worst(relativeErrors(closedLoopPoles(Channel::kHeave, g, v.model, DesignModel::kFull, v.actuator_delay_s),
                           t.heave));
  std::printf("[ figures  ] light z: exact %.2f dB / %.1f deg; designed f3 %+.4f f4 %+.4f %.2f dB / %.1f deg, "
              "poles off the targets by %.1f %%\n",
              before.gain_margin_db, before.phase_margin_deg, g.f3, g.f4, after.gain_margin_db,
              after.phase_margin_deg, 100.0 * err);
  EXPECT_LT(std::abs(before.gain_margin_db), kMinGainMarginDb);
  EXPECT_GE(std::abs(after.gain_margin_db), kDesignGainMarginDb - 0.05);
  EXPECT_LT(err, 0.15);
  EXPECT_TRUE(checkGains(analyzeGains(g, v.model, v.actuator_delay_s)).ok);
}

TEST(GainDesign, WrongNumberOfTargetsNamed) {
  DesignTargets t;
  t.horizontal = {-1.0};
  try {
    designGains(model::ModelParams{}, t);
    ADD_FAILURE() << "one target for two gains was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "designGains: x/y needs at least 2 target poles, got 1");
  }
  try {
    placePoles(model::ModelParams{}, fullModelTargets(), DesignModel::kFull);
    ADD_FAILURE() << "three targets placed exactly by two gains";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "placePoles: x/y needs 2 target poles, got 3");
  }
}
