// Talks to a running SimulatorNodelet (simulator_lockstep.test) as the controller, the flow
// nodelet, the estimator and the laser odometry would: while a control/input, flow/status, odom
// or laser_odom/status publisher is connected, the sim clock must not run past an unanswered
// tick / image / IMU tick / scan (the estimator is slower than the controller here, so only the
// estimate's own wait can hold the clock for it); NaN or out-of-range inputs are rejected (the vehicle
// keeps hovering); valid inputs fly it; frames and stamps are those of docs/CONTRACT.md.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <mutex>
#include <thread>

#include <Eigen/Geometry>

#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <ros/topic.h>
#include <rosgraph_msgs/Clock.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/FluidPressure.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/LaserScan.h>
#include <std_msgs/Float64.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include "uav_indoor_nav/ControlInput.h"
#include "uav_indoor_nav/FlowStatus.h"
#include "uav_indoor_nav/LaserOdomStatus.h"

namespace {

struct Probe {
  std::mutex m;
  ros::Time clock;               // latest /clock seen
  int ticks = 0, late_ticks = 0, frames = 0, late_frames = 0;
  int estimates = 0, late_estimates = 0, scans = 0, late_scans = 0;
  double start_x = NAN, last_x = NAN, last_y = NAN, last_z = NAN, clearance = NAN;
  std::string frame, child;
  double stick_lon = NAN;        // what we answer with (NaN: an invalid input)
  ros::Time last_tick, first_tick;
  int gaps = 0;  // ticks that did not follow the previous one by 20 ms
};

}  // namespace

