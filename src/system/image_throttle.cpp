#include "uav_indoor_nav/system/image_throttle.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace uav_indoor_nav {
namespace system {

std::string ImageThrottleConfig::check() const {
  if (!(std::isfinite(max_rate_hz) && max_rate_hz > 0.0 && max_rate_hz <= 1000.0))
    return "max_rate_hz must be in (0, 1000] Hz, got " + std::to_string(max_rate_hz);
  if (downscale < 1 || downscale > 16) return "downscale must be an integer in [1, 16], got " + std::to_string(downscale);
  return "";
}

RateGate::RateGate(double max_rate_hz) : period_s_(1.0 / max_rate_hz) {
  if (!(std::isfinite(max_rate_hz) && max_rate_hz > 0.0))
    throw std::invalid_argument("RateGate: max_rate_hz must be finite and > 0");
}

bool RateGate::pass(double stamp_s) {
  if (!std::isfinite(stamp_s)) throw std::invalid_argument("RateGate: non-finite image stamp");
  // Half a microsecond of slack: stamps are integer nanoseconds, the grid is in doubles.
  constexpr double kSlack = 5e-7;
  if (started_ && stamp_s < last_s_) {
    ++restarts_;
    started_ = false;
  }
  if (started_ && stamp_s < next_s_ - kSlack) return false;
  // On the grid; after a gap longer than one period, the grid starts again at this frame.
  next_s_ = (started_ && stamp_s < next_s_ + period_s_) ? next_s_ + period_s_ : stamp_s + period_s_;
  last_s_ = stamp_s;
  started_ = true;
  return true;
}

cv::Mat downscale(const cv::Mat& image, int factor) {
  if (image.empty()) throw std::invalid_argument("downscale: empty image");
  if (factor < 1) throw std::invalid_argument("downscale: factor must be >= 1");
  if (factor == 1) return image.clone();
  const cv::Size size(std::max(1, image.cols / factor), std::max(1, image.rows / factor));
  cv::Mat out;
  cv::resize(image, out, size, 0.0, 0.0, cv::INTER_AREA);
  return out;
}

}  // namespace system
}  // namespace uav_indoor_nav
