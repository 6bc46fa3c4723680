// Talks to a running SimulatorNodelet (simulator_lockstep.test) as the controller and the flow
// nodelet would: while a control/input or flow/status publisher is connected, the sim clock must
// not run past an unanswered tick / image; NaN or out-of-range inputs are rejected (the vehicle
// keeps hovering); valid inputs fly it; frames and stamps are those of docs/CONTRACT.md.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <mutex>
#include <thread>

#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <sensor_msgs/Image.h>
#include <std_msgs/Float64.h>

#include "uav_indoor_nav/ControlInput.h"
#include "uav_indoor_nav/FlowStatus.h"

namespace {

struct Probe {
  std::mutex m;
  ros::Time clock;               // latest /clock seen
  int ticks = 0, late_ticks = 0, frames = 0, late_frames = 0;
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
  ros::Publisher control = nh.advertise<uav_indoor_nav::ControlInput>("control/input", 10);
  ros::Publisher flow = nh.advertise<uav_indoor_nav::FlowStatus>("flow/status", 10);
  auto clock_sub = nh.subscribe<rosgraph_msgs::Clock>("/clock", 100, [&](const rosgraph_msgs::Clock::ConstPtr& c) {
    std::lock_guard<std::mutex> l(p.m);
    if (c->clock > p.clock) p.clock = c->clock;
  });
  auto odom_sub = nh.subscribe<nav_msgs::Odometry>("ground_truth/odom", 10, [&](const nav_msgs::Odometry::ConstPtr& o) {
    // A slow controller: 20 ms wall before answering; meanwhile the clock must not pass the tick.
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    double lon;
    {
      std::lock_guard<std::mutex> l(p.m);
      ++p.ticks;
      if (control.getNumSubscribers() > 0 && p.ticks > 5 && p.clock > o->header.stamp) ++p.late_ticks;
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
    control.publish(u);
  });
  auto image_sub = nh.subscribe<sensor_msgs::Image>("camera/image_raw", 2, [&](const sensor_msgs::Image::ConstPtr& im) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    {
      std::lock_guard<std::mutex> l(p.m);
      ++p.frames;
      if (flow.getNumSubscribers() > 0 && p.frames > 3 && p.clock > im->header.stamp) ++p.late_frames;
    }
    uav_indoor_nav::FlowStatusPtr s(new uav_indoor_nav::FlowStatus);
    s->header.stamp = im->header.stamp;
    flow.publish(s);
  });
  auto clear_sub = nh.subscribe<std_msgs::Float64>("ground_truth/clearance", 10, [&](const std_msgs::Float64::ConstPtr& c) {
    std::lock_guard<std::mutex> l(p.m);
    p.clearance = c->data;
  });
  ros::AsyncSpinner spinner(4);
  spinner.start();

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
    EXPECT_GT(p.frames, 20);
    // The simulator started only once we were connected (~start_after_publishers): we saw the
    // very first tick and every one after it.
    EXPECT_EQ(p.first_tick, ros::Time(0.02));
    EXPECT_EQ(p.gaps, 0);
  }
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_sim_lockstep");
  return RUN_ALL_TESTS();
}
