// The whole flow pipeline on synthetic floor images (cv::warpPerspective through known
// camera poses): tracking, accuracy against the known velocity, and bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <opencv2/imgproc.hpp>

#include "uav_indoor_nav/flow/feature_tracker.h"
#include "uav_indoor_nav/flow/flow_velocity.h"
#include "uav_indoor_nav/flow/synthetic_floor.h"

using namespace uav_indoor_nav::flow;

namespace {

const CameraIntrinsics kK;

const synthetic::Floor& floorOf(const std::string& kind) {
  static std::map<std::string, synthetic::Floor> floors;
  auto it = floors.find(kind);
  if (it == floors.end()) {
    synthetic::Floor f;
    f.texture = synthetic::makeTexture(kind, 3072, 7);
    f.metres_per_texel = 0.002;
    it = floors.emplace(kind, f).first;
  }
  return it->second;
}

CameraMounting mounting() {
  CameraMounting m = CameraMounting::lookingDown();
  m.t_bc = Eigen::Vector3d(0.05, 0.0, -0.05);
  return m;
}

struct RunStats {
  int frames{0}, valid{0};
  double sum_sq{0.0};
  double rmse() const { return valid ? std::sqrt(sum_sq / valid) : NAN; }
  double validFraction() const { return frames > 1 ? double(valid) / (frames - 1) : 0.0; }
};

// Exact attitude and height: isolates the image part of the pipeline.
RunStats fly(const std::string& texture, TranslationMethod method, int frames) {
  FlowConfig cfg;
  cfg.method = method;
  cfg.rotation_source = RotationSource::kAttitude;  // exact attitude at both stamps
  const CameraMounting mount = mounting();
  FlowVelocity flow(cfg, kK, mount);
  cv::RNG rng(99);
  RunStats st;
  for (int k = 0; k < frames; ++k) {
    const double t = 2.0 + k / 30.0;
    const synthetic::Truth tr = synthetic::flight(t);
    Eigen::Matrix3d R_wc;
    Eigen::Vector3d p_wc;
    synthetic::cameraPose(tr, mount, &R_wc, &p_wc);
    const cv::Mat img = synthetic::render(floorOf(texture), kK, R_wc, p_wc, 2.0, rng);
    FrameInfo info;
    info.stamp = t;
    info.has_attitude = true;
    info.q_wb = tr.q_wb;
    info.has_height = true;
    info.height_m = tr.p_wb.z();
    const FlowResult r = flow.process(img, info);
    ++st.frames;
    if (!r.valid) continue;
    EXPECT_NEAR(r.stamp, t - 1.0 / 60.0, 1e-9);
    EXPECT_GT(r.quality, 0.0);
    EXPECT_TRUE(r.velocity_body.allFinite());
    const Eigen::Vector3d v = synthetic::flight(r.stamp).velocityBody();
    st.sum_sq += (r.velocity_body - v).head<2>().squaredNorm();
    ++st.valid;
  }
  return st;
}

FlowConfig attitudeConfig() {
  FlowConfig c;
  c.rotation_source = RotationSource::kAttitude;
  return c;
}

FrameInfo goodInfo(double t) {
  FrameInfo i;
  i.stamp = t;
  i.has_attitude = true;
  i.has_height = true;
  i.height_m = 1.5;
  return i;
}

}  // namespace

TEST(FeatureTracker, FollowsAKnownShift) {
  const cv::Mat tex = synthetic::makeTexture("speckle", 1024, 3);
  const cv::Mat a = tex(cv::Rect(100, 100, 640, 480)).clone();
  const cv::Mat b = tex(cv::Rect(97, 102, 640, 480)).clone();  // content moves by (+3, -2)
  FeatureTracker tr;
  EXPECT_FALSE(tr.track(a).has_previous);
  EXPECT_GT(tr.trackCount(), 80u);  // of the budget of 100
  const Correspondences c = tr.track(b);
  ASSERT_TRUE(c.has_previous);
  ASSERT_GT(c.curr.size(), 80u);
  for (std::size_t i = 0; i < c.curr.size(); ++i) {
    EXPECT_NEAR(c.curr[i].x - c.prev[i].x, 3.0, 0.1);
    EXPECT_NEAR(c.curr[i].y - c.prev[i].y, -2.0, 0.1);
  }
}

