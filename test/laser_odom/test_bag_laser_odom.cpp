// bag_laser_odom on a bag it did not make: a synthetic 20 s loop in the furnished room (scans
// at 40 Hz, a level AHRS at 100 Hz, the truth at 50 Hz) written with rosbag; its heading is
// scored against the truth. A missing bag, a bag without truth and one without scans fail with
// a line that names the problem.
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/LaserScan.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <random>
#include <string>

#include "../common/tool_run.h"
#include "uav_indoor_nav/laser_odom/synthetic_scans.h"

using namespace uav_indoor_nav::laser_odom;

namespace {

using uav_indoor_nav::test::ToolRun;

ToolRun run(const std::string& args) { return uav_indoor_nav::test::runTool(UAV_BAG_TOOL, args); }

geometry_msgs::Quaternion yawQuaternion(double yaw) {
  geometry_msgs::Quaternion q;
  q.z = std::sin(0.5 * yaw);
  q.w = std::cos(0.5 * yaw);
  return q;
}

// Writes the loop; with_truth / with_scans leave a part out.
void writeBag(const std::string& path, bool with_truth, bool with_scans) {
  rosbag::Bag bag(path, rosbag::bagmode::Write);
  std::mt19937 rng(5);
  const auto world = furnishedRoom();
  const SyntheticLaser laser;
  auto pose = [](double t) {
    const double th = 0.2 * t;
    return Pose2{2.0 + 4.0 * std::cos(th), 1.0 + 2.2 * std::sin(th), wrapAngle(th + 1.5707963)};
  };
  for (int k = 0; k <= 2000; ++k) {  // 100 Hz grid: IMU every step, truth every 2nd, scans every 4th
    const double t = 100.0 + 0.01 * k;
    const ros::Time stamp(t);
    const Pose2 p = pose(t - 100.0);
    sensor_msgs::Imu imu;
    imu.header.stamp = stamp;
    imu.orientation = yawQuaternion(p.yaw);
    imu.angular_velocity.z = 0.2;
    bag.write("/imu/data", stamp, imu);
    if (with_truth && k % 2 == 0) {
      nav_msgs::Odometry o;
      o.header.stamp = stamp;
      o.pose.pose.position.x = p.x;
      o.pose.pose.position.y = p.y;
      o.pose.pose.orientation = yawQuaternion(p.yaw);
      bag.write("/ground_truth/odom", stamp, o);
    }
    if (with_scans && k % 4 == 0) {
      const Scan s = simulateScan(world, p, laser, &rng, t);
      sensor_msgs::LaserScan m;
      m.header.stamp = stamp;
      m.header.frame_id = "laser";
      m.angle_min = s.angle_min;
      m.angle_increment = s.angle_increment;
      m.angle_max = s.angle_min + s.angle_increment * (laser.beams - 1);
      m.range_min = s.range_min;
      m.range_max = s.range_max;
      m.ranges = s.ranges;
      bag.write("/scan", stamp, m);
    }
  }
  bag.close();
}

double finalError(const std::string& out) {
  const auto at = out.find("chain yaw error final ");
  if (at == std::string::npos) return NAN;
  return std::atof(out.c_str() + at + std::string("chain yaw error final ").size());
}

}  // namespace

TEST(BagLaserOdom, ScoresALoopAgainstItsTruth) {
  const std::string bag = ::testing::TempDir() + "/bag_laser_odom_loop.bag";
  writeBag(bag, true, true);
  const ToolRun r = run(bag);
  ASSERT_EQ(r.rc, 0) << r.out;
  EXPECT_NE(r.out.find("501 scans"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("0 without a match"), std::string::npos) << r.out;
  // 230 deg of turn with 1 cm noise: a tenth of a degree at most.
  EXPECT_LT(std::abs(finalError(r.out)), 0.1) << r.out;
  // The keyframe options reach the matcher: more keyframes with a shorter distance.
  const ToolRun shorter = run(bag + " --keyframe-distance-m 0.2");
  ASSERT_EQ(shorter.rc, 0) << shorter.out;
  auto keyframes = [](const std::string& out) { return std::atoi(out.c_str() + out.find("scans, ") + 7); };
  EXPECT_GT(keyframes(shorter.out), keyframes(r.out)) << r.out << shorter.out;
}

TEST(BagLaserOdom, OutBagCarriesThisRunsOdometry) {
  // --out-bag: the input's messages and this run's laser_odom/odom (one per matched scan after
  // the first), the pose in the odometry frame as the nodelet publishes it.
  const std::string dir = ::testing::TempDir();
  const std::string in = dir + "/bag_laser_odom_in.bag", out = dir + "/bag_laser_odom_out.bag";
  writeBag(in, true, true);
  const ToolRun r = run(in + " --out-bag " + out);
  ASSERT_EQ(r.rc, 0) << r.out;
  EXPECT_NE(r.out.find("wrote " + out + " (500 /laser_odom/odom"), std::string::npos) << r.out;
  rosbag::Bag b(out, rosbag::bagmode::Read);
  int scans = 0, odom = 0;
  nav_msgs::Odometry last;
  for (const rosbag::MessageInstance& m : rosbag::View(b)) {
    if (m.getTopic() == "/scan") ++scans;
    if (auto o = m.instantiate<nav_msgs::Odometry>(); o && m.getTopic() == "/laser_odom/odom") {
      ++odom;
      last = *o;
    }
  }
  EXPECT_EQ(scans, 501);
  EXPECT_EQ(odom, 500);
  EXPECT_EQ(last.header.frame_id, "laser_odom");
  EXPECT_EQ(last.child_frame_id, "laser");
  EXPECT_GT(last.pose.covariance[0], 0.0);
  EXPECT_EQ(last.pose.covariance[14], 1e6);  // z is not observed
  EXPECT_TRUE(std::isfinite(last.twist.twist.linear.x));
  const ToolRun bad = run(in + " --out-bag " + dir + "/no_such_dir/x.bag");
  EXPECT_NE(bad.rc, 0);
  EXPECT_NE(bad.out.find("cannot write"), std::string::npos) << bad.out;
}

TEST(BagLaserOdom, BadInputIsNamed) {
  const std::string dir = ::testing::TempDir();
  ToolRun r = run(dir + "/no_such.bag");
  EXPECT_NE(r.rc, 0);
  EXPECT_NE(r.out.find("cannot open"), std::string::npos) << r.out;
  writeBag(dir + "/bag_laser_odom_no_truth.bag", false, true);
  r = run(dir + "/bag_laser_odom_no_truth.bag");
  EXPECT_NE(r.rc, 0);
  EXPECT_NE(r.out.find("has no /ground_truth/odom"), std::string::npos) << r.out;
  writeBag(dir + "/bag_laser_odom_no_scans.bag", true, false);
  r = run(dir + "/bag_laser_odom_no_scans.bag");
  EXPECT_NE(r.rc, 0);
  EXPECT_NE(r.out.find("has no /scan"), std::string::npos) << r.out;
  r = run(dir + "/bag_laser_odom_no_truth.bag --bogus");
  EXPECT_EQ(WEXITSTATUS(r.rc), 2);
  EXPECT_NE(r.out.find("unknown argument --bogus"), std::string::npos) << r.out;
}
