#include "uav_indoor_nav/flow/flow_velocity.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <cstdio>

#include <opencv2/calib3d.hpp>

#include "uav_indoor_nav/common/frames.h"

namespace uav_indoor_nav {
namespace flow {

CameraMounting CameraMounting::lookingDown() {
  CameraMounting m;
  m.R_bc << 0, -1, 0,  //
      -1, 0, 0,        //
      0, 0, -1;
  return m;
}

FrameGeometry frameGeometry(const Eigen::Quaterniond& q_wb1, const Eigen::Quaterniond& q_wb2,
                            double height1_m, const CameraMounting& mount) {
  const Eigen::Matrix3d R_wc1 = q_wb1.toRotationMatrix() * mount.R_bc;
  const Eigen::Matrix3d R_wc2 = q_wb2.toRotationMatrix() * mount.R_bc;
  FrameGeometry g;
  g.R = R_wc2.transpose() * R_wc1;  // eq. 11: R = R_c/n(t2) R_n/c(t1)
  // eq. 10: N = the NED down axis in camera 1, N = R_n/c(t1)^T e3.
  const Eigen::Matrix3d R_ned_c1 = frames::enuToNed() * R_wc1;
  g.N = R_ned_c1.transpose() * Eigen::Vector3d::UnitZ();
  g.d = height1_m + (q_wb1 * mount.t_bc).z();  // camera height above the floor
  return g;
}

Eigen::Vector3d bodyVelocity(const Eigen::Vector3d& T, const Eigen::Matrix3d& R, double dt,
                             const Eigen::Quaterniond& q_wb1, const Eigen::Quaterniond& q_wb2,
                             const CameraMounting& mount, Eigen::Vector3d* omega_body) {
  const Eigen::Vector3d v_c1 = -R.transpose() * T / dt;  // camera velocity, camera-1 frame
  const Eigen::Vector3d v_cam_w = q_wb1.toRotationMatrix() * mount.R_bc * v_c1;
  const Eigen::AngleAxisd dq(q_wb2 * q_wb1.inverse());  // exp([w_world dt])
  const Eigen::Vector3d w_w = dq.axis() * (dq.angle() / dt);
  const Eigen::Quaterniond q_mid = q_wb1.slerp(0.5, q_wb2);
  const Eigen::Vector3d r_w = q_mid * mount.t_bc;
  const Eigen::Vector3d v_w = v_cam_w - w_w.cross(r_w);  // lever arm
  if (omega_body) *omega_body = q_mid.inverse() * w_w;
  return q_mid.inverse() * v_w;
}

void normalizePoints(const std::vector<cv::Point2f>& px, const CameraIntrinsics& K, Points2d* xn) {
  xn->resize(px.size());
  if (px.empty()) return;
  if (!K.distorted()) {
    for (std::size_t i = 0; i < px.size(); ++i)
      (*xn)[i] = {(px[i].x - K.cx) / K.fx, (px[i].y - K.cy) / K.fy};
    return;
  }
  const cv::Matx33d Km(K.fx, 0, K.cx, 0, K.fy, K.cy, 0, 0, 1);
  std::vector<cv::Point2f> out;
  // More iterations than the default 5: a wide-angle k1 of -0.3 needs them at the corners.
  cv::undistortPoints(px, out, Km, K.D, cv::noArray(), cv::noArray(),
                      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 30, 1e-6));
  for (std::size_t i = 0; i < out.size(); ++i) (*xn)[i] = {out[i].x, out[i].y};
}

void projectNormalized(const Points2d& xn, const CameraIntrinsics& K, std::vector<cv::Point2f>* px) {
  px->resize(xn.size());
  if (xn.empty()) return;
  if (!K.distorted()) {
    for (std::size_t i = 0; i < xn.size(); ++i)
      (*px)[i] = cv::Point2f(static_cast<float>(K.fx * xn[i].x() + K.cx),
                             static_cast<float>(K.fy * xn[i].y() + K.cy));
    return;
  }
  std::vector<cv::Point3f> rays(xn.size());
  for (std::size_t i = 0; i < xn.size(); ++i)
    rays[i] = cv::Point3f(static_cast<float>(xn[i].x()), static_cast<float>(xn[i].y()), 1.0f);
  const cv::Matx33d Km(K.fx, 0, K.cx, 0, K.fy, K.cy, 0, 0, 1);
  cv::projectPoints(rays, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), Km, K.D, *px);
}

