// Replay check: listens to odom (estimator) and ground_truth/odom while rosbag plays a
// recorded flight, pairs them by stamp and checks the accuracy figures against tolerances
// given as params. Truth is in map; the estimate in odom = map shifted by ~start_x, ~start_y,
// ~start_yaw (the simulator's start_pose; 0 for the synthetic bag).
#include <gtest/gtest.h>
#include <diagnostic_msgs/DiagnosticArray.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>

#include <condition_variable>
#include <map>
#include <mutex>

#include "uav_indoor_nav/common/frames.h"
#include "uav_indoor_nav/estimator/synthetic_flight.h"

using namespace uav_indoor_nav;

namespace {
struct Sample {
  Eigen::Vector3d p, v;  // ENU world, velocity in the world frame
};
Sample fromOdom(const nav_msgs::Odometry& m) {
  const auto& q = m.pose.pose.orientation;
  const Eigen::Quaterniond r(q.w, q.x, q.y, q.z);
  const auto& l = m.twist.twist.linear;
  return {Eigen::Vector3d(m.pose.pose.position.x, m.pose.pose.position.y, m.pose.pose.position.z),
          r.normalized() * Eigen::Vector3d(l.x, l.y, l.z)};
}

class ReplayCheck : public ::testing::Test {
 protected:
  std::mutex mu;
  std::condition_variable cv;
  std::map<std::int64_t, Sample> est, truth;
  ros::WallTime last_truth;
  std::size_t n_truth = 0;
  bool bad_cov = false;
  std::map<std::string, std::string> diag;  // the estimator's last diagnostic values
};
}  // namespace

TEST_F(ReplayCheck, AccuracyAgainstGroundTruth) {
  ros::NodeHandle nh, pnh("~");
  double height_max, vel_max, drift_max, min_distance, timeout, idle, sx, sy, syaw;
  int min_samples;
  pnh.param("height_rmse_max", height_max, 0.10);
  pnh.param("velocity_rmse_max", vel_max, 0.05);
  pnh.param("drift_percent_max", drift_max, 1.0);
  pnh.param("min_distance", min_distance, 20.0);
  pnh.param("min_samples", min_samples, 1000);
  pnh.param("timeout", timeout, 150.0);  // [wall s] for the whole bag
  pnh.param("idle", idle, 5.0);          // [wall s] without truth after the first: bag finished
  pnh.param("start_x", sx, 0.0);
  pnh.param("start_y", sy, 0.0);
  pnh.param("start_yaw", syaw, 0.0);
  // map -> odom: p_map = T + Rz(yaw) p_odom.
  const Eigen::Matrix3d Rz = Eigen::AngleAxisd(syaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d T(sx, sy, 0.0);

  ros::Subscriber se = nh.subscribe<nav_msgs::Odometry>("odom", 500, [&](const nav_msgs::OdometryConstPtr& m) {
    std::lock_guard<std::mutex> l(mu);
    Sample s = fromOdom(*m);
    s.p = T + Rz * s.p;
    s.v = Rz * s.v;
    for (int i : {0, 7, 14, 21, 28, 35})
      if (!(m->pose.covariance[i] > 0.0) || !(m->twist.covariance[i] > 0.0)) bad_cov = true;
    est[m->header.stamp.toNSec() / 1000000] = s;  // ms keys
  });
  ros::Subscriber st = nh.subscribe<nav_msgs::Odometry>("ground_truth/odom", 500,
                                                        [&](const nav_msgs::OdometryConstPtr& m) {
    std::lock_guard<std::mutex> l(mu);
    truth[m->header.stamp.toNSec() / 1000000] = fromOdom(*m);
    last_truth = ros::WallTime::now();
    ++n_truth;
    cv.notify_all();
  });
  // The estimator's counters: a failure names what it rejected (too old: a topic delivered late
  // on a loaded machine; resets: an IMU gap) instead of leaving only an accuracy figure.
  ros::Subscriber sd = nh.subscribe<diagnostic_msgs::DiagnosticArray>(
      "/diagnostics", 20, [&](const diagnostic_msgs::DiagnosticArrayConstPtr& m) {
        std::lock_guard<std::mutex> l(mu);
        for (const auto& st : m->status)
          if (st.name.find("estimator") != std::string::npos)
            for (const auto& kv : st.values) diag[kv.key] = kv.value;
      });
  ros::AsyncSpinner spinner(1);
  spinner.start();
  const ros::WallTime start = ros::WallTime::now();
  {
    std::unique_lock<std::mutex> l(mu);
    while (true) {
      cv.wait_for(l, std::chrono::milliseconds(500));
      const ros::WallTime now = ros::WallTime::now();
      if ((now - start).toSec() > timeout) break;
      if (n_truth > 0 && (now - last_truth).toSec() > idle) break;
    }
  }
  spinner.stop();
  std::lock_guard<std::mutex> l(mu);
  ASSERT_GT(n_truth, 0u) << "no ground_truth/odom received";
  // Score in NED (the score's convention), pairs with equal stamps.
  estimator::EstimatorScore score;
  for (const auto& t : truth) {
    const auto e = est.find(t.first);
    if (e == est.end()) continue;
    score.add(t.first * 1e-3, frames::enuToNed(e->second.p), frames::enuToNed(e->second.v),
              frames::enuToNed(t.second.p), frames::enuToNed(t.second.v));
  }
  ROS_INFO("replay: %zu pairs of %zu truth, %.1f m flown: est_height_rmse_m %.4f, est_velocity_rmse_mps %.4f, "
              "drift_percent %.3f, position_drift_m %.3f, ate_rmse_m %.3f\n",
              score.samples(), truth.size(), score.distance(), score.heightRmse(), score.velocityRmse(),
              score.driftPercent(), score.positionDrift(), score.ateRmse());
  RecordProperty("est_height_rmse_m", std::to_string(score.heightRmse()));
  RecordProperty("est_velocity_rmse_mps", std::to_string(score.velocityRmse()));
  RecordProperty("drift_percent", std::to_string(score.driftPercent()));
  RecordProperty("ate_rmse_m", std::to_string(score.ateRmse()));
  std::string counters = "estimator:";
  for (const char* k : {"imu samples", "flow samples", "rejected too old", "resets", "imu gaps", "flow gate rejections",
                        "flow forced updates", "baro gate rejections"})
    counters += std::string(" ") + k + " " + (diag.count(k) ? diag[k] : std::string("?"));
  ROS_INFO("replay: %s", counters.c_str());
  EXPECT_GE(score.samples(), static_cast<std::size_t>(min_samples)) << counters;
  EXPECT_GE(score.distance(), min_distance) << counters;
  EXPECT_LE(score.heightRmse(), height_max) << counters;
  EXPECT_LE(score.velocityRmse(), vel_max) << counters;
  EXPECT_LE(score.driftPercent(), drift_max) << counters;
  EXPECT_FALSE(bad_cov) << "odom covariance diagonal not positive";
}

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "estimator_replay_check");
  return RUN_ALL_TESTS();
}
