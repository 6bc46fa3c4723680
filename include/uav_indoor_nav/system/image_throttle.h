// The offboard camera stream: fewer, smaller images for a Wi-Fi link (ROS-free).
// RateGate passes at most max_rate_hz frames per second of image stamps; downscale() shrinks
// a frame by an integer factor, averaging each factor x factor block (cv::INTER_AREA).
#pragma once

#include <opencv2/core.hpp>

#include <string>

namespace uav_indoor_nav {
namespace system {

struct ImageThrottleConfig {
  double max_rate_hz = 5.0;  // frames per second of image stamps, > 0
  int downscale = 4;         // integer factor on width and height, 1..16
  /// Empty when valid, else one line naming the bad parameter.
  std::string check() const;
};

/// Passes frames on a fixed grid of stamps (period 1/max_rate_hz), so a 30 Hz camera gives
/// exactly every 6th frame at 5 Hz. A stamp earlier than the last one passed (a bag restarted)
/// starts the grid again from it.
class RateGate {
 public:
  explicit RateGate(double max_rate_hz);
  /// true: publish the frame stamped stamp_s. Throws std::invalid_argument on a non-finite stamp.
  bool pass(double stamp_s);
  /// Times pass() saw a stamp before the last one passed.
  unsigned restarts() const { return restarts_; }

 private:
  double period_s_;
  double next_s_ = 0.0, last_s_ = 0.0;
  bool started_ = false;
  unsigned restarts_ = 0;
};

/// The image divided by factor in each direction (rounded down, at least 1 x 1).
/// Throws std::invalid_argument for an empty image or a factor < 1.
cv::Mat downscale(const cv::Mat& image, int factor);

}  // namespace system
}  // namespace uav_indoor_nav
