// rostest (issue 18): FlowNodelet in a real nodelet manager on sim time this test drives
// (/clock, 1 ms steps, paced at real time). Images of a level camera moving at a known
// velocity, 30 Hz, delivered 10 (30) ms after their stamp; imu/data at 100 Hz delivered late by
// 0, 5, 20, 50 ms, in bursts of 10 samples, and later than the flow's wait bound (100 ms).
// Within the bound no frame may be lost; beyond it every frame must be reported as timed
// out and none may use attitude extrapolated past the 20 ms limit. Prints the added
// latency (image publication to its flow/status, which follows flow/twist) per case.
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/Imu.h>

#include <algorithm>
#include <cstdio>
#include <deque>
#include <iterator>
#include <map>
#include <set>
#include <vector>

#include "flow_test_io.h"
#include "uav_indoor_nav/FlowStatus.h"
#include "uav_indoor_nav/flow/synthetic_floor.h"

using namespace uav_indoor_nav::flow;

namespace {

const double kVx = 0.3, kVy = 0.15, kHeight = 1.5;  // world ENU velocity, level flight
// Images are delivered 10 ms after their stamp within the bound (the flow must wait for the
// IMU) and 30 ms after it beyond (as the realistic twin delivers them; a flow whose clock lags
// the driver's by less than that under load still sees a frame that arrived after its stamp).
const double kWait = 0.1;                           // the flow's imu_wait_s (default)

struct Case {
  const char* name;
  double imu_delay_s;
  int burst;                   // samples delivered together (1 = one by one)
  double camera_delay_s{0.010};  // image delivered after its stamp [s]
};

struct Outcome {
  std::vector<double> stamps;  // images of the case
  std::map<double, uav_indoor_nav::FlowStatus> status;
  std::vector<double> latency_ms;  // publication to status, valid frames
};

class Driver {
 public:
  Driver() {
    clock_pub_ = nh_.advertise<rosgraph_msgs::Clock>("/clock", 10);
    image_pub_ = nh_.advertise<sensor_msgs::Image>("camera/image_raw", 20);
    info_pub_ = nh_.advertise<sensor_msgs::CameraInfo>("camera/camera_info", 1, true);
    imu_pub_ = nh_.advertise<sensor_msgs::Imu>("imu/data", 1000);
    odom_pub_ = nh_.advertise<nav_msgs::Odometry>("odom", 1000);
    status_sub_ = nh_.subscribe("flow/status", 200, &Driver::statusCb, this);
    floor_.texture = synthetic::makeTexture("speckle", 2048, 5);
    floor_.metres_per_texel = 0.002;
  }

  bool waitForConnections(double timeout) {
    auto connected = [this]() {
      return image_pub_.getNumSubscribers() > 0 &&
             imu_pub_.getNumSubscribers() > 0 &&
             odom_pub_.getNumSubscribers() > 0 &&
             info_pub_.getNumSubscribers() > 0 &&
             clock_pub_.getNumSubscribers() > 0 &&
             status_sub_.getNumPublishers() > 0;
    };
    return flow_test::waitFor(connected, timeout);
  }

  void publishInfo() { info_pub_.publish(flow_test::cameraInfo(K_)); }

