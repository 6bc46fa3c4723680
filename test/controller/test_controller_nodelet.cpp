// rostest: drives uav_indoor_nav/ControllerNodelet (loaded in a real manager) through its topics.
#include <dynamic_reconfigure/Reconfigure.h>
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>

#include <cmath>
#include <deque>
#include <limits>
#include <mutex>

#include "uav_indoor_nav/ControlInput.h"
#include "uav_indoor_nav/Reference.h"

namespace {

class ControllerNodeletTest : public ::testing::Test {
 protected:
  void SetUp() override {
    odom_pub_ = nh_.advertise<nav_msgs::Odometry>("odom", 10);
    ref_pub_ = nh_.advertise<uav_indoor_nav::Reference>("reference", 10);
    input_sub_ = nh_.subscribe("control/input", 100, &ControllerNodeletTest::onInput, this);
    // Wait (bounded) until the nodelet is connected both ways.
    const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(20.0);
    while (ros::ok() && ros::WallTime::now() < deadline &&
           (odom_pub_.getNumSubscribers() == 0 || ref_pub_.getNumSubscribers() == 0 ||
            input_sub_.getNumPublishers() == 0)) {
      ros::spinOnce();
      ros::WallDuration(0.01).sleep();
    }
    ASSERT_GT(odom_pub_.getNumSubscribers(), 0u);
    ASSERT_GT(ref_pub_.getNumSubscribers(), 0u);
    ASSERT_GT(input_sub_.getNumPublishers(), 0u);
  }

  void onInput(const uav_indoor_nav::ControlInput::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    inputs_.push_back(msg);
  }

  static nav_msgs::Odometry state(double t, double x, double y, double z, double yaw) {
    nav_msgs::Odometry o;
    o.header.stamp = ros::Time(t);
    o.header.frame_id = "odom";
    o.child_frame_id = "base_link";
    o.pose.pose.position.x = x;
    o.pose.pose.position.y = y;
    o.pose.pose.position.z = z;
    o.pose.pose.orientation.z = std::sin(yaw / 2.0);
    o.pose.pose.orientation.w = std::cos(yaw / 2.0);
    return o;
  }

  /// Publishes a state and waits (bounded) for the control input it causes.
  uav_indoor_nav::ControlInput::ConstPtr step(const nav_msgs::Odometry& o) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      inputs_.clear();
    }
    odom_pub_.publish(o);
    const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(5.0);
    while (ros::ok() && ros::WallTime::now() < deadline) {
      ros::spinOnce();
      {
        std::lock_guard<std::mutex> lock(mutex_);
        if (!inputs_.empty()) return inputs_.front();
      }
      ros::WallDuration(0.001).sleep();
    }
    return nullptr;
  }

  /// Publishes a reference and waits until the nodelet has it: the next state's output changes.
  void sendReference(const uav_indoor_nav::Reference& r) {
    ref_pub_.publish(r);
    ros::spinOnce();
  }

  ros::NodeHandle nh_;
  ros::Publisher odom_pub_, ref_pub_;
  ros::Subscriber input_sub_;
  std::mutex mutex_;
  std::deque<uav_indoor_nav::ControlInput::ConstPtr> inputs_;
};

