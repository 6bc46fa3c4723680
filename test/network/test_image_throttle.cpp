#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include <cmath>
#include <limits>
#include <stdexcept>

#include "uav_indoor_nav/system/image_throttle.h"

using uav_indoor_nav::system::downscale;
using uav_indoor_nav::system::ImageThrottleConfig;
using uav_indoor_nav::system::RateGate;

namespace {
// Stamps as the camera gives them: integer nanoseconds.
double frameStamp(int k, double hz) { return std::round(k * 1e9 / hz) * 1e-9; }
}  // namespace

TEST(RateGate, ThirtyHertzToFiveIsEverySixthFrame) {
  RateGate gate(5.0);
  int passed = 0;
  for (int k = 0; k < 300; ++k) {
    const bool p = gate.pass(frameStamp(k, 30.0));
    EXPECT_EQ(p, k % 6 == 0) << "frame " << k;
    passed += p;
  }
  EXPECT_EQ(passed, 50);
}

// No burst: any 6 passed frames of an irregular camera span at least 4 periods (one period may
// be shortened by a late frame on the grid), and the long-run rate is the limit.
TEST(RateGate, IrregularCameraNoBurstAndLongRunRate) {
  RateGate gate(5.0);
  std::vector<double> out;
  for (int k = 0; k < 1000; ++k)  // an irregular 37 Hz camera
    if (gate.pass(frameStamp(k, 37.0) + 0.004 * std::sin(k))) out.push_back(frameStamp(k, 37.0));
  for (size_t i = 5; i < out.size(); ++i) EXPECT_GE(out[i] - out[i - 5], 0.8 - 1e-6);
  EXPECT_NEAR(out.size() / (frameStamp(999, 37.0)), 5.0, 0.2);
}

TEST(RateGate, SlowCameraPassesEveryFrameAndRestartsOnEarlierStamp) {
  RateGate gate(5.0);
  for (int k = 0; k < 10; ++k) EXPECT_TRUE(gate.pass(k * 0.5));  // 2 Hz < 5 Hz
  EXPECT_EQ(gate.restarts(), 0u);
  EXPECT_TRUE(gate.pass(0.1));  // a bag played again from its start
  EXPECT_EQ(gate.restarts(), 1u);
  EXPECT_FALSE(gate.pass(0.2));
  EXPECT_TRUE(gate.pass(0.3));
}

TEST(RateGate, BadInput) {
  EXPECT_THROW(RateGate(0.0), std::invalid_argument);
  EXPECT_THROW(RateGate(std::numeric_limits<double>::quiet_NaN()), std::invalid_argument);
  RateGate gate(5.0);
  EXPECT_THROW(gate.pass(std::numeric_limits<double>::quiet_NaN()), std::invalid_argument);
  EXPECT_THROW(gate.pass(std::numeric_limits<double>::infinity()), std::invalid_argument);
  EXPECT_TRUE(gate.pass(1.0));  // still usable
}

TEST(ImageThrottleConfig, NamesTheBadParameter) {
  ImageThrottleConfig c;
  EXPECT_EQ(c.check(), "");
  c.max_rate_hz = -1.0;
  EXPECT_NE(c.check().find("max_rate_hz"), std::string::npos);
  c = ImageThrottleConfig();
  c.max_rate_hz = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(c.check().find("max_rate_hz"), std::string::npos);
  c = ImageThrottleConfig();
  c.downscale = 0;
  EXPECT_NE(c.check().find("downscale"), std::string::npos);
  c.downscale = 17;
  EXPECT_NE(c.check().find("downscale"), std::string::npos);
}

TEST(Downscale, AveragesBlocks) {
  cv::Mat img(480, 640, CV_8UC1);
  for (int r = 0; r < img.rows; ++r)
    for (int c = 0; c < img.cols; ++c) img.at<uint8_t>(r, c) = static_cast<uint8_t>(((r / 4) % 2) ? 200 : 40);
  const cv::Mat out = downscale(img, 4);
  EXPECT_EQ(out.cols, 160);
  EXPECT_EQ(out.rows, 120);
  EXPECT_EQ(out.type(), CV_8UC1);
  for (int r = 0; r < out.rows; ++r) EXPECT_EQ(out.at<uint8_t>(r, 7), (r % 2) ? 200 : 40) << "row " << r;
  cv::Mat half(480, 640, CV_8UC1);
  for (int c = 0; c < half.cols; ++c) half.col(c).setTo(c % 2 ? 100 : 50);
  EXPECT_EQ(downscale(half, 2).at<uint8_t>(10, 10), 75);
}

TEST(Downscale, ColourOddSizesAndBadInput) {
  const cv::Mat rgb(101, 7, CV_8UC3, cv::Scalar(10, 20, 30));
  const cv::Mat out = downscale(rgb, 4);
  EXPECT_EQ(out.size(), cv::Size(1, 25));
  EXPECT_EQ(out.at<cv::Vec3b>(3, 0), cv::Vec3b(10, 20, 30));
  EXPECT_EQ(downscale(cv::Mat(3, 3, CV_16UC1, cv::Scalar(1000)), 8).size(), cv::Size(1, 1));
  const cv::Mat same = downscale(rgb, 1);
  EXPECT_EQ(same.size(), rgb.size());
  EXPECT_NE(same.data, rgb.data);  // a copy: the camera's buffer is never handed on
  EXPECT_THROW(downscale(cv::Mat(), 2), std::invalid_argument);
  EXPECT_THROW(downscale(rgb, 0), std::invalid_argument);
}
