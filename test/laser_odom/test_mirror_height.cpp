// The height mirror: the simulator's deflected beams (LaserSimulator::mirrorBeams) against
// the onboard extraction (mirrorHeight), level and tilted; noise statistics; a step under part
// of the beams, lost returns and tilt give no height; the planar scan loses the mirror beams.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "uav_indoor_nav/laser_odom/mirror_height.h"
#include "uav_indoor_nav/simulator/sensors.h"
#include "../simulator/walled_room.h"

using namespace uav_indoor_nav;
using namespace uav_indoor_nav::simulator;

namespace {

// base_link at (x, y, z) in the map, roll/pitch/yaw (FLU in ENU); the laser 0.1 m above it.
struct Pose {
  Eigen::Isometry3d T_map_base, T_base_laser;
  Eigen::Matrix3d R() const { return T_map_base.linear(); }
  Eigen::Isometry3d laser() const { return T_map_base * T_base_laser; }
};
Pose pose(double x, double y, double z, double roll, double pitch, double yaw) {
  Pose p;
  p.T_map_base = Eigen::Translation3d(x, y, z) * Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                 Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) * Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX());
  p.T_base_laser = Eigen::Isometry3d(Eigen::Translation3d(0.05, 0.0, 0.1));
  return p;
}

LaserConfig quietLaser() {
  LaserConfig c;
  c.noise = false;
  return c;
}

}  // namespace

TEST(MirrorHeight, GeometryChecked) {
  LaserMirror m;
  EXPECT_EQ(m.check(1081), "");
  m.first_beam = 1075;
  EXPECT_NE(m.check(1081).find("outside the scan's 0..1080"), std::string::npos) << m.check(1081);
  m = LaserMirror{};
  m.deflection_deg = 10.0;
  EXPECT_NE(m.check(1081).find("deflection"), std::string::npos);
}

TEST(MirrorHeight, SimulatedBeamsGiveTheTrueHeightLevelAndTilted) {
  const World w = walledRoom(10, 8);
  LaserSimulator laser(w, quietLaser());
  const LaserMirror mirror;
  std::mt19937 rng(3);
  for (const auto& c : {std::array<double, 4>{1.5, 0.0, 0.0, 0.3}, std::array<double, 4>{1.2, 0.08, -0.05, 2.0},
                        std::array<double, 4>{0.4, -0.15, 0.12, -1.0}}) {
    const Pose p = pose(5.0, 4.0, c[0], c[1], c[2], c[3]);
    std::vector<float> ranges;
    laser.scan(Pose2D{p.laser().translation().x(), p.laser().translation().y(), c[3]}, ranges);
    const std::vector<float> before = ranges;
    laser.mirrorBeams(p.laser(), mirror, rng, ranges);
    for (int i = 0; i < static_cast<int>(ranges.size()); ++i) {
      if (!mirror.covers(i)) {
        ASSERT_EQ(ranges[i], before[i]) << "beam " << i << " is not a mirror beam";
      }
    }
    // Straight down from 0.1 m above base_link: about height + 0.1 + the mirror distance.
    EXPECT_NEAR(ranges[mirror.first_beam], (c[0] + 0.1) / std::cos(std::hypot(c[1], c[2])) + 0.05, 0.03);
    const laser_odom::MirrorHeight h =
        laser_odom::mirrorHeight(ranges.data(), ranges.size(), laser.angleMin(), laser.angleIncrement(), mirror,
                                 laser_odom::MirrorHeightParams{}, p.R(), p.T_base_laser);
    ASSERT_EQ(h.status, laser_odom::MirrorStatus::kOk) << toString(h.status);
    EXPECT_EQ(h.used, mirror.beams);
    EXPECT_NEAR(h.height_m, c[0], 1e-4) << "height " << c[0] << " roll " << c[1] << " pitch " << c[2];
  }
}

TEST(MirrorHeight, NoiseIsTheLasersAndAveragesDown) {
  const World w = walledRoom(10, 8);
  LaserSimulator laser(w, LaserConfig{});  // range_sigma 0.01
  LaserMirror mirror;
  mirror.deflection_deg = 80.0;  // slanted: the floor point is off to the side of the vehicle
  std::mt19937 rng(7);
  const Pose p = pose(5.0, 4.0, 1.5, 0.03, -0.02, 0.7);
  double sum = 0.0, sum2 = 0.0, hsum = 0.0, hsum2 = 0.0;
  const int n = 2000;
  std::vector<float> ranges(1081, 10.0f);
  for (int k = 0; k < n; ++k) {
    laser.mirrorBeams(p.laser(), mirror, rng, ranges);
    const laser_odom::MirrorHeight h =
        laser_odom::mirrorHeight(ranges.data(), ranges.size(), laser.angleMin(), laser.angleIncrement(), mirror,
                                 laser_odom::MirrorHeightParams{}, p.R(), p.T_base_laser);
    ASSERT_EQ(h.status, laser_odom::MirrorStatus::kOk) << toString(h.status) << " spread " << h.spread_m;
    hsum += h.height_m - 1.5;
    hsum2 += (h.height_m - 1.5) * (h.height_m - 1.5);
    sum += ranges[mirror.first_beam];
    sum2 += ranges[mirror.first_beam] * ranges[mirror.first_beam];
  }
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(sd, 0.01, 0.001);
  EXPECT_NEAR(hsum / n, 0.0, 0.001);  // median of 12 beams: unbiased
  const double hsd = std::sqrt(hsum2 / n);
  EXPECT_LT(hsd, 0.006);  // well below one beam's 1 cm
}