  // Runs sim time for `seconds` under case c (1 ms steps paced at real time): images and odom
  // on time, IMU late by c.imu_delay_s and in bursts of c.burst.
  // The last `tail_s` run on (images included) but are not counted: a frame waits for what
  // comes after it, and at the end of a case that is the tail.
  Outcome run(const Case& c, double seconds, double tail_s = 0.3) {
    Outcome out;
    // IMU samples not yet delivered from the previous case go now (stamps stay in order).
    flushImu();
    camera_delay_ = c.camera_delay_s;
    const int counted = static_cast<int>(seconds * 1000.0 + 0.5);
    const int steps = counted + static_cast<int>(tail_s * 1000.0 + 0.5);
    ros::WallTime wall0 = ros::WallTime::now();
    for (int k = 0; k < steps && ros::ok(); ++k) {
      ++ms_;
      const double now = ms_ * 1e-3;
      rosgraph_msgs::ClockPtr clk(new rosgraph_msgs::Clock);
      clk->clock = ros::Time(now);
      clock_pub_.publish(clk);
      if (ms_ % 10 == 0) {  // 100 Hz sensors, stamped now
        pending_imu_.push_back(now);
        nav_msgs::OdometryPtr od(new nav_msgs::Odometry);
        od->header.stamp = ros::Time(now);
        od->header.frame_id = "odom";
        od->child_frame_id = "base_link";
        od->pose.pose.position.z = kHeight;
        od->pose.pose.orientation.w = 1.0;
        odom_pub_.publish(od);
      }
      // deliver IMU: the oldest burst once its newest sample is c.imu_delay_s old
      while (static_cast<int>(pending_imu_.size()) >= c.burst &&
             now + 1e-9 >= pending_imu_[c.burst - 1] + c.imu_delay_s) {
        // A frame whose wait is over (a frame stamped 100 ms after it was published and the
        // clock ran 100 ms since it arrived) must be reported timed out before the IMU that
        // would cover it arrives: wait for its status first.
        waitForTimedOut(pending_imu_[c.burst - 1], now);
        for (int i = 0; i < c.burst; ++i) {
          publishImu(pending_imu_.front());
          pending_imu_.pop_front();
        }
      }
      // A frame the delivered IMU covers must be released now: before sim time moves on
      // (which could time it out), wait for its status. The machine is shared and loaded; this
      // keeps the outcome independent of how fast the flow's callbacks get the CPU.
      if (waitForCovered()) wall0 = ros::WallTime::now() - ros::WallDuration((k + 1) * 1e-3);
      // camera frame n at round(n * 1000 / 30) ms, delivered c.camera_delay_s later
      const long n_next = frame_ + 1;
      const long stamp_ms = (n_next * 1000 + 15) / 30;
      if (ms_ >= stamp_ms + static_cast<long>(c.camera_delay_s * 1000.0 + 0.5)) {
        frame_ = n_next;
        const double ts = ros::Time(stamp_ms * 1e-3).toSec();  // as the status will carry it
        publishImage(ts);
        if (k < counted) out.stamps.push_back(ts);
        published_wall_[ts] = ros::WallTime::now();
        unanswered_.insert(ts);
        newest_image_ = ts;
      }
      ros::spinOnce();
      const ros::WallTime due = wall0 + ros::WallDuration((k + 1) * 1e-3);  // real-time pacing
      const ros::WallDuration left = due - ros::WallTime::now();
      if (left > ros::WallDuration(0)) left.sleep();
    }
    // every counted frame must have its status by now or soon
    const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(20.0);
    while (ros::ok() && ros::WallTime::now() < end) {
      ros::spinOnce();
      bool all = true;
      for (double t : out.stamps) all = all && statuses_.count(t);
      if (all) break;
      ros::WallDuration(0.001).sleep();
    }
    for (double t : out.stamps) {
      auto it = statuses_.find(t);
      if (it == statuses_.end()) continue;
      out.status[t] = it->second.first;
      if (it->second.first.quality > 0.0f)
        out.latency_ms.push_back((it->second.second - published_wall_[t]).toSec() * 1e3);
    }
    return out;
  }

 private:
  void flushImu() {
    while (!pending_imu_.empty()) {
      publishImu(pending_imu_.front());
      pending_imu_.pop_front();
    }
  }
  // Waits (wall, bounded) for the status of every published frame the delivered IMU covers.
  // Returns whether it had to wait.
  bool waitForCovered() {
    bool waited = false;
    const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(10.0);
    while (ros::ok() && ros::WallTime::now() < end) {
      ros::spinOnce();
      for (auto it = unanswered_.begin(); it != unanswered_.end();)
        it = statuses_.count(*it) ? unanswered_.erase(it) : std::next(it);
      if (unanswered_.empty() || *unanswered_.begin() > newest_imu_) return waited;
      waited = true;
      ros::WallDuration(0.0005).sleep();
    }
    return waited;
  }
  void waitForTimedOut(double imu_stamp, double now) {
    const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(10.0);
    auto due = [&]() {
      for (double t : unanswered_)
        if (t <= imu_stamp && newest_image_ - t > kWait && now - (t + camera_delay_) > kWait &&
            !statuses_.count(t))
          return true;
      return false;
    };
    while (ros::ok() && ros::WallTime::now() < end && due()) {
      ros::spinOnce();
      ros::WallDuration(0.0005).sleep();
    }
  }
  void publishImu(double t) {
    newest_imu_ = t;
    sensor_msgs::ImuPtr imu(new sensor_msgs::Imu);
    imu->header.stamp = ros::Time(t);
    imu->header.frame_id = "base_link";
    imu->orientation.w = 1.0;
    imu->linear_acceleration.z = 9.81;
    imu_pub_.publish(imu);
  }
  void publishImage(double t) {
    const Eigen::Matrix3d R_wc = CameraMounting::lookingDown().R_bc;  // level body, yaw 0
    const cv::Mat img =
        synthetic::render(floor_, K_, R_wc, Eigen::Vector3d(kVx * t, kVy * t, kHeight), 2.0, rng_);
    sensor_msgs::ImagePtr msg(new sensor_msgs::Image);
    msg->header.stamp = ros::Time(t);
    msg->header.frame_id = "camera_optical";
    msg->height = img.rows;
    msg->width = img.cols;
    msg->encoding = "mono8";
    msg->step = static_cast<uint32_t>(img.step);
    msg->data.assign(img.data, img.data + img.step * img.rows);
    image_pub_.publish(msg);
  }
  void statusCb(const uav_indoor_nav::FlowStatusConstPtr& s) {
    statuses_[s->header.stamp.toSec()] = {*s, ros::WallTime::now()};
  }

