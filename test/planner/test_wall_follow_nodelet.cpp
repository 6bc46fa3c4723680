// rostest: WallFollowNodelet answers every scan with one reference (same stamp, the state's
// frame), also for NaN ranges, an all-inf scan and a mismatched angle_increment (hover, no NaN).
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <sensor_msgs/LaserScan.h>
#include <visualization_msgs/MarkerArray.h>

#include <cmath>
#include <limits>

#include "uav_indoor_nav/Reference.h"

namespace {
constexpr double kWait = 10.0;  // [s] wall-clock timeout per wait

class WallFollowNodeletTest : public ::testing::Test {
 protected:
  void SetUp() override {
    scan_pub_ = nh_.advertise<sensor_msgs::LaserScan>("scan", 10);
    odom_pub_ = nh_.advertise<nav_msgs::Odometry>("ground_truth/odom", 10);
    ref_sub_ = nh_.subscribe("reference", 50, &WallFollowNodeletTest::onRef, this);
    marker_sub_ = nh_.subscribe<visualization_msgs::MarkerArray>(
        "planner/markers", 5, [this](const visualization_msgs::MarkerArray::ConstPtr& m) { markers_ = m; });
    ASSERT_TRUE(waitFor([&] {
      return scan_pub_.getNumSubscribers() > 0 && odom_pub_.getNumSubscribers() > 0 && ref_sub_.getNumPublishers() > 0;
    })) << "WallFollowNodelet did not connect";
  }
  template <class P>
  bool waitFor(P pred) {
    const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(kWait);
    while (ros::ok() && ros::WallTime::now() < end) {
      ros::spinOnce();
      if (pred()) return true;
      ros::WallDuration(0.002).sleep();
    }
    ros::spinOnce();
    return pred();
  }
  void onRef(const uav_indoor_nav::Reference::ConstPtr& r) { last_ = r; ++count_; }

  sensor_msgs::LaserScanPtr corridorScan(double stamp) {
    auto s = boost::make_shared<sensor_msgs::LaserScan>();
    s->header.stamp = ros::Time(stamp);
    s->header.frame_id = "laser";
    s->angle_min = -135.0 * M_PI / 180.0;
    s->angle_max = 135.0 * M_PI / 180.0;
    s->angle_increment = (s->angle_max - s->angle_min) / 1080.0;
    s->range_min = 0.1;
    s->range_max = 30.0;
    s->ranges.resize(1081);
    for (int i = 0; i < 1081; ++i) {  // walls at y = +1.2 and y = -1.8
      const double a = s->angle_min + i * s->angle_increment, sa = std::sin(a);
      s->ranges[i] = sa > 1e-6 ? 1.2 / sa : sa < -1e-6 ? -1.8 / sa : std::numeric_limits<float>::infinity();
      if (s->ranges[i] > 30.0f) s->ranges[i] = std::numeric_limits<float>::infinity();
    }
    return s;
  }
  void publishOdom(double x = 2.0, double y = 3.0) {
    auto o = boost::make_shared<nav_msgs::Odometry>();
    o->header.frame_id = "map";
    o->child_frame_id = "base_link_truth";
    o->pose.pose.position.x = x;
    o->pose.pose.position.y = y;
    o->pose.pose.position.z = 1.5;
    o->pose.pose.orientation.z = std::sin(0.25);
    o->pose.pose.orientation.w = std::cos(0.25);  // yaw 0.5
    odom_pub_.publish(o);
  }
  /// Publishes the scan and waits for the reference with its stamp.
  uav_indoor_nav::Reference::ConstPtr answer(const sensor_msgs::LaserScanPtr& s) {
    const ros::Time stamp = s->header.stamp;
    const int before = count_;
    scan_pub_.publish(s);
    if (!waitFor([&] { return count_ > before && last_ && last_->header.stamp == stamp; })) return nullptr;
    EXPECT_EQ(count_, before + 1) << "exactly one reference per scan";
    return last_;
  }
  // Until the state has arrived the nodelet answers in its default frame: scans every 25 ms from
  // *t with the state until it answers in "map" (that answer in *r).
  bool answerInMap(double* t, uav_indoor_nav::Reference::ConstPtr* r) {
    return waitFor([&] {
      publishOdom();
      *r = answer(corridorScan(*t += 0.025));
      return *r && (*r)->header.frame_id == "map";
    });
  }
  static bool finite(const uav_indoor_nav::Reference& r) {
    return std::isfinite(r.position.x) && std::isfinite(r.position.y) && std::isfinite(r.position.z) &&
           std::isfinite(r.velocity.x) && std::isfinite(r.velocity.y) && std::isfinite(r.acceleration.x) &&
           std::isfinite(r.acceleration.y) && std::isfinite(r.yaw) && std::isfinite(r.yaw_rate);
  }