TEST(FlowPipeline, SyntheticFlightAccuracyAllMethods) {
  for (TranslationMethod m :
       {TranslationMethod::kPaper, TranslationMethod::kConstrained, TranslationMethod::kJoint}) {
    const RunStats st = fly("speckle", m, 90);
    std::printf("speckle, exact IMU, %s: RMSE %.4f m/s, valid %.3f\n", methodName(m), st.rmse(),
                st.validFraction());
    EXPECT_LE(st.rmse(), 0.05) << methodName(m);
    EXPECT_GE(st.validFraction(), 0.95) << methodName(m);
  }
}

// The default rotation source: the rotation since the previous frame from the gyro (here
// the exact one), which also predicts where the features go.
TEST(FlowPipeline, SyntheticFlightGyroRotation) {
  const CameraMounting mount = mounting();
  FlowVelocity flow(FlowConfig(), kK, mount);
  cv::RNG rng(99);
  int valid = 0, frames = 60;
  double ss = 0.0;
  Eigen::Quaterniond q_prev = Eigen::Quaterniond::Identity();
  for (int k = 0; k < frames; ++k) {
    const double t = 2.0 + k / 30.0;
    const synthetic::Truth tr = synthetic::flight(t);
    Eigen::Matrix3d R_wc;
    Eigen::Vector3d p_wc;
    synthetic::cameraPose(tr, mount, &R_wc, &p_wc);
    FrameInfo info = goodInfo(t);
    info.q_wb = tr.q_wb;
    info.height_m = tr.p_wb.z();
    info.has_gyro_rotation = k > 0;
    info.q_from_previous = k > 0 ? q_prev.inverse() * tr.q_wb : Eigen::Quaterniond::Identity();
    q_prev = tr.q_wb;
    const FlowResult r = flow.process(synthetic::render(floorOf("speckle"), kK, R_wc, p_wc, 2.0, rng), info);
    if (!r.valid) continue;
    ss += (r.velocity_body - synthetic::flight(r.stamp).velocityBody()).head<2>().squaredNorm();
    ++valid;
  }
  EXPECT_EQ(valid, frames - 1);
  EXPECT_LE(std::sqrt(ss / std::max(valid, 1)), 0.01);
  // Without the gyro rotation the default configuration gives no velocity.
  FrameInfo no_gyro = goodInfo(10.0);
  const cv::Mat img = synthetic::render(floorOf("speckle"), kK, mount.R_bc, Eigen::Vector3d(0, 0, 1.5), 2.0, rng);
  flow.process(img, no_gyro);
  no_gyro.stamp = 10.033;
  const FlowResult r = flow.process(
      synthetic::render(floorOf("speckle"), kK, mount.R_bc, Eigen::Vector3d(0.01, 0, 1.5), 2.0, rng), no_gyro);
  EXPECT_FALSE(r.valid);
  EXPECT_NE(r.message.find("gyro"), std::string::npos) << r.message;
}

TEST(FlowPipeline, BlackSaturatedUniformGiveNoVelocity) {
  FlowVelocity flow(attitudeConfig(), kK, mounting());
  const cv::Mat tex = synthetic::makeTexture("speckle", 1024, 3);
  const cv::Mat good = tex(cv::Rect(100, 100, 640, 480)).clone();
  double t = 0.0;
  for (int v : {0, 255, 128}) {
    EXPECT_FALSE(flow.process(good, goodInfo(t += 0.033)).valid);
    const cv::Mat flat(480, 640, CV_8UC1, cv::Scalar(v));
    for (int k = 0; k < 2; ++k) {
      const FlowResult r = flow.process(flat, goodInfo(t += 0.033));
      EXPECT_FALSE(r.valid);
      EXPECT_EQ(r.quality, 0.0);
      EXPECT_NE(r.message.find("texture"), std::string::npos) << r.message;
    }
  }
}

