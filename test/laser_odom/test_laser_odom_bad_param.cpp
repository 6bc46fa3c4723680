// LaserOdomNodelet in a real manager (laser_odom_bad_param.test): loaded through the manager's
// load_nodelet service with ~max_normal_angle_deg = 0 (outside [1, 180] deg), it is refused, one
// line on /rosout names the parameter, and laser_odom/odom is never advertised.
#include <gtest/gtest.h>
#include <nodelet/NodeletLoad.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Log.h>

#include <cstdio>
#include <mutex>
#include <string>
#include <vector>

TEST(LaserOdomNodelet, RefusesAParameterOutOfRangeWithANamedLine) {
  ros::NodeHandle nh, pnh("~");
  std::string manager, expect;
  ASSERT_TRUE(pnh.getParam("manager", manager));
  ASSERT_TRUE(pnh.getParam("expect", expect));
  std::mutex mu;
  std::vector<std::string> lines;
  bool seen = false;
  ros::Subscriber sub = nh.subscribe<rosgraph_msgs::Log>("/rosout", 100, [&](const rosgraph_msgs::LogConstPtr& m) {
    std::lock_guard<std::mutex> l(mu);
    lines.push_back(m->msg);
    if (m->msg.find(expect) != std::string::npos) seen = true;
  });
  ros::AsyncSpinner spinner(1);
  spinner.start();
  ASSERT_TRUE(ros::service::waitForService(manager + "/load_nodelet", ros::Duration(30.0)));
  // The manager's /rosout publisher connected (beside this node's own) before the line is
  // logged: /rosout does not latch.
  const ros::WallTime t0 = ros::WallTime::now();
  while (sub.getNumPublishers() < 2 && ros::WallTime::now() - t0 < ros::WallDuration(30.0))
    ros::WallDuration(0.01).sleep();
  ASSERT_GE(sub.getNumPublishers(), 2u);
  nodelet::NodeletLoad load;
  load.request.name = "/bad_laser_odom";
  load.request.type = "uav_indoor_nav/LaserOdomNodelet";
  const bool called = ros::service::call(manager + "/load_nodelet", load);
  EXPECT_FALSE(called && load.response.success) << "loaded with a parameter out of range";
  std::printf("load_nodelet: %s\n", called ? "answered, refused" : "no answer (the manager went down)");
  const ros::WallTime t1 = ros::WallTime::now();
  for (;;) {
    {
      std::lock_guard<std::mutex> l(mu);
      if (seen || ros::WallTime::now() - t1 > ros::WallDuration(20.0)) break;
    }
    ros::WallDuration(0.01).sleep();
  }
  {
    std::lock_guard<std::mutex> l(mu);
    std::string last;
    for (const auto& s : lines) last += "\n  " + s;
    EXPECT_TRUE(seen) << "no line naming the parameter; /rosout had:" << last;
  }
  ros::master::V_TopicInfo topics;
  ASSERT_TRUE(ros::master::getTopics(topics));
  for (const auto& t : topics) EXPECT_NE(t.name, "/laser_odom/odom") << "advertised by a refused nodelet";
}

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_laser_odom_bad_param");
  return RUN_ALL_TESTS();
}
