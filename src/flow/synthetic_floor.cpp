#include "uav_indoor_nav/flow/synthetic_floor.h"

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "uav_indoor_nav/common/frames.h"

namespace uav_indoor_nav {
namespace flow {
namespace synthetic {

namespace {
cv::Mat noiseLayer(int coarse, int size, cv::RNG& rng) {
  cv::Mat n(coarse, coarse, CV_32F);
  rng.fill(n, cv::RNG::NORMAL, 0.0, 1.0);
  cv::Mat up;
  cv::resize(n, up, cv::Size(size, size), 0, 0, cv::INTER_CUBIC);
  return up;
}
}  // namespace

const cv::Mat& undistortedGrid(const CameraIntrinsics& K) {
  static thread_local CameraIntrinsics cached;
  static thread_local cv::Mat grid;
  const bool same = !grid.empty() && cached.fx == K.fx && cached.fy == K.fy && cached.cx == K.cx &&
                    cached.cy == K.cy && cached.width == K.width && cached.height == K.height &&
                    cached.D == K.D;
  if (same) return grid;
  std::vector<cv::Point2f> px;
  px.reserve(static_cast<std::size_t>(K.width) * K.height);
  for (int r = 0; r < K.height; ++r)
    for (int c = 0; c < K.width; ++c) px.emplace_back(static_cast<float>(c), static_cast<float>(r));
  Points2d xn;
  normalizePoints(px, K, &xn);
  grid.create(K.height, K.width, CV_32FC2);
  for (int r = 0; r < K.height; ++r)
    for (int c = 0; c < K.width; ++c) {
      const Eigen::Vector2d& x = xn[static_cast<std::size_t>(r) * K.width + c];
      grid.at<cv::Vec2f>(r, c) = cv::Vec2f(static_cast<float>(x.x()), static_cast<float>(x.y()));
    }
  cached = K;
  return grid;
}

cv::Mat makeTexture(const std::string& kind, int size, unsigned seed) {
  cv::RNG rng(seed);
  cv::Mat out;
  if (kind == "speckle" || kind == "low_contrast") {
    cv::Mat acc = noiseLayer(size / 8, size, rng) + 0.7 * noiseLayer(size / 32, size, rng) +
                  0.5 * noiseLayer(size / 128, size, rng);
    cv::Scalar mean, sd;
    cv::meanStdDev(acc, mean, sd);
    const double contrast = kind == "speckle" ? 45.0 : 6.0;  // grey-level std
    acc.convertTo(out, CV_8U, contrast / sd[0], 128.0 - contrast * mean[0] / sd[0]);
  } else if (kind == "gravel") {
    out = cv::Mat(size, size, CV_8UC1, cv::Scalar(110));
    const int stones = size * size / 150;
    for (int i = 0; i < stones; ++i) {
      const cv::Point c(rng.uniform(0, size), rng.uniform(0, size));
      const cv::Size ax(rng.uniform(2, 9), rng.uniform(2, 9));
      cv::ellipse(out, c, ax, rng.uniform(0.0, 180.0), 0, 360, cv::Scalar(rng.uniform(50, 210)),
                  -1, cv::LINE_AA);
    }
    cv::GaussianBlur(out, out, cv::Size(0, 0), 1.0);
  } else {
    throw std::invalid_argument("unknown texture kind '" + kind + "'");
  }
  return out;
}

cv::Mat render(const Floor& floor, const CameraIntrinsics& K, const Eigen::Matrix3d& R_wc,
               const Eigen::Vector3d& p_wc, double noise_sigma, cv::RNG& rng) {
  const double s = floor.metres_per_texel;
  const double x0 = -0.5 * s * floor.texture.cols, y0 = 0.5 * s * floor.texture.rows;
  // texel (i, j) -> world (x0 + s i, y0 - s j, 0); X_c = R_wc^T (X_w - p); pixel ~ K X_c.
  Eigen::Matrix3d M;
  M << s, 0, x0 - p_wc.x(), 0, -s, y0 - p_wc.y(), 0, 0, -p_wc.z();
  Eigen::Matrix3d Km;
  Km << K.fx, 0, K.cx, 0, K.fy, K.cy, 0, 0, 1;
  const Eigen::Matrix3d G = Km * R_wc.transpose() * M;
  cv::Mat g(3, 3, CV_64F);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) g.at<double>(r, c) = G(r, c);
  cv::Mat img;
  if (!K.distorted()) {
    cv::warpPerspective(floor.texture, img, g, cv::Size(K.width, K.height), cv::INTER_LINEAR,
                        cv::BORDER_REFLECT);
  } else {
    // Each (distorted) pixel's undistorted ray, through the inverse homography to the texture.
    const cv::Mat& xn = undistortedGrid(K);
    const Eigen::Matrix3d Gi = G.inverse();
    cv::Mat mx(K.height, K.width, CV_32F), my(K.height, K.width, CV_32F);
    for (int r = 0; r < K.height; ++r)
      for (int c = 0; c < K.width; ++c) {
        const cv::Vec2f n = xn.at<cv::Vec2f>(r, c);
        const Eigen::Vector3d u(K.fx * n[0] + K.cx, K.fy * n[1] + K.cy, 1.0);
        const Eigen::Vector3d x = Gi * u;
        mx.at<float>(r, c) = static_cast<float>(x.x() / x.z());
        my.at<float>(r, c) = static_cast<float>(x.y() / x.z());
      }
    cv::remap(floor.texture, img, mx, my, cv::INTER_LINEAR, cv::BORDER_REFLECT);
  }
  if (noise_sigma > 0.0) {
    cv::Mat n(img.size(), CV_16S);
    rng.fill(n, cv::RNG::NORMAL, 0.0, noise_sigma);
    cv::Mat f;
    img.convertTo(f, CV_16S);
    f += n;
    f.convertTo(img, CV_8U);  // saturates
  }
  return img;
}

Truth flight(double t, double height, double max_tilt, double speed_scale) {
  Truth tr;
  const double a = 1.2, wa = 0.6 * speed_scale, b = 0.9, wb = 0.8 * speed_scale;
  tr.p_wb = {a * std::sin(wa * t), b * std::sin(wb * t + 0.5), height + 0.1 * std::sin(0.5 * t)};
  tr.v_world = {a * wa * std::cos(wa * t), b * wb * std::cos(wb * t + 0.5), 0.05 * std::cos(0.5 * t)};
  tr.roll = max_tilt * std::sin(1.3 * t);
  tr.pitch = max_tilt * std::sin(1.1 * t + 1.0);
  tr.yaw = 0.3 + 0.4 * std::sin(0.35 * t);
  tr.q_wb = Eigen::Quaterniond(frames::eulerToMatrix({tr.roll, tr.pitch, tr.yaw}));
  return tr;
}

void cameraPose(const Truth& tr, const CameraMounting& m, Eigen::Matrix3d* R_wc,
                Eigen::Vector3d* p_wc) {
  *R_wc = tr.q_wb.toRotationMatrix() * m.R_bc;
  *p_wc = tr.p_wb + tr.q_wb * m.t_bc;
}

}  // namespace synthetic
}  // namespace flow
}  // namespace uav_indoor_nav
