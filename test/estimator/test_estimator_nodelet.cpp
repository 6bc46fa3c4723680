// EstimatorNodelet in a real nodelet manager: one odom per 20 ms tick stamped at the tick, frames
// and covariances, NaN/inf input, repeated stamps and a backwards time jump (a bag played in a
// loop) that resets the filter. Every wait is on a message, with a timeout.
#include <diagnostic_msgs/DiagnosticArray.h>
#include <geometry_msgs/TwistWithCovarianceStamped.h>
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <sensor_msgs/FluidPressure.h>
#include <sensor_msgs/Imu.h>

#include <condition_variable>
#include <cmath>
#include <limits>
#include <map>
#include <mutex>

namespace {
const double kNan = std::numeric_limits<double>::quiet_NaN();

class EstimatorNodelet : public ::testing::Test {
 protected:
  void SetUp() override {
    imu_pub = nh.advertise<sensor_msgs::Imu>("imu/data", 100);
    baro_pub = nh.advertise<sensor_msgs::FluidPressure>("baro/pressure", 100);
    flow_pub = nh.advertise<geometry_msgs::TwistWithCovarianceStamped>("flow/twist", 100);
    odom_sub = nh.subscribe("odom", 100, &EstimatorNodelet::onOdom, this);
    diag_sub = nh.subscribe("/diagnostics", 10, &EstimatorNodelet::onDiag, this);
    spinner.start();
    const ros::WallTime t0 = ros::WallTime::now();
    while ((imu_pub.getNumSubscribers() == 0 || baro_pub.getNumSubscribers() == 0 ||
            flow_pub.getNumSubscribers() == 0 || odom_sub.getNumPublishers() == 0) &&
           (ros::WallTime::now() - t0).toSec() < 20.0)
      ros::WallDuration(0.01).sleep();  // polling for the connection, bounded by the timeout
    ASSERT_GT(imu_pub.getNumSubscribers(), 0u) << "estimator did not subscribe to imu/data";
    ASSERT_GT(odom_sub.getNumPublishers(), 0u) << "estimator does not publish odom";
  }
  void onOdom(const nav_msgs::OdometryConstPtr& m) {
    std::lock_guard<std::mutex> l(mu);
    odoms[m->header.stamp.toNSec()] = m;
    ++odom_count;
    cv.notify_all();
  }
  void onDiag(const diagnostic_msgs::DiagnosticArrayConstPtr& m) {
    std::lock_guard<std::mutex> l(mu);
    for (const auto& s : m->status)
      if (s.name.find("estimator") != std::string::npos)
        for (const auto& kv : s.values) diag[kv.key] = kv.value;
    ++diag_count;
    cv.notify_all();
  }
  // Waits (timeout, wall) for the odom stamped t.
  nav_msgs::OdometryConstPtr waitOdom(double t, double timeout = 5.0) {
    std::unique_lock<std::mutex> l(mu);
    const std::uint64_t key = ros::Time(t).toNSec();
    cv.wait_for(l, std::chrono::duration<double>(timeout), [&] { return odoms.count(key) > 0; });
    auto it = odoms.find(key);
    return it == odoms.end() ? nullptr : it->second;
  }
  // Waits for a diagnostics message where key's value (a number) reaches at least v.
  double waitDiag(const std::string& key, double v, double timeout = 10.0) {
    std::unique_lock<std::mutex> l(mu);
    cv.wait_for(l, std::chrono::duration<double>(timeout),
                [&] { return diag.count(key) && std::stod(diag[key]) >= v; });
    return diag.count(key) ? std::stod(diag[key]) : -1.0;
  }
  void imu(double t, double fx = 0.0) {
    sensor_msgs::ImuPtr m(new sensor_msgs::Imu);
    m->header.stamp = ros::Time(t);
    m->header.frame_id = "base_link";
    m->orientation.w = 1.0;
    m->linear_acceleration.x = fx;
    m->linear_acceleration.z = 9.80665;  // specific force FLU at rest
    imu_pub.publish(m);
  }
  void baro(double t, double p = 101307.0) {
    sensor_msgs::FluidPressurePtr m(new sensor_msgs::FluidPressure);
    m->header.stamp = ros::Time(t);
    m->fluid_pressure = p;
    baro_pub.publish(m);
  }
  void flow(double t, double vx) {
    geometry_msgs::TwistWithCovarianceStampedPtr m(new geometry_msgs::TwistWithCovarianceStamped);
    m->header.stamp = ros::Time(t);
    m->header.frame_id = "base_link";
    m->twist.twist.linear.x = vx;
    m->twist.covariance[0] = m->twist.covariance[7] = 9e-4;
    flow_pub.publish(m);
  }
  // Flies [t0, t0 + duration) at 100 Hz: forward flow vx, baro 50 Hz; waits for each tick's odom.
  void run(double t0, double duration, double vx) {
    const int n = static_cast<int>(std::lround(duration * 100));
    for (int k = 0; k < n; ++k) {
      const double t = t0 + 0.01 * k;
      if (k % 3 == 0) flow(t - 0.015, vx);
      if (k % 2 == 0) baro(t);
      imu(t);
      if (k % 2 == 0) {
        ASSERT_TRUE(waitOdom(t)) << "no odom for tick " << t;
      }
    }
  }
  std::size_t count() {
    std::lock_guard<std::mutex> l(mu);
    return odom_count;
  }