TEST(SimulatorLockstep, WaitsForAnswersRejectsBadInputsAndFlies) {
  ros::NodeHandle nh;
  Probe p;
  // The answering publishers are made once our subscriptions are connected (the simulator
  // starts when control/input and flow/status have publishers): no first tick goes unseen, on
  // however loaded a machine. pub_m guards them against the callbacks.
  std::mutex pub_m;
  ros::Publisher control, flow, estimate, laser_status;
  auto subscribers = [&](const ros::Publisher& pub) {
    std::lock_guard<std::mutex> l(pub_m);
    return pub.getNumSubscribers();
  };
  auto publish = [&](const ros::Publisher& pub, const auto& msg) {
    std::lock_guard<std::mutex> l(pub_m);
    pub.publish(msg);
  };
  auto clock_sub = nh.subscribe<rosgraph_msgs::Clock>("/clock", 100, [&](const rosgraph_msgs::Clock::ConstPtr& c) {
    std::lock_guard<std::mutex> l(p.m);
    if (c->clock > p.clock) p.clock = c->clock;
  });
  auto odom_sub = nh.subscribe<nav_msgs::Odometry>("ground_truth/odom", 10, [&](const nav_msgs::Odometry::ConstPtr& o) {
    // A slow controller: 20 ms wall before answering; meanwhile the clock must not pass the tick.
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    double lon;
    const bool answered = subscribers(control) > 0;
    {
      std::lock_guard<std::mutex> l(p.m);
      ++p.ticks;
      if (answered && p.ticks > 5 && p.clock > o->header.stamp) ++p.late_ticks;
      if (std::isnan(p.start_x)) p.start_x = o->pose.pose.position.x;
      p.last_x = o->pose.pose.position.x;
      p.last_y = o->pose.pose.position.y;
      p.last_z = o->pose.pose.position.z;
      p.frame = o->header.frame_id;
      p.child = o->child_frame_id;
      if (p.first_tick.isZero()) p.first_tick = o->header.stamp;
      else if (o->header.stamp - p.last_tick != ros::Duration(0.02)) ++p.gaps;
      p.last_tick = o->header.stamp;
      lon = p.stick_lon;
    }
    uav_indoor_nav::ControlInputPtr u(new uav_indoor_nav::ControlInput);
    u->header.stamp = o->header.stamp;
    u->lon = lon;
    publish(control, u);
  });
  auto image_sub = nh.subscribe<sensor_msgs::Image>("camera/image_raw", 2, [&](const sensor_msgs::Image::ConstPtr& im) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    const bool answered = subscribers(flow) > 0;
    {
      std::lock_guard<std::mutex> l(p.m);
      ++p.frames;
      if (answered && p.frames > 3 && p.clock > im->header.stamp) ++p.late_frames;
    }
    uav_indoor_nav::FlowStatusPtr s(new uav_indoor_nav::FlowStatus);
    s->header.stamp = im->header.stamp;
    publish(flow, s);
  });
  // The estimator: one odom per 20 ms IMU sample, 40 ms wall after it (twice the controller's).
  auto imu_sub = nh.subscribe<sensor_msgs::Imu>("imu/data", 10, [&](const sensor_msgs::Imu::ConstPtr& m) {
    if (m->header.stamp.toNSec() % 20000000 != 0) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(40));
    const bool answered = subscribers(estimate) > 0;
    {
      std::lock_guard<std::mutex> l(p.m);
      ++p.estimates;
      if (answered && p.estimates > 5 && p.clock > m->header.stamp) ++p.late_estimates;
    }
    nav_msgs::OdometryPtr o(new nav_msgs::Odometry);
    o->header.stamp = m->header.stamp;
    publish(estimate, o);
  });
  // The laser odometry: one status per scan, 20 ms wall after it (nothing else waits for scans here).
  auto scan_sub = nh.subscribe<sensor_msgs::LaserScan>("scan", 10, [&](const sensor_msgs::LaserScan::ConstPtr& m) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    const bool answered = subscribers(laser_status) > 0;
    {
      std::lock_guard<std::mutex> l(p.m);
      ++p.scans;
      if (answered && p.scans > 3 && p.clock > m->header.stamp) ++p.late_scans;
    }
    uav_indoor_nav::LaserOdomStatusPtr s(new uav_indoor_nav::LaserOdomStatus);
    s->header.stamp = m->header.stamp;
    publish(laser_status, s);
  });
  auto clear_sub = nh.subscribe<std_msgs::Float64>("ground_truth/clearance", 10, [&](const std_msgs::Float64::ConstPtr& c) {
    std::lock_guard<std::mutex> l(p.m);
    p.clearance = c->data;
  });
  ros::AsyncSpinner spinner(4);
  spinner.start();
  // Our subscriptions to the simulator's outputs connected first (condition, not a guess) ...
  {
    const ros::WallTime until = ros::WallTime::now() + ros::WallDuration(60.0);
    for (const ros::Subscriber* s : {&clock_sub, &odom_sub, &image_sub, &imu_sub, &scan_sub, &clear_sub}) {
      while (s->getNumPublishers() == 0 && ros::ok() && ros::WallTime::now() < until) ros::WallDuration(0.01).sleep();
      ASSERT_GT(s->getNumPublishers(), 0u) << s->getTopic() << " not connected after 60 s";
    }
  }
  // ... then the answers, which let the simulator start.
  {
    std::lock_guard<std::mutex> l(pub_m);
    estimate = nh.advertise<nav_msgs::Odometry>("odom", 10);
    laser_status = nh.advertise<uav_indoor_nav::LaserOdomStatus>("laser_odom/status", 10);
    flow = nh.advertise<uav_indoor_nav::FlowStatus>("flow/status", 10);
    control = nh.advertise<uav_indoor_nav::ControlInput>("control/input", 10);
  }

  auto waitTicks = [&](int n) {
    int start;
    {
      std::lock_guard<std::mutex> l(p.m);
      start = p.ticks;
    }
    const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(60.0);
    while (ros::ok() && ros::WallTime::now() < deadline) {
      {
        std::lock_guard<std::mutex> l(p.m);
        if (p.ticks >= start + n) return true;
      }
      ros::WallDuration(0.005).sleep();
    }
    return false;
  };

  // 1) NaN sticks for 1 s of sim: rejected, the vehicle keeps hovering where it started.
  ASSERT_TRUE(waitTicks(50));
  {
    std::lock_guard<std::mutex> l(p.m);
    EXPECT_EQ(p.frame, "map");
    EXPECT_EQ(p.child, "base_link_truth");
    EXPECT_NEAR(p.last_x, p.start_x, 1e-9);
    EXPECT_NEAR(p.last_z, 1.5, 1e-9);
    EXPECT_NEAR(p.clearance, 1.5, 1e-6);  // hall start: 1.5 m from the y = 15 wall
    p.stick_lon = 2.0;                    // out of range: rejected too
  }
  ASSERT_TRUE(waitTicks(25));
  {
    std::lock_guard<std::mutex> l(p.m);
    EXPECT_NEAR(p.last_x, p.start_x, 1e-9);
    p.stick_lon = 0.2;  // valid: forward (the hall start heads +x)
  }
  ASSERT_TRUE(waitTicks(75));
  {
    std::lock_guard<std::mutex> l(p.m);
    EXPECT_GT(p.last_x, p.start_x + 0.1);
    EXPECT_NEAR(p.last_y, 13.5, 0.05);
    // Lockstep: the clock never ran past a tick or an image before it was answered.
    EXPECT_EQ(p.late_ticks, 0) << "of " << p.ticks;
    EXPECT_EQ(p.late_frames, 0) << "of " << p.frames;
    EXPECT_EQ(p.late_estimates, 0) << "of " << p.estimates;
    EXPECT_EQ(p.late_scans, 0) << "of " << p.scans;
    EXPECT_GT(p.frames, 20);
    EXPECT_GT(p.estimates, 100);
    EXPECT_GT(p.scans, 80);
    // The simulator started only once we were connected (~start_after_publishers): we saw the
    // very first tick and every one after it.
    EXPECT_EQ(p.first_tick, ros::Time(0.02));
    EXPECT_EQ(p.gaps, 0);
    p.stick_lon = 0.0;  // level again for the next test (the last valid input stays applied)
  }
  ASSERT_TRUE(waitTicks(150));
}

