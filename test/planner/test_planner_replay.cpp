// planner_replay on a bag it did not make: 4 s along a 1.4 m passage (scans at 40 Hz from the
// laser 5 cm ahead of base_link, /odom at 50 Hz), with the references a WallFollower made from
// the same messages recorded beside them. The replay reproduces them exactly, reports the
// passage, and a changed parameter changes what it reports; a bag without /odom, and a missing
// bag, fail with a line that names the problem.
#include <geometry_msgs/TransformStamped.h>
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <sensor_msgs/LaserScan.h>
#include <tf2_msgs/TFMessage.h>
#include <uav_indoor_nav/Reference.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "../common/tool_run.h"
#include "uav_indoor_nav/planner/scan_view_msg.h"
#include "uav_indoor_nav/planner/wall_follow.h"

using namespace uav_indoor_nav::planner;

namespace {

using uav_indoor_nav::test::ToolRun;

ToolRun run(const std::string& args) { return uav_indoor_nav::test::runTool(UAV_REPLAY_TOOL, args); }

constexpr double kHalfWidth = 0.7;  // walls at y = +-0.7 m (odom frame)
constexpr double kLaserX = 0.05;    // base_link -> laser [m]

sensor_msgs::LaserScan scanAt(double x, double y, double t) {
  sensor_msgs::LaserScan s;
  s.header.stamp = ros::Time(t);
  s.header.frame_id = "laser";
  s.angle_min = -135.0 * M_PI / 180.0;
  s.angle_max = 135.0 * M_PI / 180.0;
  s.angle_increment = (s.angle_max - s.angle_min) / 1080.0;
  s.range_min = 0.1;
  s.range_max = 30.0;
  s.ranges.resize(1081);
  for (int i = 0; i < 1081; ++i) {  // heading +x: rays against the two walls
    const double th = s.angle_min + i * s.angle_increment, dy = std::sin(th);
    double r = std::numeric_limits<double>::infinity();
    if (dy > 1e-9) r = (kHalfWidth - y) / dy;
    if (dy < -1e-9) r = (-kHalfWidth - y) / dy;
    s.ranges[i] = r < s.range_max ? static_cast<float>(r) : std::numeric_limits<float>::infinity();
  }
  (void)x;
  return s;
}

// Writes the flight; with_odom false leaves /odom out. The references are those of a
// WallFollower given each scan with the latest /odom written before it.
void writeBag(const std::string& path, bool with_odom) {
  rosbag::Bag bag(path, rosbag::bagmode::Write);
  tf2_msgs::TFMessage tf;
  geometry_msgs::TransformStamped m;
  m.header.stamp = ros::Time(100.0);
  m.header.frame_id = "base_link";
  m.child_frame_id = "laser";
  m.transform.translation.x = kLaserX;
  m.transform.rotation.w = 1.0;
  tf.transforms.push_back(m);
  bag.write("/tf_static", ros::Time(100.0), tf);
  WallFollower wf;
  LaserMount mount;
  mount.x = kLaserX;
  wf.setMount(mount);
  PlannerState st;
  bool have_odom = false;
  for (int k = 0; k <= 800; ++k) {  // 200 Hz grid: odom every 4th step, scans every 5th
    const double t = 100.0 + 0.005 * k, s = t - 100.0;
    const double x = 0.5 * s, y = 0.12 * std::sin(1.5 * s);  // weaving off the centre line
    if (with_odom && k % 4 == 0) {
      nav_msgs::Odometry o;
      o.header.stamp = ros::Time(t);
      o.header.frame_id = "odom";
      o.child_frame_id = "base_link";
      o.pose.pose.position.x = x;
      o.pose.pose.position.y = y;
      o.pose.pose.position.z = 1.5;
      o.pose.pose.orientation.w = 1.0;
      o.twist.twist.linear.x = 0.5;
      o.twist.twist.linear.y = 0.18 * std::cos(1.5 * s);
      bag.write("/odom", ros::Time(t), o);
      st.position = {x, y, 1.5};
      st.velocity = {0.5, 0.18 * std::cos(1.5 * s), 0.0};
      st.yaw = 0.0;
      have_odom = true;
    }
    if (k % 5 == 0) {
      const double ts = t + 0.001;  // after the odom of the same step
      const auto scan = scanAt(x + kLaserX, y, ts);
      bag.write("/scan", ros::Time(ts), scan);
      if (!have_odom) continue;
      const PlannerReference r = wf.update(ts, scanView(scan), st);
      uav_indoor_nav::Reference ref;
      ref.header.stamp = scan.header.stamp;
      ref.header.frame_id = "odom";
      ref.position.x = r.position.x();
      ref.position.y = r.position.y();
      ref.velocity.x = r.velocity.x();
      ref.velocity.y = r.velocity.y();
      bag.write("/planner/reference", ros::Time(ts), ref);
    }
  }
  bag.close();
}

int count(const std::string& text, const std::string& what) {
  int n = 0;
  for (auto p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) ++n;
  return n;
}

}  // namespace

TEST(PlannerReplay, ReproducesTheRecordedReferences) {
  const std::string bag = "/tmp/test_planner_replay.bag";
  writeBag(bag, true);
  const ToolRun r = run(bag + " --summary");
  ASSERT_EQ(r.rc, 0) << r.out;
  EXPECT_NE(r.out.find("161 scans replayed"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("passage"), std::string::npos) << r.out;  // 1.4 m < 2 x the 1.2 m stand-off
  EXPECT_NE(r.out.find("161 compared, 0 differ"), std::string::npos) << r.out;
  // Per-scan CSV: a header and one row per scan.
  const ToolRun csv = run(bag);
  ASSERT_EQ(csv.rc, 0) << csv.out;
  EXPECT_EQ(count(csv.out, "\n10"), 161) << csv.out.substr(0, 400);  // rows start with the time, 100-104 s
  EXPECT_GE(count(csv.out, ",passage,"), 150) << csv.out.substr(0, 400);
  // A changed rule is what the replay is for: without the centring no scan is in a passage,
  // and the references differ from the recorded ones.
  const ToolRun off = run(bag + " --summary --set passage_centring=0");
  ASSERT_EQ(off.rc, 0) << off.out;
  EXPECT_EQ(off.out.find("passage"), std::string::npos) << off.out;
  EXPECT_EQ(off.out.find(" 0 differ"), std::string::npos) << off.out;
  std::remove(bag.c_str());
}

TEST(PlannerReplay, BadInputNamesTheProblem) {
  const std::string bag = "/tmp/test_planner_replay_noodom.bag";
  writeBag(bag, false);
  const ToolRun r = run(bag);
  EXPECT_NE(r.rc, 0);
  EXPECT_NE(r.out.find("0 on /odom"), std::string::npos) << r.out;
  std::remove(bag.c_str());
  const ToolRun missing = run("/tmp/no_such_flight.bag");
  EXPECT_NE(missing.rc, 0);
  EXPECT_NE(missing.out.find("cannot open /tmp/no_such_flight.bag"), std::string::npos) << missing.out;
  const ToolRun badset = run("/tmp/no_such_flight.bag --set no_such_rule=1");
  EXPECT_NE(badset.rc, 0);
  EXPECT_NE(badset.out.find("unknown name"), std::string::npos) << badset.out;
}