TEST_F(ControllerNodeletTest, OneInputPerStateHoldThenTrack) {
  // 1. No reference: the first state is held, so the sticks are neutral.
  auto in = step(state(10.0, 1.0, 2.0, 1.5, 0.0));
  ASSERT_TRUE(in);
  EXPECT_EQ(in->header.stamp, ros::Time(10.0));
  EXPECT_NEAR(in->lat, 0.0, 1e-9);
  EXPECT_NEAR(in->lon, 0.0, 1e-9);
  EXPECT_NEAR(in->col, 0.0, 1e-9);
  EXPECT_NEAR(in->ped, 0.0, 1e-9);

  // 2. Drifted 0.5 m east (ahead, facing east) and 0.2 m low: fly back (lon < 0), climb.
  in = step(state(10.02, 1.5, 2.0, 1.3, 0.0));
  ASSERT_TRUE(in);
  EXPECT_EQ(in->header.stamp, ros::Time(10.02));
  EXPECT_NEAR(in->lon, -0.3059 * 0.5, 1e-6);
  EXPECT_NEAR(in->lat, 0.0, 1e-6);
  EXPECT_NEAR(in->col, 0.0509 * 0.2, 1e-6);

  // 3. A planner reference 1 m to the left (north when facing east) with a yaw to the left.
  uav_indoor_nav::Reference r;
  r.header.stamp = ros::Time(10.04);
  r.header.frame_id = "odom";
  r.position.x = 1.0;
  r.position.y = 3.0;
  r.position.z = 1.5;
  r.yaw = 0.5;
  sendReference(r);
  // The reference travels on its own connection; repeat the state until it has arrived.
  bool tracked = false;
  for (int i = 0; i < 200 && !tracked; ++i) {
    in = step(state(10.04 + 0.02 * i, 1.0, 2.0, 1.5, 0.0));
    ASSERT_TRUE(in);
    tracked = std::abs(in->lat) > 1e-6;
  }
  ASSERT_TRUE(tracked);
  EXPECT_NEAR(in->lat, 0.3059 * -1.0, 1e-6);  // target on the left: roll left
  EXPECT_NEAR(in->lon, 0.0, 1e-6);
  EXPECT_NEAR(in->ped, -0.4943 * 0.5, 1e-6);  // counter-clockwise: negative pedal
}

TEST_F(ControllerNodeletTest, NonFiniteStateGivesFiniteInput) {
  nav_msgs::Odometry o = state(20.0, 0.0, 0.0, 1.5, 0.0);
  ASSERT_TRUE(step(o));
  o.header.stamp = ros::Time(20.02);
  o.pose.pose.position.x = std::numeric_limits<double>::quiet_NaN();
  o.pose.pose.orientation.w = std::numeric_limits<double>::quiet_NaN();
  const auto in = step(o);
  ASSERT_TRUE(in);
  EXPECT_EQ(in->header.stamp, ros::Time(20.02));
  for (double v : {in->lat, in->lon, in->col, in->ped}) {
    EXPECT_TRUE(std::isfinite(v));
    EXPECT_LE(std::abs(v), 1.0);
  }
}

TEST_F(ControllerNodeletTest, ReconfigureChangesGainsAndLimits) {
  dynamic_reconfigure::Reconfigure srv;
  dynamic_reconfigure::DoubleParameter d;
  d.name = "f1";
  d.value = -0.6;
  srv.request.config.doubles.push_back(d);
  d.name = "limit_lat";
  d.value = 0.1;
  srv.request.config.doubles.push_back(d);
  ASSERT_TRUE(ros::service::waitForService("controller/set_parameters", 10000));
  ASSERT_TRUE(ros::service::call("controller/set_parameters", srv));

  uav_indoor_nav::Reference r;
  r.header.stamp = ros::Time(30.0);
  r.header.frame_id = "odom";
  r.position.z = 1.5;
  sendReference(r);
  // 0.5 m ahead of the reference (facing east): lon = F1' * 0.5 once the reference is in.
  bool tracked = false;
  uav_indoor_nav::ControlInput::ConstPtr in;
  for (int i = 0; i < 200 && !tracked; ++i) {
    in = step(state(30.0 + 0.02 * i, 0.5, 0.0, 1.5, 0.0));
    ASSERT_TRUE(in);
    tracked = std::abs(in->lon - (-0.6 * 0.5)) < 1e-6;
  }
  EXPECT_TRUE(tracked) << "lon " << in->lon;
  // 1 m north of it, facing east: the reference is on the right, lat = +0.6, saturated to 0.1.
  in = step(state(40.0, 0.0, 1.0, 1.5, 0.0));
  ASSERT_TRUE(in);
  EXPECT_NEAR(in->lat, 0.1, 1e-9);
}

}  // namespace

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_controller_nodelet");
  return RUN_ALL_TESTS();
}