// Runs after the lockstep test (its publishers are gone, so the simulator runs freely).
TEST(SimulatorWiring, TopicsFramesAndUnitsFollowTheContract) {
  ros::NodeHandle nh;
  const ros::Duration wait(30.0);  // sim time; the simulator runs faster than real time
  const auto imu = ros::topic::waitForMessage<sensor_msgs::Imu>("imu/data", nh, wait);
  ASSERT_TRUE(imu);
  EXPECT_EQ(imu->header.frame_id, "base_link");
  EXPECT_NEAR(imu->linear_acceleration.z, 9.80665, 0.2);  // specific force, FLU: +g up at hover
  EXPECT_NEAR(imu->orientation.w, 1.0, 1e-4);            // odom frame: level (~0.2 deg noise), start heading
  const auto scan = ros::topic::waitForMessage<sensor_msgs::LaserScan>("scan", nh, wait);
  ASSERT_TRUE(scan);
  EXPECT_EQ(scan->header.frame_id, "laser");
  EXPECT_EQ(scan->ranges.size(), 1081u);
  EXPECT_NEAR(scan->angle_min, -0.75 * M_PI, 1e-6);
  EXPECT_NEAR(scan->angle_increment, 0.25 * M_PI / 180.0, 1e-7);
  EXPECT_FLOAT_EQ(scan->range_max, 30.0f);
  const auto baro = ros::topic::waitForMessage<sensor_msgs::FluidPressure>("baro/pressure", nh, wait);
  ASSERT_TRUE(baro);
  EXPECT_NEAR(baro->fluid_pressure, 101325.0 - 17.7, 10.0);  // ~1.5 m above the floor (eq. 13)
  const auto info = ros::topic::waitForMessage<sensor_msgs::CameraInfo>("camera/camera_info", nh, wait);
  ASSERT_TRUE(info);
  EXPECT_EQ(info->header.frame_id, "camera_optical");
  EXPECT_EQ(info->width, 640u);
  EXPECT_DOUBLE_EQ(info->K[0], 457.0);  // config/camera_down.yaml
  EXPECT_DOUBLE_EQ(info->K[5], 239.5);
  const auto image = ros::topic::waitForMessage<sensor_msgs::Image>("camera/image_raw", nh, wait);
  ASSERT_TRUE(image);
  EXPECT_EQ(image->encoding, "mono8");
  EXPECT_EQ(image->width * image->height, image->data.size());

  tf2_ros::Buffer buffer;
  tf2_ros::TransformListener listener(buffer);
  auto lookup = [&](const std::string& a, const std::string& b) {
    return buffer.lookupTransform(a, b, ros::Time(0), ros::Duration(20.0));
  };
  const auto map_odom = lookup("map", "odom");  // = start pose (hall: 2.5, 13.5, yaw 0)
  EXPECT_NEAR(map_odom.transform.translation.x, 2.5, 1e-9);
  EXPECT_NEAR(map_odom.transform.translation.y, 13.5, 1e-9);
  EXPECT_NEAR(map_odom.transform.translation.z, 0.0, 1e-9);
  const auto cam = lookup("base_link", "camera_optical");  // looking down, image top = nose
  const Eigen::Quaterniond q(cam.transform.rotation.w, cam.transform.rotation.x, cam.transform.rotation.y,
                             cam.transform.rotation.z);
  EXPECT_TRUE((q.toRotationMatrix() * Eigen::Vector3d::UnitZ()).isApprox(-Eigen::Vector3d::UnitZ(), 1e-9));
  EXPECT_TRUE((q.toRotationMatrix() * Eigen::Vector3d::UnitY()).isApprox(-Eigen::Vector3d::UnitX(), 1e-9));
  EXPECT_NO_THROW(lookup("base_link", "laser"));
  const auto truth = lookup("map", "base_link_truth");
  EXPECT_NEAR(truth.transform.translation.z, 1.5, 0.1);
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_sim_lockstep");
  return RUN_ALL_TESTS();
}