// A frozen camera (the driver resends its last buffer): the same bytes again give no velocity,
// with the reason; the next new frame is measured against the last one that moved.
TEST(FlowPipeline, IdenticalFrameIsAFrozenCamera) {
  FlowVelocity flow(attitudeConfig(), kK, mounting());
  const cv::Mat tex = synthetic::makeTexture("speckle", 1024, 3);
  const cv::Mat a = tex(cv::Rect(100, 100, 640, 480)).clone();
  const cv::Mat b = tex(cv::Rect(102, 100, 640, 480)).clone();
  const cv::Mat c = tex(cv::Rect(104, 100, 640, 480)).clone();
  EXPECT_FALSE(flow.process(a, goodInfo(1.0)).valid);
  EXPECT_TRUE(flow.process(b, goodInfo(1.033)).valid);
  for (double t : {1.066, 1.1}) {
    const FlowResult r = flow.process(b.clone(), goodInfo(t));
    EXPECT_FALSE(r.valid);
    EXPECT_EQ(r.quality, 0.0);
    EXPECT_NE(r.message.find("identical"), std::string::npos) << r.message;
  }
  EXPECT_TRUE(flow.process(c, goodInfo(1.133)).valid);
  // Off: the repeated frame is tracked (zero motion) like any other.
  FlowConfig cfg = attitudeConfig();
  cfg.reject_identical_frames = false;
  FlowVelocity off(cfg, kK, mounting());
  off.process(a, goodInfo(1.0));
  off.process(b, goodInfo(1.033));
  const FlowResult r = off.process(b.clone(), goodInfo(1.066));
  EXPECT_EQ(r.message.find("identical"), std::string::npos) << r.message;
}

TEST(FlowPipeline, SizeChangeStampsAttitudeAndHeight) {
  FlowVelocity flow(attitudeConfig(), kK, mounting());
  const cv::Mat tex = synthetic::makeTexture("speckle", 1024, 3);
  const cv::Mat a = tex(cv::Rect(100, 100, 640, 480)).clone();
  const cv::Mat b = tex(cv::Rect(102, 100, 640, 480)).clone();
  EXPECT_FALSE(flow.process(a, goodInfo(1.0)).valid);  // first frame
  EXPECT_TRUE(flow.process(b, goodInfo(1.033)).valid);
  // Size change: no velocity, and the intrinsics do not fit.
  const FlowResult small = flow.process(tex(cv::Rect(0, 0, 320, 240)).clone(), goodInfo(1.066));
  EXPECT_FALSE(small.valid);
  EXPECT_FALSE(flow.process(a, goodInfo(1.1)).valid);  // restarts
  EXPECT_TRUE(flow.process(b, goodInfo(1.133)).valid);
  // Stamps that do not increase.
  FlowResult r = flow.process(a, goodInfo(1.133));
  EXPECT_FALSE(r.valid);
  EXPECT_NE(r.message.find("stamp"), std::string::npos);
  EXPECT_FALSE(flow.process(b, goodInfo(1.0)).valid);
  EXPECT_TRUE(flow.process(a, goodInfo(1.033)).valid);  // and recovers
  // No attitude (an IMU gap) at one of the two stamps; no height.
  FrameInfo gap = goodInfo(1.066);
  gap.has_attitude = false;
  r = flow.process(b, gap);
  EXPECT_FALSE(r.valid);
  EXPECT_NE(r.message.find("attitude"), std::string::npos);
  EXPECT_FALSE(flow.process(a, goodInfo(1.1)).valid);
  FrameInfo noh = goodInfo(1.133);
  noh.has_height = false;
  EXPECT_TRUE(flow.process(b, noh).valid);  // the height of the first frame is used
  EXPECT_FALSE(flow.process(a, goodInfo(1.166)).valid);
  EXPECT_TRUE(flow.process(b, goodInfo(1.2)).valid);
}

TEST(FlowPipeline, CovarianceGrowsWithFewerInliers) {
  const cv::Mat tex = synthetic::makeTexture("speckle", 1024, 3);
  const cv::Mat a = tex(cv::Rect(100, 100, 640, 480)).clone();
  const cv::Mat b = tex(cv::Rect(102, 101, 640, 480)).clone();
  double var[2];
  int inl[2];
  for (int k = 0; k < 2; ++k) {
    FlowConfig cfg = attitudeConfig();
    cfg.max_features = k == 0 ? 200 : 40;
    FlowVelocity flow(cfg, kK, mounting());
    flow.process(a, goodInfo(1.0));
    const FlowResult r = flow.process(b, goodInfo(1.033));
    ASSERT_TRUE(r.valid) << r.message;
    var[k] = r.velocity_cov(0, 0);
    inl[k] = r.inliers;
  }
  EXPECT_GT(inl[0], inl[1]);
  EXPECT_GT(var[1], var[0]);
}
