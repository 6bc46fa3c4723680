#include "uav_indoor_nav/flow/feature_tracker.h"

#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

namespace uav_indoor_nav {
namespace flow {

void FeatureTracker::setConfig(const FlowConfig& cfg) {
  const bool pyr_change = cfg.lk_window_px != cfg_.lk_window_px || cfg.lk_levels != cfg_.lk_levels;
  cfg_ = cfg;
  if (pyr_change) reset();
}

void FeatureTracker::reset() {
  prev_pyramid_.clear();
  points_.clear();
  size_ = cv::Size();
}

void FeatureTracker::detect(const std::vector<cv::Mat>& pyramid, std::vector<cv::Point2f>* pts) {
  const int want = cfg_.max_features - static_cast<int>(pts->size());
  if (want <= 0) return;
  // Detect on a coarser pyramid level (4x fewer pixels at level 1): LK refines at full size.
  const int levels = static_cast<int>(pyramid.size()) / 2;  // images and derivatives
  const int level = std::max(0, std::min(cfg_.detect_level, levels - 1));
  const cv::Mat& img = pyramid[2 * level];
  const float scale = static_cast<float>(1 << level);
  cv::Mat mask;
  if (!pts->empty()) {  // detect only away from the features still tracked
    mask = cv::Mat(img.size(), CV_8UC1, cv::Scalar(255));
    const int r = std::max(1, static_cast<int>(cfg_.min_distance_px / scale));
    for (const auto& p : *pts) cv::circle(mask, p / scale, r, cv::Scalar(0), -1);
  }
  std::vector<cv::Point2f> fresh;
  cv::goodFeaturesToTrack(img, fresh, want, cfg_.quality_level,
                          std::max(1.0, cfg_.min_distance_px / scale), mask, cfg_.block_size,
                          false);
  ++detections_;
  const float b = static_cast<float>(cfg_.border_px);
  const cv::Size full = pyramid[0].size();
  for (const auto& f : fresh) {
    const cv::Point2f p = f * scale + cv::Point2f(0.5f * (scale - 1.0f), 0.5f * (scale - 1.0f));
    if (p.x < b || p.y < b || p.x > full.width - 1 - b || p.y > full.height - 1 - b) continue;
    pts->push_back(p);
  }
}

Correspondences FeatureTracker::track(const cv::Mat& gray, const std::vector<cv::Point2f>* predict) {
  CV_Assert(gray.type() == CV_8UC1);
  Correspondences out;
  const cv::Size win(cfg_.lk_window_px, cfg_.lk_window_px);
  std::vector<cv::Mat> pyramid;
  // tryReuseInputImage = false: the pyramid owns its pixels (the image buffer is borrowed).
  cv::buildOpticalFlowPyramid(gray, pyramid, win, cfg_.lk_levels, true, cv::BORDER_REFLECT_101,
                              cv::BORDER_CONSTANT, false);
  if (gray.size() != size_) {  // first frame or a change of size: start again
    points_.clear();
    prev_pyramid_.clear();
    size_ = gray.size();
  }
  std::vector<cv::Point2f> kept;
  if (!prev_pyramid_.empty() && !points_.empty()) {
    out.has_previous = true;
    std::vector<cv::Point2f> fwd, back;
    std::vector<unsigned char> st_f, st_b;
    std::vector<float> err;
    const cv::TermCriteria term(cv::TermCriteria::COUNT | cv::TermCriteria::EPS,
                                cfg_.lk_iterations, 0.01);
    int flags = 0;
    if (predict && predict->size() == points_.size()) {
      fwd = *predict;
      flags = cv::OPTFLOW_USE_INITIAL_FLOW;
    }
    cv::calcOpticalFlowPyrLK(prev_pyramid_, pyramid, points_, fwd, st_f, err, win, cfg_.lk_levels,
                             term, flags);
    back = points_;  // backward track starts at the original points (a good guess)
    cv::calcOpticalFlowPyrLK(pyramid, prev_pyramid_, fwd, back, st_b, err, win, cfg_.lk_levels,
                             term, cv::OPTFLOW_USE_INITIAL_FLOW);
    const float b = static_cast<float>(cfg_.border_px);
    const float wmax = static_cast<float>(gray.cols) - 1.0f - b;
    const float hmax = static_cast<float>(gray.rows) - 1.0f - b;
    const double fb2 = cfg_.fb_max_px * cfg_.fb_max_px;
    for (std::size_t i = 0; i < points_.size(); ++i) {
      if (!st_f[i] || !st_b[i]) continue;
      const cv::Point2f d = back[i] - points_[i];
      if (d.x * d.x + d.y * d.y > fb2) continue;
      const cv::Point2f& q = fwd[i];
      if (q.x < b || q.y < b || q.x > wmax || q.y > hmax) continue;
      out.prev.push_back(points_[i]);
      out.curr.push_back(q);
    }
    kept = out.curr;
  } else if (!prev_pyramid_.empty()) {
    out.has_previous = true;  // previous frame had no features: nothing to match
  }
  if (cfg_.redetect_every_frame) kept.clear();
  if (cfg_.redetect_every_frame ||
      static_cast<double>(kept.size()) < cfg_.topup_fraction * cfg_.max_features)
    detect(pyramid, &kept);
  points_ = std::move(kept);
  prev_pyramid_ = std::move(pyramid);
  return out;
}

}  // namespace flow
}  // namespace uav_indoor_nav
