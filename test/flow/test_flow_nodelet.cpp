// rostest: FlowNodelet loaded into a real nodelet manager. Feeds synthetic floor images
// (a level camera moving at a known velocity over a textured floor) and bad input; waits on
// the flow/status of each image (same stamp, with a timeout; no sleeps that guess at
// timing) and checks quality 0 / no twist / no NaN for the bad ones.
#include <geometry_msgs/TwistWithCovarianceStamped.h>
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/image_encodings.h>

#include <cmath>
#include <map>
#include <opencv2/imgproc.hpp>
#include <set>
#include <vector>

#include "flow_test_io.h"
#include "uav_indoor_nav/FlowStatus.h"
#include "uav_indoor_nav/flow/synthetic_floor.h"

using namespace uav_indoor_nav::flow;

namespace {

const double kVx = 0.4, kVy = -0.2, kHeight = 1.5;  // world ENU velocity, level flight

class Feeder {
 public:
  Feeder() {
    image_pub_ = nh_.advertise<sensor_msgs::Image>("camera/image_raw", 5);
    info_pub_ = nh_.advertise<sensor_msgs::CameraInfo>("camera/camera_info", 1, true);
    imu_pub_ = nh_.advertise<sensor_msgs::Imu>("imu/data", 1000);
    odom_pub_ = nh_.advertise<nav_msgs::Odometry>("odom", 1000);
    status_sub_ = nh_.subscribe("flow/status", 100, &Feeder::statusCb, this);
    twist_sub_ = nh_.subscribe("flow/twist", 100, &Feeder::twistCb, this);
    floor_.texture = synthetic::makeTexture("speckle", 2048, 5);
    floor_.metres_per_texel = 0.002;
  }

  bool waitForConnections(double timeout) {
    auto connected = [this]() {
      return image_pub_.getNumSubscribers() > 0 &&
             imu_pub_.getNumSubscribers() > 0 &&
             odom_pub_.getNumSubscribers() > 0 &&
             info_pub_.getNumSubscribers() > 0 &&
             status_sub_.getNumPublishers() > 0 &&
             twist_sub_.getNumPublishers() > 0;
    };
    return flow_test::waitFor(connected, timeout);
  }

  void publishInfo(const std::vector<double>& D = {0, 0, 0, 0, 0}) {
    info_pub_.publish(flow_test::cameraInfo(K_, D));
  }

  // IMU (level, at rest in attitude) and odom height at 100 Hz up to t_end, skipping
  // stamps inside [gap_from, gap_to).
  void publishSensorsUntil(double t_end) {
    while (sensor_t_ <= t_end + 1e-9) {
      const double t = sensor_t_;
      sensor_t_ += 0.01;
      if (t >= gap_from_ && t < gap_to_) continue;
      sensor_msgs::ImuPtr imu(new sensor_msgs::Imu);
      imu->header.stamp = ros::Time(t);
      imu->header.frame_id = "base_link";
      imu->orientation.w = 1.0;
      imu->linear_acceleration.z = 9.81;
      imu_pub_.publish(imu);
      nav_msgs::OdometryPtr od(new nav_msgs::Odometry);
      od->header.stamp = ros::Time(t);
      od->header.frame_id = "odom";
      od->child_frame_id = "base_link";
      od->pose.pose.position.z = kHeight;
      od->pose.pose.orientation.w = 1.0;
      odom_pub_.publish(od);
    }
  }
  double nextSensorStamp() const { return sensor_t_; }
  void setImuGap(double from, double to) {
    gap_from_ = from;
    gap_to_ = to;
  }

  cv::Mat render(double t) {
    Eigen::Matrix3d R_wc = CameraMounting::lookingDown().R_bc;  // level body, yaw 0
    const Eigen::Vector3d p(kVx * t, kVy * t, kHeight);
    return synthetic::render(floor_, K_, R_wc, p, 2.0, rng_);
  }

  // Publishes one image and waits for the flow/status with its stamp.
  bool feed(const cv::Mat& img, const std::string& encoding, double t,
            uav_indoor_nav::FlowStatus* status, double timeout = 10.0) {
    publishSensorsUntil(t + 0.1);  // sensors run ahead of the images
    sensor_msgs::ImagePtr msg(new sensor_msgs::Image);
    msg->header.stamp = ros::Time(t);
    msg->header.frame_id = "camera_optical";
    msg->height = img.rows;
    msg->width = img.cols;
    msg->encoding = encoding;
    msg->step = static_cast<uint32_t>(img.step);
    msg->data.assign(img.data, img.data + img.step * img.rows);
    const ros::Time stamp = msg->header.stamp;
    statuses_.erase(stamp);
    image_pub_.publish(msg);
    const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(timeout);
    while (ros::ok() && ros::WallTime::now() < end) {
      ros::spinOnce();
      auto it = statuses_.find(stamp);
      if (it != statuses_.end()) {
        *status = it->second;
        return true;
      }
      ros::WallDuration(0.001).sleep();
    }
    return false;
  }

