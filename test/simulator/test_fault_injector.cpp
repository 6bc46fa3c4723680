// Fault scripts (parse, refuse bad files, apply) and the floor (ground contact, baro ground
// effect), ROS-free.
#include <gtest/gtest.h>

#include <cmath>

#include "uav_indoor_nav/simulator/fault_injector.h"
#include "uav_indoor_nav/simulator/ground.h"
#include "uav_indoor_nav/simulator/simulation.h"

using namespace uav_indoor_nav;
using namespace uav_indoor_nav::simulator;

namespace {
std::string errorOf(const std::string& yaml) {
  try {
    FaultInjector::parse(yaml, "test.yaml");
  } catch (const FaultError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(FaultInjector, ParsesEveryKind) {
  const FaultInjector f = FaultInjector::parse(
      "faults:\n"
      "  - {at: 1, duration: 2, what: camera_black}\n"
      "  - {at: 1, duration: 2, what: camera_frozen}\n"
      "  - {at: 1, duration: 2, what: lights_dim, gain: 0.1}\n"
      "  - {at: 1, duration: 2, what: laser_blocked}\n"
      "  - {at: 1, duration: 2, what: laser_dropout, fraction: 0.9}\n"
      "  - {at: 1, duration: 2, what: imu_gap}\n"
      "  - {at: 1, duration: 2, what: baro_spike, magnitude_pa: 80}\n"
      "  - {at: 1, duration: 2, what: baro_step}\n"
      "  - {at: 1, duration: 2, what: topic_stop, topic: scan}\n",
      "test.yaml");
  ASSERT_EQ(f.faults().size(), 9u);
  EXPECT_EQ(f.faults()[2].gain, 0.1);
  EXPECT_EQ(f.faults()[4].fraction, 0.9);
  EXPECT_EQ(f.faults()[6].magnitude_pa, 80.0);
  EXPECT_EQ(f.faults()[7].magnitude_pa, 12.0);  // baro_step default
  EXPECT_EQ(f.faults()[8].topic, "scan");
  // A bare list works too; an empty file has no faults.
  EXPECT_EQ(FaultInjector::parse("- {at: 0, duration: 1, what: imu_gap}\n", "t").faults().size(), 1u);
  EXPECT_TRUE(FaultInjector::parse("", "t").empty());
}

TEST(FaultInjector, RefusesBadFilesWithOneClearLine) {
  EXPECT_NE(errorOf("- {at: 1, duration: 2, what: imu_gap, gain: 0.3}\n").find("test.yaml:1: unknown key 'gain' for imu_gap"),
            std::string::npos)
      << errorOf("- {at: 1, duration: 2, what: imu_gap, gain: 0.3}\n");
  EXPECT_NE(errorOf("- {at: 1, duration: 2, what: imu_gap}\n- {at: 1, duraton: 2, what: baro_spike}\n").find(":2: unknown key 'duraton'"),
            std::string::npos);
  EXPECT_NE(errorOf("- {at: 1, duration: 2, what: gremlins}\n").find("unknown fault 'gremlins'"), std::string::npos);
  EXPECT_NE(errorOf("- {at: .nan, duration: 2, what: imu_gap}\n").find("'at' = nan is out of range"), std::string::npos);
  EXPECT_NE(errorOf("- {at: 1, duration: x, what: imu_gap}\n").find("'duration' must be a number"), std::string::npos);
  EXPECT_NE(errorOf("- {duration: 2, what: imu_gap}\n").find("missing 'at'"), std::string::npos);
  EXPECT_NE(errorOf("- {at: 1, duration: 2}\n").find("missing 'what'"), std::string::npos);
  EXPECT_NE(errorOf("- {at: 1, duration: 2, what: lights_dim, gain: 3}\n").find("'gain' = 3"), std::string::npos);
  EXPECT_NE(errorOf("- {at: 1, duration: 2, what: topic_stop, topic: odom}\n").find("cannot be stopped"), std::string::npos);
  EXPECT_NE(errorOf("fault:\n  - {at: 1, duration: 2, what: imu_gap}\n").find("unknown key 'fault'"), std::string::npos);
  EXPECT_NE(errorOf("[1, 2\n").find("is not valid YAML"), std::string::npos);
  EXPECT_NE(errorOf("- 3\n").find("must be a map"), std::string::npos);
  EXPECT_THROW(FaultInjector::load("/nonexistent/faults.yaml"), FaultError);
}

TEST(FaultInjector, AppliesInItsWindowOnly) {
  FaultInjector f = FaultInjector::parse(
      "- {at: 1, duration: 1, what: camera_black}\n"
      "- {at: 3, duration: 1, what: camera_frozen}\n"
      "- {at: 5, duration: 1, what: lights_dim, gain: 0.5}\n"
      "- {at: 1, duration: 1, what: laser_blocked}\n"
      "- {at: 3, duration: 1, what: laser_dropout, fraction: 0.5}\n"
      "- {at: 1, duration: 1, what: imu_gap}\n"
      "- {at: 3, duration: 1, what: baro_spike, magnitude_pa: 40}\n"
      "- {at: 5, duration: 1, what: topic_stop, topic: baro/pressure}\n",
      "t", 3);
  cv::Mat img(4, 4, CV_8UC1, cv::Scalar(100));
  f.applyImage(0.5, img);
  EXPECT_EQ(img.at<uchar>(0, 0), 100);
  f.applyImage(1.5, img);
  EXPECT_EQ(img.at<uchar>(0, 0), 0);
  img.setTo(120);
  f.applyImage(2.9, img);  // the last good frame before the freeze
  img.setTo(7);
  f.applyImage(3.5, img);
  EXPECT_EQ(img.at<uchar>(2, 2), 120);
  img.setTo(100);
  f.applyImage(5.5, img);
  EXPECT_EQ(img.at<uchar>(1, 1), 50);
  std::vector<float> r(1000, 5.0f);
  f.applyScan(0.5, r, 0.0f);
  EXPECT_EQ(r[10], 5.0f);
  f.applyScan(1.5, r, 0.0f);
  EXPECT_EQ(r[10], 0.0f);
  r.assign(1000, 5.0f);
  f.applyScan(3.5, r, 0.0f);
  int dropped = 0;
  for (float x : r) dropped += std::isinf(x) ? 1 : 0;
  EXPECT_GT(dropped, 400);
  EXPECT_LT(dropped, 600);
  EXPECT_TRUE(f.suppressed("imu/data", 1.0));
  EXPECT_FALSE(f.suppressed("imu/data", 2.0));  // [at, at + duration)
  EXPECT_TRUE(f.suppressed("baro/pressure", 5.2));
  EXPECT_FALSE(f.suppressed("scan", 5.2));
  EXPECT_EQ(f.baroOffsetPa(3.5), 40.0);
  EXPECT_EQ(f.baroOffsetPa(4.5), 0.0);
  EXPECT_EQ(f.events(0.99, 1.0).size(), 3u);
  EXPECT_EQ(f.events(1.0, 1.5).size(), 0u);
}

TEST(Ground, ContactAndGroundEffect) {
  GroundConfig g;
  EXPECT_TRUE(inGroundContact(0.05, g));
  EXPECT_TRUE(inGroundContact(g.contact_height_m, g));
  EXPECT_FALSE(inGroundContact(0.2, g));
  EXPECT_EQ(groundEffectPa(0.1, -1.0, g), 0.0);  // rotors idle
  EXPECT_NEAR(groundEffectPa(0.0, 0.0, g), g.effect_pa, 1e-12);
  EXPECT_EQ(groundEffectPa(g.effect_height_m, 0.0, g), 0.0);  // none at flight height
  EXPECT_EQ(groundEffectPa(1.5, 0.0, g), 0.0);
  EXPECT_GT(groundEffectPa(0.1, 0.0, g), groundEffectPa(0.4, 0.0, g));
}

TEST(Ground, TheSimulatedVehicleStandsOnTheFloorAndLiftsOff) {
  SimulationConfig c;
  c.camera = false;
  c.noise = false;
  c.flight_height = c.ground.contact_height_m;  // standing on the floor
  Simulation sim(World::load(std::string(UAV_SOURCE_DIR) + "/worlds/hall.yaml"), CameraIntrinsics{}, c);
  const model::StickInput idle{0.0, 0.3, -1.0, 0.0};  // collective down, a pitch stick: nothing moves
  const Eigen::Vector3d p0 = sim.truth().position;
  double baro_idle = 0.0;
  for (int i = 0; i < 1000; ++i)
    if (sim.step(idle).baro) baro_idle = sim.pressure();
  EXPECT_NEAR(sim.truth().position.z(), c.ground.contact_height_m, 1e-9);
  EXPECT_NEAR((sim.truth().position - p0).norm(), 0.0, 1e-9);
  EXPECT_NEAR(sim.imu().linearAccelerationFlu().z(), 9.80665, 1e-6);  // at rest: gravity only
  // Rotors turning near the floor: the baro reads more (ground effect) before it climbs away.
  const model::StickInput neutral{0.0, 0.0, 0.0, 0.0};
  double baro_turning = 0.0;
  for (int i = 0; i < 20; ++i)
    if (sim.step(neutral).baro) baro_turning = sim.pressure();
  EXPECT_GT(baro_turning - baro_idle, 1.0);
  const model::StickInput climb{0.0, 0.0, 0.3, 0.0};
  for (int i = 0; i < 2000; ++i) sim.step(climb);
  EXPECT_GT(sim.truth().position.z(), 1.0);
  const model::StickInput down{0.0, 0.0, -1.0, 0.0};
  for (int i = 0; i < 5000; ++i) sim.step(down);
  EXPECT_NEAR(sim.truth().position.z(), c.ground.contact_height_m, 1e-9);  // never below the floor
}