TEST(MirrorHeight, StepUnderPartOfTheBeamsLostReturnsAndTiltGiveNone) {
  const World w = walledRoom(10, 8);
  LaserSimulator laser(w, quietLaser());
  const LaserMirror mirror;
  std::mt19937 rng(1);
  const Pose p = pose(5.0, 4.0, 1.5, 0.0, 0.0, 0.0);
  std::vector<float> ranges(1081, 10.0f);
  laser.mirrorBeams(p.laser(), mirror, rng, ranges);
  const laser_odom::MirrorHeightParams prm;
  auto height = [&](const std::vector<float>& r, const Eigen::Matrix3d& R) {
    return laser_odom::mirrorHeight(r.data(), r.size(), laser.angleMin(), laser.angleIncrement(), mirror, prm, R,
                                    p.T_base_laser);
  };
  // A 0.1 m door sill under a third of the beams: they disagree, no height.
  std::vector<float> sill = ranges;
  for (int i = 0; i < 4; ++i) sill[mirror.first_beam + i] -= 0.1f;
  laser_odom::MirrorHeight h = height(sill, p.R());
  EXPECT_EQ(h.status, laser_odom::MirrorStatus::kSpread);
  EXPECT_NEAR(h.spread_m, 0.1, 1e-3);
  // One beam off (a 6-sigma range, a chair leg): left out, the height stands.
  std::vector<float> one = ranges;
  one[mirror.first_beam + 5] -= 0.1f;
  h = height(one, p.R());
  EXPECT_EQ(h.status, laser_odom::MirrorStatus::kOk);
  EXPECT_NEAR(h.height_m, 1.5, 1e-4);
  // A table under all of them is consistent: that is the estimator's gate's to reject.
  std::vector<float> table = ranges;
  for (int i = 0; i < mirror.beams; ++i) table[mirror.first_beam + i] -= 0.7f;
  h = height(table, p.R());
  EXPECT_EQ(h.status, laser_odom::MirrorStatus::kOk);
  EXPECT_NEAR(h.height_m, 0.8, 1e-4);
  // NaN, +inf (no return), -inf (too close): no return; fewer than min_beams: none.
  std::vector<float> lost = ranges;
  for (int i = 0; i < mirror.beams - 2; ++i)
    lost[mirror.first_beam + i] = i % 3 == 0 ? std::numeric_limits<float>::quiet_NaN()
                                             : (i % 3 == 1 ? std::numeric_limits<float>::infinity()
                                                           : -std::numeric_limits<float>::infinity());
  h = height(lost, p.R());
  EXPECT_EQ(h.status, laser_odom::MirrorStatus::kTooFewReturns);
  EXPECT_EQ(h.used, 2);
  // Beyond max_tilt_deg (45): none.
  h = height(ranges, pose(5.0, 4.0, 1.5, 0.9, 0.0, 0.0).R());
  EXPECT_EQ(h.status, laser_odom::MirrorStatus::kTilted);
}

TEST(MirrorHeight, SimulatorMisses) {
  const World w = walledRoom(10, 8);
  LaserSimulator laser(w, quietLaser());
  LaserMirror mirror;
  std::mt19937 rng(1);
  std::vector<float> ranges(1081, 10.0f);
  // Upside down: the deflected beams point up, no floor.
  laser.mirrorBeams(pose(5.0, 4.0, 1.5, M_PI, 0.0, 0.0).laser(), mirror, rng, ranges);
  EXPECT_TRUE(std::isinf(ranges[mirror.first_beam]) && ranges[mirror.first_beam] > 0);
  // Slanted beams next to a wall hit the wall before the floor: shorter than the floor path.
  mirror.deflection_deg = 45.0;
  const Pose open = pose(5.0, 4.0, 1.5, 0.0, 0.0, 0.0);
  laser.mirrorBeams(open.laser(), mirror, rng, ranges);
  EXPECT_NEAR(ranges[mirror.first_beam], 0.05 + 1.6 / std::sin(M_PI / 4), 1e-3);
  // Facing +x at x = 1.2 the rear-right beams (-135 deg) reach the wall at x = 0.2 before the floor.
  const Pose by_wall = pose(1.2, 4.0, 1.5, 0.0, 0.0, 0.0);
  laser.mirrorBeams(by_wall.laser(), mirror, rng, ranges);
  EXPECT_LT(ranges[mirror.first_beam], 0.05 + 1.6 / std::sin(M_PI / 4) - 0.15);
}

TEST(MirrorHeight, PlanarScanLosesTheMirrorBeams) {
  LaserMirror mirror;
  mirror.first_beam = 3;
  mirror.beams = 4;
  std::vector<float> r(10, 2.0f);
  laser_odom::maskMirrorBeams(mirror, r);
  for (int i = 0; i < 10; ++i) EXPECT_EQ(std::isnan(r[i]), i >= 3 && i < 7) << i;
}