  cv::Mat asEncoding(const cv::Mat& gray, const std::string& encoding) {
    cv::Mat out;
    if (encoding == sensor_msgs::image_encodings::BGR8) cv::cvtColor(gray, out, cv::COLOR_GRAY2BGR);
    else if (encoding == sensor_msgs::image_encodings::RGB8) cv::cvtColor(gray, out, cv::COLOR_GRAY2RGB);
    else out = gray;
    return out;
  }

  std::map<ros::Time, geometry_msgs::TwistWithCovarianceStamped> twists_;
  std::map<ros::Time, uav_indoor_nav::FlowStatus> statuses_;
  CameraIntrinsics K_;

 private:
  void statusCb(const uav_indoor_nav::FlowStatusConstPtr& s) { statuses_[s->header.stamp] = *s; }
  void twistCb(const geometry_msgs::TwistWithCovarianceStampedConstPtr& t) {
    twists_[t->header.stamp] = *t;
  }
  ros::NodeHandle nh_;
  ros::Publisher image_pub_, info_pub_, imu_pub_, odom_pub_;
  ros::Subscriber status_sub_, twist_sub_;
  synthetic::Floor floor_;
  cv::RNG rng_{3};
  double sensor_t_{0.0}, gap_from_{1e9}, gap_to_{1e9};
};

Feeder* feeder = nullptr;
double t_now = 1.0;                // stamps of the images fed so far
std::set<ros::Time> bad_stamps;    // images that must not give a twist (nor their intervals)

double nextStamp() { return t_now += 1.0 / 30.0; }

// A good frame pair; returns the qualities of the second frame.
void expectGoodFrames(const std::string& encoding, int frames) {
  uav_indoor_nav::FlowStatus st;
  for (int k = 0; k < frames; ++k) {
    const double t = nextStamp();
    ASSERT_TRUE(feeder->feed(feeder->asEncoding(feeder->render(t), encoding), encoding, t, &st));
    if (k > 0) {
      EXPECT_GT(st.quality, 0.0f) << encoding << ": " << st.message;
      EXPECT_GT(st.inliers, 25u);
    }
  }
}

void expectBad(const cv::Mat& img, const std::string& encoding, double t, const std::string& why) {
  uav_indoor_nav::FlowStatus st;
  ASSERT_TRUE(feeder->feed(img, encoding, t, &st)) << why << ": no flow/status";
  EXPECT_EQ(st.quality, 0.0f) << why;
  EXPECT_FALSE(st.message.empty()) << why;
  EXPECT_TRUE(std::isfinite(st.residual_px) && std::isfinite(st.latency_ms)) << why;
  bad_stamps.insert(ros::Time(t));
}

}  // namespace

TEST(FlowNodelet, MissingCameraInfoThenGoodFrames) {
  ASSERT_TRUE(feeder->waitForConnections(30.0));
  // No camera_info yet: quality 0 on every frame.
  for (int k = 0; k < 3; ++k) {
    const double t = nextStamp();
    expectBad(feeder->render(t), "mono8", t, "missing camera_info");
  }
  feeder->publishInfo();
  // camera_info is latched; the first frames after it may still race it: wait for quality.
  uav_indoor_nav::FlowStatus st;
  for (int k = 0; k < 60 && st.quality == 0.0f; ++k) {
    const double t = nextStamp();
    ASSERT_TRUE(feeder->feed(feeder->render(t), "mono8", t, &st));
  }
  ASSERT_GT(st.quality, 0.0f) << st.message;
  expectGoodFrames("mono8", 5);
}

TEST(FlowNodelet, VelocityMatchesTheMotion) {
  expectGoodFrames("mono8", 6);
  const double t_last = t_now;
  int n = 0;
  for (const auto& kv : feeder->twists_) {
    if (kv.first.toSec() < t_last - 0.15) continue;
    const auto& v = kv.second.twist.twist.linear;
    // Level body, yaw 0: FLU body velocity = ENU world velocity.
    EXPECT_NEAR(v.x, kVx, 0.02);
    EXPECT_NEAR(v.y, kVy, 0.02);
    EXPECT_NEAR(v.z, 0.0, 0.02);
    EXPECT_EQ(kv.second.header.frame_id, "base_link");
    EXPECT_GT(kv.second.twist.covariance[0], 0.0);
    ++n;
  }
  EXPECT_GE(n, 4);
}

TEST(FlowNodelet, Encodings) {
  expectGoodFrames("bgr8", 3);
  expectGoodFrames("rgb8", 3);
  cv::Mat img16;
  const double t = nextStamp();
  feeder->render(t).convertTo(img16, CV_16U, 256.0);
  expectBad(img16, "mono16", t, "mono16 encoding");
  expectGoodFrames("mono8", 3);
}

TEST(FlowNodelet, BlackSaturatedUniform) {
  for (int v : {0, 255, 128}) {
    for (int k = 0; k < 2; ++k) {
      const double t = nextStamp();
      expectBad(cv::Mat(480, 640, CV_8UC1, cv::Scalar(v)), "mono8", t, "flat image");
    }
    expectGoodFrames("mono8", 3);
  }
}