  ros::NodeHandle nh_;
  ros::Publisher scan_pub_, odom_pub_;
  ros::Subscriber ref_sub_, marker_sub_;
  uav_indoor_nav::Reference::ConstPtr last_;
  visualization_msgs::MarkerArray::ConstPtr markers_;
  int count_ = 0;
};

TEST_F(WallFollowNodeletTest, OneReferencePerScanAndHoverOnBadInput) {
  ASSERT_EQ(ros::NodeHandle("~").param<std::string>("mode", "wall_follow"), "wall_follow");
  double t = 100.0;
  uav_indoor_nav::Reference::ConstPtr r;
  ASSERT_TRUE(answerInMap(&t, &r));
  // Good scans: wall following moves the reference forward, at the flight height.
  for (int i = 0; i < 20; ++i) {
    r = answer(corridorScan(t += 0.025));
    ASSERT_TRUE(r);
  }
  EXPECT_TRUE(finite(*r));
  EXPECT_EQ(r->header.frame_id, "map");
  EXPECT_NEAR(r->position.z, 1.5, 1e-9);
  EXPECT_GT(std::hypot(r->velocity.x, r->velocity.y), 0.05);
  // rviz markers (forces, virtual target, fitted line) while someone listens.
  ASSERT_TRUE(waitFor([&] { return markers_ && markers_->markers.size() == 6; }));
  int lines = 0;
  for (const auto& m : markers_->markers) {
    EXPECT_EQ(m.header.frame_id, "map");
    if (m.ns == "wall_line" && m.action == visualization_msgs::Marker::ADD && m.points.size() == 2) ++lines;
  }
  EXPECT_EQ(lines, 1);

  auto expectHover = [&](const sensor_msgs::LaserScanPtr& s, const char* what) {
    const auto h = answer(s);
    ASSERT_TRUE(h) << what << ": no reference";
    EXPECT_TRUE(finite(*h)) << what;
    EXPECT_EQ(h->velocity.x, 0.0) << what;
    EXPECT_EQ(h->velocity.y, 0.0) << what;
    EXPECT_EQ(h->acceleration.x, 0.0) << what;
    EXPECT_EQ(h->yaw_rate, 0.0) << what;
    EXPECT_NEAR(h->position.z, 1.5, 1e-9) << what;
  };
  auto nan_scan = corridorScan(t += 0.025);
  for (auto& v : nan_scan->ranges) v = std::numeric_limits<float>::quiet_NaN();
  expectHover(nan_scan, "NaN ranges");
  auto inf_scan = corridorScan(t += 0.025);
  for (auto& v : inf_scan->ranges) v = std::numeric_limits<float>::infinity();
  expectHover(inf_scan, "all-inf scan");
  auto bad_inc = corridorScan(t += 0.025);
  bad_inc->angle_increment *= 2.0;
  expectHover(bad_inc, "angle_increment vs beam count");
  auto empty = corridorScan(t += 0.025);
  empty->ranges.clear();
  expectHover(empty, "empty scan");
  // And it recovers on a good scan.
  r = answer(corridorScan(t += 0.025));
  ASSERT_TRUE(r);
  EXPECT_TRUE(finite(*r));
}
TEST_F(WallFollowNodeletTest, HoverHoldsWhereHoverStarted) {
  ASSERT_EQ(ros::NodeHandle("~").param<std::string>("mode", "wall_follow"), "hover");
  double t = 200.0;
  uav_indoor_nav::Reference::ConstPtr r;
  ASSERT_TRUE(answerInMap(&t, &r));
  EXPECT_NEAR(r->position.x, 2.0, 1e-9);
  EXPECT_NEAR(r->position.y, 3.0, 1e-9);
  EXPECT_NEAR(r->position.z, 1.5, 1e-9);
  EXPECT_NEAR(r->yaw, 0.5, 1e-9);
  // The vehicle drifts: the reference stays at the hover point, velocity 0.
  for (int i = 0; i < 5; ++i) {
    publishOdom(2.5, 3.4);
    r = answer(corridorScan(t += 0.025));
    ASSERT_TRUE(r);
  }
  EXPECT_NEAR(r->position.x, 2.0, 1e-9);
  EXPECT_NEAR(r->position.y, 3.0, 1e-9);
  EXPECT_EQ(r->velocity.x, 0.0);
  EXPECT_EQ(r->velocity.y, 0.0);
  EXPECT_NEAR(r->yaw, 0.5, 1e-9);
  // Bad scans in hover: still the hover reference, one per scan.
  auto nan_scan = corridorScan(t += 0.025);
  for (auto& v : nan_scan->ranges) v = std::numeric_limits<float>::quiet_NaN();
  r = answer(nan_scan);
  ASSERT_TRUE(r);
  EXPECT_NEAR(r->position.x, 2.0, 1e-9);
  EXPECT_TRUE(finite(*r));
}
// ~step_at / ~step_m (hover step response): the hold point moves ~step_m along the state frame's
// x axis from the first scan stamped at or after ~step_at; a ~step_m outside [-5, 5] m is refused
// with an error and no step (~expect_step_m says which the launch file set up).
TEST_F(WallFollowNodeletTest, HoverStepsTheHoldPointAtStepAt) {
  const double expect = ros::NodeHandle("~").param("expect_step_m", 1.0);
  double t = 200.0;
  uav_indoor_nav::Reference::ConstPtr r;
  ASSERT_TRUE(answerInMap(&t, &r));
  ASSERT_LT(t, 210.0);
  EXPECT_NEAR(r->position.x, 2.0, 1e-9);
  while (t < 210.0 - 1e-9) r = answer(corridorScan(t += 0.025));  // ~step_at is 209.99 s
  ASSERT_TRUE(r);
  EXPECT_NEAR(r->position.x, 2.0 + expect, 1e-9);
  EXPECT_NEAR(r->position.y, 3.0, 1e-9);
  EXPECT_NEAR(r->yaw, 0.5, 1e-9);
  r = answer(corridorScan(t += 0.025));
  ASSERT_TRUE(r);
  EXPECT_NEAR(r->position.x, 2.0 + expect, 1e-9);
  EXPECT_EQ(r->velocity.x, 0.0);
}
}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_wall_follow_nodelet");
  return RUN_ALL_TESTS();
}