void imageContrast(const cv::Mat& gray, double* mean, double* stddev) {
  double s = 0.0, ss = 0.0;
  std::size_t n = 0;
  for (int r = 0; r < gray.rows; r += 2) {
    const unsigned char* p = gray.ptr<unsigned char>(r);
    for (int c = 0; c < gray.cols; c += 2) {
      const double v = p[c];
      s += v;
      ss += v * v;
      ++n;
    }
  }
  if (n == 0) {
    *mean = 0.0;
    *stddev = 0.0;
    return;
  }
  *mean = s / n;
  *stddev = std::sqrt(std::max(0.0, ss / n - *mean * *mean));
}

FlowVelocity::FlowVelocity(const FlowConfig& cfg, const CameraIntrinsics& K,
                           const CameraMounting& mount)
    : cfg_(cfg), K_(K), mount_(mount), tracker_(cfg) {}

void FlowVelocity::setConfig(const FlowConfig& cfg) {
  cfg_ = cfg;
  tracker_.setConfig(cfg);
}

void FlowVelocity::reset() {
  tracker_.reset();
  have_prev_ = false;
  have_last_T_ = false;
}

FlowResult FlowVelocity::process(const cv::Mat& gray, const FrameInfo& info) {
  FlowResult res;
  char buf[160];
  CV_Assert(gray.type() == CV_8UC1);
  double mean = 0.0, sd = 0.0;
  imageContrast(gray, &mean, &sd);
  if (sd < cfg_.min_contrast) {  // black, saturated, uniform, or a blank floor
    std::snprintf(buf, sizeof(buf), "too little texture (grey mean %.0f, std %.1f < %.1f)", mean,
                  sd, cfg_.min_contrast);
    res.message = buf;
    reset();
    return res;
  }
  if (cfg_.reject_identical_frames) {
    if (!prev_gray_.empty() && prev_gray_.size == gray.size && prev_gray_.isContinuous() && gray.isContinuous() &&
        std::memcmp(prev_gray_.data, gray.data, gray.total()) == 0) {
      res.message = "frame identical to the previous one, byte for byte: camera frozen (a stalled driver?)";
      return res;  // tracks and the previous frame kept: the next new frame is measured against it
    }
    gray.copyTo(prev_gray_);  // into the same buffer from the second frame on
  }
  if (have_prev_ && !(info.stamp > prev_.stamp)) {
    std::snprintf(buf, sizeof(buf), "stamp %.6f not after the previous %.6f: tracks restarted",
                  info.stamp, prev_.stamp);
    res.message = buf;
    tracker_.reset();
    tracker_.track(gray);
    prev_ = info;
    return res;
  }
  if (gray.cols != K_.width || gray.rows != K_.height) {
    std::snprintf(buf, sizeof(buf), "image %dx%d does not match the intrinsics %dx%d", gray.cols,
                  gray.rows, K_.width, K_.height);
    res.message = buf;
    reset();
    return res;
  }
  // The rotation of this interval (eq. 11: the second attitude measured, or carried on from
  // the first by the gyro) and, if it is known, the LK prediction from it.
  const double dt = have_prev_ ? info.stamp - prev_.stamp : 0.0;
  Eigen::Quaterniond q_wb2 = info.q_wb;
  bool have_rotation = have_prev_ && prev_.has_attitude && info.has_attitude;
  if (cfg_.rotation_source == RotationSource::kGyro) {
    have_rotation = have_rotation && info.has_gyro_rotation;
    if (have_rotation) q_wb2 = prev_.q_wb * info.q_from_previous;
  }
  const bool have_height = have_prev_ && prev_.has_height && prev_.height_m > 0.0 &&
                           std::isfinite(prev_.height_m);
  FrameGeometry g{Eigen::Matrix3d::Identity(), Eigen::Vector3d::UnitZ(), 0.0};
  std::vector<cv::Point2f> predicted;  // LK start of each previous feature in this frame
  bool use_predict = false;
  if (have_rotation && have_height && dt > 0.0 && dt <= cfg_.max_dt_s) {
    g = frameGeometry(prev_.q_wb, q_wb2, prev_.height_m, mount_);
    Eigen::Vector3d T_pred = Eigen::Vector3d::Zero();
    if (have_last_T_ && last_dt_ > 0.0) T_pred = last_T_ * (dt / last_dt_);
    if (g.d > cfg_.min_height_m) {
      // in normalized coordinates, through the lens model both ways
      const Eigen::Matrix3d Hn = planeHomography(g.R, T_pred, g.N, g.d);
      if (Hn.allFinite() && tracker_.trackCount() > 0) {
        Points2d x1, x2;
        normalizePoints(tracker_.points(), K_, &x1);
        x2.resize(x1.size());
        for (std::size_t i = 0; i < x1.size(); ++i) {
          const Eigen::Vector3d y = Hn * Eigen::Vector3d(x1[i].x(), x1[i].y(), 1.0);
          x2[i] = std::abs(y.z()) > 1e-9 ? Eigen::Vector2d(y.x() / y.z(), y.y() / y.z()) : x1[i];
        }
        projectNormalized(x2, K_, &predicted);
        use_predict = true;
        for (const auto& p : predicted) use_predict = use_predict && std::isfinite(p.x) && std::isfinite(p.y);
      }
    }
  }
  const Correspondences corr = tracker_.track(gray, use_predict ? &predicted : nullptr);
  res.features = static_cast<int>(corr.curr.size());
  const bool had_prev = have_prev_ && corr.has_previous;
  const FrameInfo prev = prev_;
  prev_ = info;
  have_prev_ = true;
  have_last_T_ = false;  // set again below if this interval gives a velocity
  if (!had_prev) {
    res.message = "first frame of a track sequence";
    return res;
  }
  if (dt < cfg_.min_dt_s || dt > cfg_.max_dt_s) {
    std::snprintf(buf, sizeof(buf), "frame interval %.3f s outside [%.4f, %.3f]", dt,
                  cfg_.min_dt_s, cfg_.max_dt_s);
    res.message = buf;
    return res;
  }
  if (!prev.has_attitude || !info.has_attitude) {
    res.message = "no attitude at both image stamps";
    return res;
  }
  if (!have_rotation) {
    res.message = "no gyro rotation between the two image stamps";
    return res;
  }
  if (!have_height) {
    res.message = "no height";
    return res;
  }
  if (!(g.d > cfg_.min_height_m)) {
    std::snprintf(buf, sizeof(buf), "camera height %.2f m below %.2f m", g.d, cfg_.min_height_m);
    res.message = buf;
    return res;
  }
  if (res.features < cfg_.min_inliers) {
    std::snprintf(buf, sizeof(buf), "too few tracked features (%d < %d)", res.features,
                  cfg_.min_inliers);
    res.message = buf;
    return res;
  }
  Points2d x1, x2;  // undistorted, normalized (cv::undistortPoints when D is not zero)
  normalizePoints(corr.prev, K_, &x1);
  normalizePoints(corr.curr, K_, &x2);
  const double f = K_.fx;
  const MotionEstimate m = estimateMotion(x1, x2, g.R, g.N, g.d, f, cfg_, cfg_.method);
  res.inliers = m.inliers;
  res.residual_px = m.residual * f;
  if (!m.ok) {
    std::snprintf(buf, sizeof(buf), "%s (%d inliers of %d)", m.message, m.inliers, res.features);
    res.message = buf;
    return res;
  }
  if (res.residual_px > cfg_.max_residual_px) {
    std::snprintf(buf, sizeof(buf), "inlier residual %.2f px above %.2f px", res.residual_px,
                  cfg_.max_residual_px);
    res.message = buf;
    return res;
  }
  res.T = m.T;
  res.t1 = prev.stamp;
  res.t2 = info.stamp;
  res.R_used = m.R;
  res.N = g.N;
  res.d = g.d;
  res.height1_m = prev.height_m;
  res.velocity_body = bodyVelocity(m.T, m.R, dt, prev.q_wb, q_wb2, mount_,
                                   &res.angular_velocity_body);
  if (!res.velocity_body.allFinite() || !res.angular_velocity_body.allFinite()) {
    res.message = "velocity not finite";
    return res;
  }
  // Covariance: image term (residual over sqrt(inliers)) plus the rotation's share.
  const double n = static_cast<double>(m.inliers);
  const double sp = std::max(res.residual_px, cfg_.pixel_sigma_floor_px);
  const double s_img = g.d * sp / (f * dt) / std::sqrt(n) * 2.0;
  double s_rot = g.d * cfg_.rotationSigma() / dt;
  if (cfg_.method == TranslationMethod::kJoint)
    s_rot = std::min(s_rot, g.d * 3.0 * sp / (f * std::sqrt(n)) / dt);
  const double fl2 = cfg_.velocity_sigma_floor_mps * cfg_.velocity_sigma_floor_mps;
  const double var_h = s_img * s_img + s_rot * s_rot + fl2;
  res.velocity_cov = Eigen::Vector3d(var_h, var_h, 4.0 * s_img * s_img + fl2).asDiagonal();
  const double q_inl = std::min(1.0, n / (4.0 * cfg_.min_inliers));
  const double r0 = 0.5 * cfg_.max_residual_px;
  res.quality = std::max(0.01, q_inl / (1.0 + (res.residual_px / r0) * (res.residual_px / r0)));
  res.stamp = 0.5 * (prev.stamp + info.stamp);
  res.valid = true;
  have_last_T_ = true;
  last_T_ = m.T;
  last_dt_ = dt;
  return res;
}

}  // namespace flow
}  // namespace uav_indoor_nav