TEST(FlowNodelet, SizeChange) {
  for (int k = 0; k < 2; ++k) {
    const double t = nextStamp();
    cv::Mat small;
    cv::resize(feeder->render(t), small, cv::Size(320, 240));
    expectBad(small, "mono8", t, "size change");
  }
  expectGoodFrames("mono8", 3);
}

TEST(FlowNodelet, StampsThatDoNotIncrease) {
  expectGoodFrames("mono8", 2);
  const double t = t_now;  // the same stamp again
  expectBad(feeder->render(t), "mono8", t, "repeated stamp");
  bad_stamps.erase(ros::Time(t));  // the first image with this stamp was good and has its twist
  // an older stamp: flow/status keeps the image's stamp
  uav_indoor_nav::FlowStatus st;
  ASSERT_TRUE(feeder->feed(feeder->render(t - 0.5), "mono8", t - 0.5, &st));
  EXPECT_EQ(st.quality, 0.0f);  // (its stamp is that of an earlier good frame: not in bad_stamps)
  expectGoodFrames("mono8", 3);
}

TEST(FlowNodelet, ImuGap) {
  expectGoodFrames("mono8", 2);
  // No IMU (and odom) samples for 0.3 s from the next one not yet published.
  const double from = feeder->nextSensorStamp();
  feeder->setImuGap(from, from + 0.3);
  while (t_now < from + 0.3) {
    const double t = nextStamp();
    if (t > from + 0.02 && t < from + 0.25)
      expectBad(feeder->render(t), "mono8", t, "IMU gap");
    else {
      uav_indoor_nav::FlowStatus st;
      ASSERT_TRUE(feeder->feed(feeder->render(t), "mono8", t, &st));
      // near the gap edges either outcome is right (one of the two stamps may lack attitude)
    }
  }
  while (t_now < from + 0.4) {
    const double t = nextStamp();
    uav_indoor_nav::FlowStatus st;
    ASSERT_TRUE(feeder->feed(feeder->render(t), "mono8", t, &st));
  }
  expectGoodFrames("mono8", 3);
}

TEST(FlowNodelet, StampsOutOfOrderAreRefusedWithAReason) {
  expectGoodFrames("mono8", 2);
  uav_indoor_nav::FlowStatus st;
  const double t_old = t_now - 0.25;  // older than frames already processed
  ASSERT_TRUE(feeder->feed(feeder->render(t_old), "mono8", t_old, &st));
  EXPECT_EQ(st.quality, 0.0f);
  EXPECT_NE(st.message.find("out of order"), std::string::npos) << st.message;
  expectGoodFrames("mono8", 3);
}

// A camera_info with a malformed distortion (NaN, or a length no model has) is refused: the
// flow keeps the intrinsics it has and its frames stay good.
TEST(FlowNodelet, MalformedDistortionIsIgnored) {
  expectGoodFrames("mono8", 2);
  for (const std::vector<double>& D : {std::vector<double>{-0.3, NAN, 0, 0, 0},
                                       std::vector<double>{-0.3, 0.1, 0.01}}) {
    feeder->publishInfo(D);
    expectGoodFrames("mono8", 4);
  }
  feeder->publishInfo();
  expectGoodFrames("mono8", 2);
}

TEST(FlowNodelet, NoTwistForBadFramesAndNoNaN) {
  expectGoodFrames("mono8", 3);  // the twists of earlier frames have arrived before these
  // A twist stamped at the middle of an interval that touches a bad frame must not exist.
  std::set<double> stamps;
  for (const auto& kv : feeder->statuses_) stamps.insert(kv.first.toSec());
  int checked = 0;
  for (const auto& kv : feeder->twists_) {
    const auto& tw = kv.second.twist;
    for (double v : {tw.twist.linear.x, tw.twist.linear.y, tw.twist.linear.z, tw.twist.angular.x,
                     tw.twist.angular.y, tw.twist.angular.z})
      EXPECT_TRUE(std::isfinite(v));
    for (double c : tw.covariance) EXPECT_TRUE(std::isfinite(c));
    ++checked;
  }
  for (const ros::Time& b : bad_stamps) {
    for (const auto& kv : feeder->twists_) {
      const double mid = kv.first.toSec();
      EXPECT_FALSE(std::fabs(mid - (b.toSec() - 1.0 / 60.0)) < 1e-4 ||
                   std::fabs(mid - (b.toSec() + 1.0 / 60.0)) < 1e-4)
          << "twist at " << mid << " next to bad frame " << b.toSec();
    }
  }
  EXPECT_GT(checked, 20);
  std::printf("checked %d twists, %zu bad frames, %zu statuses\n", checked, bad_stamps.size(),
              feeder->statuses_.size());
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_flow_nodelet");
  ros::NodeHandle nh;
  Feeder f;
  feeder = &f;
  return RUN_ALL_TESTS();
}
