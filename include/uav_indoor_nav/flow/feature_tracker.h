// Sparse feature tracking between consecutive frames: goodFeaturesToTrack +
// calcOpticalFlowPyrLK with a forward-backward check (paper IV-A). ROS-free.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "uav_indoor_nav/flow/flow_config.h"

namespace uav_indoor_nav {
namespace flow {

/// Point pairs from the previous frame (prev) to the current one (curr), in pixels.
struct Correspondences {
  std::vector<cv::Point2f> prev, curr;
  bool has_previous{false};  ///< false on the first frame or after a reset
};

/// Keeps tracks across frames and tops them up in empty cells when their count drops.
/// Not thread-safe; one instance per image stream.
class FeatureTracker {
 public:
  explicit FeatureTracker(const FlowConfig& cfg = FlowConfig()) : cfg_(cfg) {}
  void setConfig(const FlowConfig& cfg);
  /// Tracks the previous frame's features into `gray` (CV_8UC1). A change of size resets.
  /// predict (optional): where each feature of points() is expected in this frame, the LK
  /// search's start (rotation from the gyro, translation carried on), so fast rotations stay
  /// inside the LK window. Ignored unless it has one point per feature.
  Correspondences track(const cv::Mat& gray, const std::vector<cv::Point2f>* predict = nullptr);
  void reset();
  std::size_t trackCount() const { return points_.size(); }
  /// Features of the previous frame (the ones the next track() follows) [px].
  const std::vector<cv::Point2f>& points() const { return points_; }
  /// Frames on which goodFeaturesToTrack ran since construction.
  std::size_t detections() const { return detections_; }

 private:
  void detect(const std::vector<cv::Mat>& pyramid, std::vector<cv::Point2f>* pts);
  FlowConfig cfg_;
  std::vector<cv::Mat> prev_pyramid_;
  std::vector<cv::Point2f> points_;  // features of the previous frame
  cv::Size size_;
  std::size_t detections_{0};
};

}  // namespace flow
}  // namespace uav_indoor_nav
