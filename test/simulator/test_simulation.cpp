// The ROS-free simulation on the committed worlds: start state, sensor schedule, push,
// ground-truth frames, determinism for a seed.
#include <gtest/gtest.h>

#include <cmath>

#include <opencv2/imgproc.hpp>

#include "uav_indoor_nav/common/frames.h"
#include "uav_indoor_nav/estimator/baro_height.h"
#include "uav_indoor_nav/simulator/simulation.h"

using namespace uav_indoor_nav;
using namespace uav_indoor_nav::simulator;

namespace {
const std::string kRoot = UAV_SOURCE_DIR;

SimulationConfig quiet() {
  SimulationConfig c;
  c.noise = false;
  c.camera = false;
  return c;
}
}  // namespace

TEST(Worlds, AllLoadWithTexturesAndRoomForWallFollowing) {
  for (const std::string name : {"hall", "corridor_loop", "l_room"}) {
    const World w = World::load(kRoot + "/worlds/" + name + ".yaml");
    EXPECT_FALSE(w.floor_texture.empty()) << name;
    EXPECT_EQ(w.cellAt(w.start_pose.x, w.start_pose.y), Cell::Free) << name;
    EXPECT_GE(w.clearance(w.start_pose.x, w.start_pose.y), 1.5 - 1e-9) << name;
  }
  // The narrowest passages (>= 1.5 m between obstacles: clearance >= 0.75 m at their middle).
  const World hall = World::load(kRoot + "/worlds/hall.yaml");
  EXPECT_NEAR(hall.clearance(9.375, 5.0), 2.825, 1e-6);  // between two pillars
  EXPECT_NEAR(hall.clearance(6.25, 2.35), 2.35, 1e-6);   // pillar to wall
  const World loop = World::load(kRoot + "/worlds/corridor_loop.yaml");
  EXPECT_NEAR(loop.clearance(15.0, 1.5), 1.5, 1e-6);     // 3 m corridor
  EXPECT_NEAR(loop.clearance(28.5, 10.0), 1.5, 1e-6);
  EXPECT_EQ(loop.cellAt(15.0, 10.0), Cell::Occupied);    // the block
  const World l = World::load(kRoot + "/worlds/l_room.yaml");
  EXPECT_EQ(l.cellAt(12.0, 12.0), Cell::Occupied);       // outside the L
  EXPECT_NEAR(l.clearance(4.0, 12.0), 4.0, 1e-6);
  // The low-contrast variant is textured, but faintly.
  const World low = World::load(kRoot + "/worlds/hall.yaml", kRoot + "/worlds/textures/low_contrast.png");
  cv::Mat g;
  cv::cvtColor(low.floor_texture, g, cv::COLOR_BGR2GRAY);
  cv::Scalar mean, sd, mean_n, sd_n;
  cv::meanStdDev(g, mean, sd);
  cv::cvtColor(hall.floor_texture, g, cv::COLOR_BGR2GRAY);
  cv::meanStdDev(g, mean_n, sd_n);
  EXPECT_LT(sd[0], 8.0);
  EXPECT_GT(sd[0], 2.0);
  EXPECT_GT(sd_n[0], 40.0);  // the normal texture: strong contrast
}

TEST(Simulation, StartsHoveringAtStartPoseAndStaysWithZeroSticks) {
  Simulation sim(World::load(kRoot + "/worlds/hall.yaml"), CameraIntrinsics{}, quiet());
  Truth t = sim.truth();
  EXPECT_NEAR(t.position.x(), 2.5, 1e-9);
  EXPECT_NEAR(t.position.y(), 13.5, 1e-9);
  EXPECT_NEAR(t.position.z(), 1.5, 1e-9);
  EXPECT_NEAR(t.clearance, 1.5, 1e-9);  // the y = 15 wall
  for (int k = 0; k < 2000; ++k) sim.step({});
  t = sim.truth();
  EXPECT_NEAR(t.position.x(), 2.5, 1e-9);
  EXPECT_NEAR(t.position.y(), 13.5, 1e-9);
  EXPECT_NEAR(t.position.z(), 1.5, 1e-9);
  EXPECT_NEAR(t.linear_velocity_body.norm(), 0.0, 1e-12);
  EXPECT_NEAR(sim.time(), 2.0, 1e-12);
  // At rest the barometer reads the pressure 1.5 m above the floor, the IMU +g up.
  EXPECT_NEAR(-estimator::baroHeightNed(sim.pressure(), 101325.0), 1.5, 1e-9);
  EXPECT_NEAR(sim.imu().linearAccelerationFlu().z(), 9.80665, 1e-9);
}