  ros::NodeHandle nh_;
  ros::Publisher clock_pub_, image_pub_, info_pub_, imu_pub_, odom_pub_;
  ros::Subscriber status_sub_;
  synthetic::Floor floor_;
  CameraIntrinsics K_;
  cv::RNG rng_{7};
  long ms_{1000}, frame_{30};  // sim time starts at 1 s
  std::deque<double> pending_imu_;
  std::map<double, std::pair<uav_indoor_nav::FlowStatus, ros::WallTime>> statuses_;
  std::map<double, ros::WallTime> published_wall_;
  std::set<double> unanswered_;  // published frames without a status yet
  double newest_imu_{-1.0}, newest_image_{-1.0}, camera_delay_{0.010};
};

Driver* driver = nullptr;

void printLatency(const char* name, std::vector<double> v) {
  if (v.empty()) {
    std::printf("latency %-22s no valid frames\n", name);
    return;
  }
  std::sort(v.begin(), v.end());
  std::printf("latency %-22s image publication -> flow/twist+status: median %.1f ms, p99 %.1f ms "
              "(%zu frames, wall, loaded machine)\n",
              name, v[v.size() / 2], v[std::min(v.size() - 1, v.size() * 99 / 100)], v.size());
}

// Frames of a case after its first `skip_s` seconds (the transition from the previous case).
std::vector<double> settled(const Outcome& o, double skip_s) {
  std::vector<double> out;
  if (o.stamps.empty()) return out;
  for (double t : o.stamps)
    if (t >= o.stamps.front() + skip_s) out.push_back(t);
  return out;
}

}  // namespace

TEST(FlowImuDelay, WithinTheBoundNoFrameIsLost) {
  ASSERT_TRUE(driver->waitForConnections(30.0));
  driver->publishInfo();
  driver->run({"warm-up", 0.0, 1}, 0.5);  // camera_info, first track
  for (const Case& c : {Case{"imu on time", 0.0, 1}, Case{"imu 5 ms late", 0.005, 1},
                        Case{"imu 20 ms late", 0.020, 1}, Case{"imu 50 ms late", 0.050, 1},
                        Case{"imu in bursts of 10", 0.0, 10}}) {
    const Outcome o = driver->run(c, 1.2);
    ASSERT_EQ(o.status.size(), o.stamps.size()) << c.name << ": a frame got no flow/status";
    int valid = 0;
    for (double t : o.stamps) {
      const auto& s = o.status.at(t);
      EXPECT_GT(s.quality, 0.0f) << c.name << ": frame " << t << " lost: " << s.message;
      EXPECT_EQ(s.message.find("timed out"), std::string::npos) << c.name << ": " << s.message;
      valid += s.quality > 0.0f;
    }
    EXPECT_EQ(valid, static_cast<int>(o.stamps.size())) << c.name;
    printLatency(c.name, o.latency_ms);
  }
}

TEST(FlowImuDelay, BeyondTheBoundEveryFrameTimesOut) {
  // Beyond the bound: a frame times out once an image imu_wait_s (0.1 s) newer has arrived, i.e.
  // at the earliest 0.1 s + one frame (33 ms) + the camera delay (30 ms) after its stamp, so an
  // IMU 150 ms late still covers most frames in time; 250 ms is past that for every frame.
  for (const Case& c : {Case{"imu 250 ms late", 0.250, 1, 0.030},
                        Case{"imu 400 ms late", 0.400, 1, 0.030}}) {
    const Outcome o = driver->run(c, 1.5);
    ASSERT_EQ(o.status.size(), o.stamps.size()) << c.name << ": a frame got no flow/status";
    const std::vector<double> frames = settled(o, 0.5);
    ASSERT_GT(frames.size(), 25u);
    int processed = 0;
    for (double t : frames) {
      const auto& s = o.status.at(t);
      EXPECT_NE(s.message.find("timed out"), std::string::npos)
          << c.name << ": frame " << t << ": " << s.message;
      if (s.quality > 0.0f) {  // used the attitude carried on from the newest sample: how far?
        ++processed;
        const auto at = s.message.find("extrapolated ");
        ASSERT_NE(at, std::string::npos) << s.message;
        double ms = 1e9;
        ASSERT_EQ(std::sscanf(s.message.c_str() + at, "extrapolated %lf ms", &ms), 1) << s.message;
        EXPECT_LE(ms, 20.0 + 1e-6) << c.name << ": " << s.message;
      }
    }
    if (c.imu_delay_s > 0.3) {
      EXPECT_EQ(processed, 0) << c.name;
    }
    std::printf("%s: %zu frames, all reported timed out, %d of them with attitude extrapolated "
                "within the 20 ms limit\n", c.name, frames.size(), processed);
  }
  // and back on time: velocity again, nothing lost once the flow has caught up
  const Outcome o = driver->run({"imu on time again", 0.0, 1}, 1.0);
  for (double t : settled(o, 0.3)) EXPECT_GT(o.status.at(t).quality, 0.0f) << o.status.at(t).message;
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_flow_imu_delay");
  ros::NodeHandle nh;
  Driver d;
  driver = &d;
  return RUN_ALL_TESTS();
}