  ros::NodeHandle nh;
  ros::AsyncSpinner spinner{1};
  ros::Publisher imu_pub, baro_pub, flow_pub;
  ros::Subscriber odom_sub, diag_sub;
  std::mutex mu;
  std::condition_variable cv;
  std::map<std::uint64_t, nav_msgs::OdometryConstPtr> odoms;
  std::map<std::string, std::string> diag;
  std::size_t odom_count = 0, diag_count = 0;
};
}  // namespace

TEST_F(EstimatorNodelet, TicksNaNAndBagLoop) {
  // 1) 2 s at 0.5 m/s forward: one odom per tick, stamped at the tick.
  run(100.0, 2.0, 0.5);
  const auto o = waitOdom(101.98);
  ASSERT_TRUE(o);
  EXPECT_EQ(o->header.frame_id, "odom");
  EXPECT_EQ(o->child_frame_id, "base_link");
  EXPECT_NEAR(o->pose.pose.position.z, 1.5, 0.05);  // initial_height, P0 from the first samples
  EXPECT_GT(o->pose.pose.position.x, 0.5);          // ENU x = forward at zero yaw
  EXPECT_NEAR(o->twist.twist.linear.x, 0.5, 0.05);  // body FLU
  for (int i : {0, 7, 14, 21, 28, 35}) {
    EXPECT_GT(o->pose.covariance[i], 0.0) << i;
    EXPECT_GT(o->twist.covariance[i], 0.0) << i;
  }
  EXPECT_EQ(count(), 100u);

  // 2) NaN and inf in every input: rejected, counted, the output stays finite.
  {
    sensor_msgs::ImuPtr m(new sensor_msgs::Imu);
    m->header.stamp = ros::Time(102.0);
    m->orientation.w = 1.0;
    m->linear_acceleration.z = kNan;
    imu_pub.publish(m);  // a NaN sample at the tick stamp: no tick from it
    baro(101.995, kNan);
    flow(101.99, std::numeric_limits<double>::infinity());
  }
  run(102.0, 0.5, 0.5);
  EXPECT_GE(waitDiag("rejected non-finite", 3.0), 3.0);
  const auto after = waitOdom(102.48);
  ASSERT_TRUE(after);
  EXPECT_TRUE(std::isfinite(after->pose.pose.position.x));
  EXPECT_NEAR(after->twist.twist.linear.x, 0.5, 0.05);

  // 3) dt <= 0: the same IMU stamp again gives no second odom.
  const std::size_t before = count();
  imu(102.49);
  imu(102.49);
  imu(102.50);
  ASSERT_TRUE(waitOdom(102.50));
  EXPECT_EQ(count(), before + 1);
  EXPECT_GE(waitDiag("rejected dt <= 0", 1.0), 1.0);

  // 4) Backwards time jump (bag loop): the filter resets, x starts from 0 again.
  {
    std::lock_guard<std::mutex> l(mu);
    odoms.clear();
  }
  const double x_before = after->pose.pose.position.x;
  EXPECT_GT(x_before, 1.0);
  run(100.0, 0.4, 0.0);  // hover this time
  const auto looped = waitOdom(100.38);
  ASSERT_TRUE(looped);
  EXPECT_LT(std::abs(looped->pose.pose.position.x), 0.05);
  EXPECT_NEAR(looped->pose.pose.position.z, 1.5, 0.05);
  EXPECT_GE(waitDiag("resets", 1.0), 1.0);
}

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_estimator_nodelet");
  return RUN_ALL_TESTS();
}