TEST(Simulation, SensorScheduleMatchesTheContract) {
  SimulationConfig c = quiet();
  c.camera = true;
  Simulation sim(World::load(kRoot + "/worlds/hall.yaml"), CameraIntrinsics{}, c);
  int imu = 0, baro = 0, truth = 0, scan = 0, image = 0;
  std::vector<uint64_t> image_steps;
  for (int k = 1; k <= 3000; ++k) {
    const Due d = sim.step({});
    imu += d.imu;
    baro += d.baro;
    truth += d.truth;
    scan += d.scan;
    if (d.image) image_steps.push_back(sim.steps());
    if (d.truth) {
      EXPECT_EQ(sim.steps() % 20, 0u);
    }
    EXPECT_FALSE(d.push);
  }
  image = static_cast<int>(image_steps.size());
  EXPECT_EQ(imu, 300);
  EXPECT_EQ(baro, 150);
  EXPECT_EQ(truth, 150);
  EXPECT_EQ(scan, 120);
  EXPECT_EQ(image, 90);
  for (size_t n = 0; n < image_steps.size(); ++n)
    EXPECT_EQ(image_steps[n], static_cast<uint64_t>(std::llround((n + 1) * 1000.0 / 30.0))) << n;
  EXPECT_EQ(sim.timeNs(), 3000000000ull);
}

TEST(Simulation, LaserSeesTheHallFromTheStart) {
  Simulation sim(World::load(kRoot + "/worlds/hall.yaml"), CameraIntrinsics{}, quiet());
  std::vector<float> r;
  sim.scan(r);
  ASSERT_EQ(r.size(), 1081u);
  EXPECT_NEAR(r[900], 1.5, 1e-4);   // left: the y = 15 wall
  EXPECT_NEAR(r[540], 22.5, 1e-4);  // ahead: the x = 25 wall (no pillar on y = 13.5)
  EXPECT_NEAR(r[180], 13.5, 1e-4);  // right: the y = 0 wall, past the pillars at x = 6.25
}

TEST(Simulation, PushKicksTheVelocityOnceAndTruthTwistIsInTheBody) {
  // l_room starts heading -x (yaw pi); a push towards map +y is body -y (to the right).
  SimulationConfig c = quiet();
  c.push_at = 0.5;
  c.push_speed = 1.0;
  c.push_direction = M_PI_2;
  c.push_duration = 0.0;  // an instantaneous jump here; the 0.1 s shove is tested in test_model
  Simulation sim(World::load(kRoot + "/worlds/l_room.yaml"), CameraIntrinsics{}, c);
  int pushes = 0;
  for (int k = 0; k < 500; ++k) pushes += sim.step({}).push;
  EXPECT_EQ(pushes, 1);
  const Truth t = sim.truth();
  EXPECT_NEAR(t.linear_velocity_body.y(), -1.0, 1e-9);
  EXPECT_NEAR(t.linear_velocity_body.x(), 0.0, 1e-5);  // start yaw 3.14159 in the YAML
  for (int k = 0; k < 1000; ++k) pushes += sim.step({}).push;
  EXPECT_EQ(pushes, 1);
  // The drag (H2 pole 0.09508 1/s) slows it: v(1 s) = exp(-0.09508).
  EXPECT_NEAR(sim.truth().linear_velocity_body.y(), -std::exp(-0.09508), 1e-6);
  EXPECT_GT(sim.truth().position.y(), 1.5 + 0.9);
}

TEST(Simulation, DeterministicForASeedAndDifferentAcrossSeeds) {
  auto run = [&](unsigned seed) {
    SimulationConfig c;
    c.camera = false;
    c.seed = seed;
    Simulation sim(World::load(kRoot + "/worlds/hall.yaml"), CameraIntrinsics{}, c);
    std::vector<double> out;
    std::vector<float> r;
    for (int k = 0; k < 200; ++k) {
      const Due d = sim.step({0.1, 0.05, 0.0, 0.0});
      if (d.imu) out.push_back(sim.imu().linearAccelerationFlu().x());
      if (d.baro) out.push_back(sim.pressure());
      if (d.scan) {
        sim.scan(r);
        out.push_back(r[540]);
      }
    }
    return out;
  };
  EXPECT_EQ(run(5), run(5));
  EXPECT_NE(run(5), run(6));
}

TEST(Simulation, TouchdownIsSeenByTheAccelerometer) {
  // Descend from 1.5 m with the collective down until the floor stops the vehicle: the IMU's
  // vertical acceleration, integrated, gives the velocity the truth has (0 on the floor), the
  // impulse of the stop included; standing on, it reads +g up.
  Simulation sim(World::load(kRoot + "/worlds/hall.yaml"), CameraIntrinsics{}, quiet());
  model::StickInput down;
  down.col = -0.15;
  double w_imu = 0.0, w_max = 0.0;  // integrated up velocity [m/s]
  const double T = 0.01;            // IMU period (100 Hz)
  for (int k = 0; k < 12000; ++k) {
    const Due d = sim.step(down);
    if (d.imu) {
      const ImuSample s = sim.imu();
      w_imu += (s.linearAccelerationFlu().z() - 9.80665) * T;
      w_max = std::min(w_max, w_imu);
    }
  }
  EXPECT_NEAR(sim.truth().position.z(), 0.1, 1e-9);  // standing on the floor
  EXPECT_LT(w_max, -0.6);                            // it did descend (0.85 m/s at the floor)
  EXPECT_NEAR(w_imu, 0.0, 0.02);                     // and the stop is in the accelerometer
  EXPECT_NEAR(sim.imu().linearAccelerationFlu().z(), 9.80665, 1e-6);
}
