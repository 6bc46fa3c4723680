// Timing and lens model of the flow (issues 18 and 10), ROS-free: the FrameQueue's bounded
// wait for the IMU, the lens distortion round trip and the velocity from distorted synthetic
// images, and a camera-IMU clock offset.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <opencv2/calib3d.hpp>

#include "uav_indoor_nav/common/frames.h"
#include "uav_indoor_nav/flow/flow_velocity.h"
#include "uav_indoor_nav/flow/frame_queue.h"
#include "uav_indoor_nav/flow/stamped_buffer.h"
#include "uav_indoor_nav/flow/synthetic_floor.h"
#include "uav_indoor_nav/flow/time_offset.h"

using namespace uav_indoor_nav::flow;

namespace {

using Queue = FrameQueue<int>;
Queue::Frame frame(double stamp, double clock, double wall, int id) {
  Queue::Frame f;
  f.stamp = stamp;
  f.arrival_clock = clock;
  f.arrival_wall = wall;
  f.data = id;
  return f;
}

// A wide-angle lens: k1 -0.3 with the k2 that keeps the model monotonic to the corners.
CameraIntrinsics wideAngle() {
  CameraIntrinsics K;
  K.D = {-0.3, 0.08, 0.0005, -0.0004, 0.0};
  return K;
}

const synthetic::Floor& speckle() {
  static synthetic::Floor f;
  if (f.texture.empty()) {
    f.texture = synthetic::makeTexture("speckle", 3072, 7);
    f.metres_per_texel = 0.002;
  }
  return f;
}

struct FlightRun {
  int valid{0};
  double ss{0.0};
  double rmse() const { return valid ? std::sqrt(ss / valid) : 1e9; }
};

// Synthetic flight seen through `K_render`, processed with `K_flow`; gyro rotation from the
// IMU buffer whose samples are stamped `imu_clock_offset` late, read at stamp + time_offset.
FlightRun fly(const CameraIntrinsics& K_render, const CameraIntrinsics& K_flow, int frames,
        double imu_clock_offset = 0.0, double time_offset = 0.0, double max_tilt = 0.17,
        double speed = 1.0, TimeOffsetEstimator* estimator = nullptr,
        std::function<synthetic::Truth(double)> truth_of = nullptr) {
  CameraMounting mount = CameraMounting::lookingDown();
  mount.t_bc = Eigen::Vector3d(0.05, 0.0, -0.05);
  FlowVelocity flow(FlowConfig(), K_flow, mount);
  const double t0 = 2.0;
  AttitudeBuffer imu(0.05, 0.02, frames / 30.0 + 2.0);  // keeps the whole flight
  const double dt_imu = 0.005;
  auto truth = [&](double t) { return truth_of ? truth_of(t) : synthetic::flight(t, 1.5, max_tilt, speed); };
  // IMU samples at true time s, stamped s + imu_clock_offset (the camera's clock is true time)
  for (double s = t0 - 0.5; s < t0 + frames / 30.0 + 0.5; s += dt_imu) {
    const double h = 1e-4;
    const Eigen::Quaterniond q = truth(s).q_wb, q2 = truth(s + h).q_wb;
    const Eigen::AngleAxisd d(q.inverse() * q2);
    imu.add(s + imu_clock_offset, q, d.axis() * d.angle() / h);
  }
  cv::RNG rng(99);
  FlightRun run;
  double t_prev = 0.0;
  for (int k = 0; k < frames; ++k) {
    const double t = t0 + k / 30.0;
    const synthetic::Truth tr = truth(t);
    Eigen::Matrix3d R_wc;
    Eigen::Vector3d p_wc;
    synthetic::cameraPose(tr, mount, &R_wc, &p_wc);
    const cv::Mat img = synthetic::render(speckle(), K_render, R_wc, p_wc, 2.0, rng);
    FrameInfo info;
    info.stamp = t + time_offset;  // on the IMU's clock
    info.has_attitude = imu.lookup(info.stamp, &info.q_wb) == LookupStatus::kOk;
    info.has_height = true;
    info.height_m = tr.p_wb.z();
    if (k > 0)
      info.has_gyro_rotation =
          imu.integrateRates(t_prev, info.stamp, &info.q_from_previous) == LookupStatus::kOk;
    t_prev = info.stamp;
    const FlowResult r = flow.process(img, info);
    if (!r.valid) continue;
    if (estimator) {
      estimator->setMounting(mount);
      estimator->add(intervalOf(r));
      estimator->update(imu.newestStamp(), attitudeAtFrom(imu, true));
    }
    const Eigen::Vector3d v = truth(r.stamp - time_offset).velocityBody();
    run.ss += (r.velocity_body - v).head<2>().squaredNorm();
    ++run.valid;
  }
  return run;
}

}  // namespace

TEST(FrameQueue, WaitsForTheImuAndReleasesInStampOrder) {
  FrameQueueConfig c;  // 100 ms wait, 500 ms wall, 20 ms extrapolation
  Queue q(c);
  Queue::Frame out;
  Release why;
  // arrives 10 ms after its stamp, the IMU 40 ms behind: waits
  ASSERT_EQ(q.push(frame(1.000, 1.010, 0.0, 1)), Queue::Push::kQueued);
  EXPECT_FALSE(q.pop(0.960, 1.010, 0.01, &out, &why));
  // a later frame arrives first... and an earlier one after it: stamp order is kept
  ASSERT_EQ(q.push(frame(1.066, 1.076, 0.02, 3)), Queue::Push::kQueued);
  ASSERT_EQ(q.push(frame(1.033, 1.080, 0.03, 2)), Queue::Push::kQueued);
  EXPECT_FALSE(q.pop(0.990, 1.080, 0.04, &out, &why));
  ASSERT_TRUE(q.pop(1.040, 1.085, 0.05, &out, &why));  // covered
  EXPECT_EQ(out.data, 1);
  EXPECT_EQ(why, Release::kCovered);
  ASSERT_TRUE(q.pop(1.040, 1.085, 0.05, &out, &why));
  EXPECT_EQ(out.data, 2);
  EXPECT_FALSE(q.pop(1.040, 1.085, 0.05, &out, &why));  // 1.066 not covered yet
  // older than one released, or a duplicate: refused
  EXPECT_EQ(q.push(frame(1.020, 1.09, 0.06, 9)), Queue::Push::kNotAfterReleased);
  EXPECT_EQ(q.push(frame(1.033, 1.09, 0.06, 9)), Queue::Push::kNotAfterReleased);
  EXPECT_EQ(q.push(frame(1.066, 1.09, 0.06, 9)), Queue::Push::kDuplicate);
  // timeout: an image stamped more than 100 ms later has arrived
  ASSERT_EQ(q.push(frame(1.100, 1.110, 0.07, 4)), Queue::Push::kQueued);
  ASSERT_EQ(q.push(frame(1.166, 1.176, 0.08, 5)), Queue::Push::kQueued);
  EXPECT_FALSE(q.pop(1.040, 1.176, 0.09, &out, &why));
  ASSERT_EQ(q.push(frame(1.170, 1.180, 0.09, 6)), Queue::Push::kQueued);  // 104 ms after 1.066
  // ...but had the images overtaken the IMU in transport (the clock only 50 ms on), it waits
  EXPECT_FALSE(q.pop(1.040, 1.126, 0.10, &out, &why));
  ASSERT_TRUE(q.pop(1.040, 1.180, 0.10, &out, &why));
  EXPECT_EQ(out.data, 3);
  EXPECT_EQ(why, Release::kTimedOut);
  EXPECT_FALSE(q.pop(1.040, 1.180, 0.10, &out, &why));  // 1.100: 70 ms, still waits
  // wall-time safety net when nothing newer arrives
  ASSERT_TRUE(q.pop(1.040, 1.180, 0.07 + 0.51, &out, &why));
  EXPECT_EQ(out.data, 4);
  EXPECT_EQ(why, Release::kTimedOut);
}

TEST(FrameQueue, AtItsStampAndFull) {
  FrameQueueConfig c;
  c.max_frames = 3;
  Queue q(c);
  Queue::Frame out;
  Release why;
  // delivered at its stamp (lock-stepped simulator): the IMU after it cannot exist yet; the
  // newest sample 7 ms before is within the 20 ms extrapolation limit: goes at once
  ASSERT_EQ(q.push(frame(2.033, 2.033, 0.0, 1)), Queue::Push::kQueued);
  ASSERT_TRUE(q.pop(2.026, 2.033, 0.0, &out, &why));
  EXPECT_EQ(why, Release::kAtStamp);
  // at its stamp but the IMU 30 ms behind: waits
  ASSERT_EQ(q.push(frame(2.066, 2.066, 0.0, 2)), Queue::Push::kQueued);
  EXPECT_FALSE(q.pop(2.036, 2.066, 0.0, &out, &why));
  // and once the clock has passed its stamp it waits for the IMU to cover it, even when the
  // newest sample comes within the extrapolation limit
  EXPECT_FALSE(q.pop(2.050, 2.080, 0.0, &out, &why));
  // full: the oldest goes as timed out
  q.push(frame(2.100, 2.1, 0.0, 3));
  q.push(frame(2.133, 2.14, 0.0, 4));
  EXPECT_FALSE(q.pop(2.050, 2.14, 0.0, &out, &why));
  q.push(frame(2.150, 2.16, 0.0, 5));
  ASSERT_TRUE(q.pop(2.050, 2.16, 0.0, &out, &why));
  EXPECT_EQ(out.data, 2);
  EXPECT_EQ(why, Release::kTimedOut);
}

TEST(LensDistortion, RoundTrip) {
  const CameraIntrinsics K = wideAngle();
  std::vector<cv::Point2f> px;
  for (int r = 0; r < K.height; r += 16)
    for (int c = 0; c < K.width; c += 16) px.emplace_back(c + 0.25f, r + 0.75f);
  px.emplace_back(0.f, 0.f);
  px.emplace_back(639.f, 479.f);
  Points2d xn;
  normalizePoints(px, K, &xn);
  std::vector<cv::Point2f> back;
  projectNormalized(xn, K, &back);
  double worst = 0.0;
  for (std::size_t i = 0; i < px.size(); ++i) worst = std::max(worst, double(cv::norm(back[i] - px[i])));
  EXPECT_LT(worst, 1e-3) << "px";
  // the corner ray lies well outside the pinhole one (barrel distortion)
  const double r_pinhole = std::hypot((0 - K.cx) / K.fx, (0 - K.cy) / K.fy);
  const double r_undist = xn[xn.size() - 2].norm();
  EXPECT_GT(r_undist, 1.15 * r_pinhole);
  // no distortion: the plain pinhole formula
  CameraIntrinsics P;
  Points2d xp;
  normalizePoints({cv::Point2f(100.f, 50.f)}, P, &xp);
  EXPECT_NEAR(xp[0].x(), (100.0 - P.cx) / P.fx, 1e-12);
  EXPECT_NEAR(xp[0].y(), (50.0 - P.cy) / P.fy, 1e-12);
}

// The flow's velocity from distorted images equals the undistorted case within tolerance;
// treating them as rectified (the old behaviour) does not.
TEST(LensDistortion, VelocityFromDistortedImagesMatchesUndistorted) {
  const CameraIntrinsics pinhole, wide = wideAngle();
  CameraIntrinsics wide_ignored = wide;
  wide_ignored.D.clear();
  const int frames = 45;
  const FlightRun ref = fly(pinhole, pinhole, frames);
  const FlightRun dist = fly(wide, wide, frames);
  const FlightRun ignored = fly(wide, wide_ignored, frames);
  std::printf("velocity RMSE: pinhole %.4f m/s (%d), distorted+undistortPoints %.4f m/s (%d), "
              "distorted taken as rectified %.4f m/s (%d)\n",
              ref.rmse(), ref.valid, dist.rmse(), dist.valid, ignored.rmse(), ignored.valid);
  EXPECT_GE(ref.valid, frames - 2);
  EXPECT_GE(dist.valid, frames - 2);
  EXPECT_LT(ref.rmse(), 0.01);
  EXPECT_LT(dist.rmse(), std::max(1.5 * ref.rmse(), ref.rmse() + 0.003));
  EXPECT_GT(ignored.rmse(), 3.0 * dist.rmse());
}

// IMU stamps 10 ms late against the camera's clock: time_offset_s = 0.01 restores the
// velocity of the synchronised case; without it the error grows (fast tilt swings).
TEST(TimeOffset, CorrectsAHiddenCameraImuClockOffset) {
  const CameraIntrinsics K;
  const int frames = 45;
  const double tilt = 0.35, speed = 2.0;  // 20 deg swings, faster path
  const FlightRun synced = fly(K, K, frames, 0.0, 0.0, tilt, speed);
  const FlightRun offset = fly(K, K, frames, 0.010, 0.0, tilt, speed);
  const FlightRun corrected = fly(K, K, frames, 0.010, 0.010, tilt, speed);
  std::printf("velocity RMSE: synchronised %.4f, 10 ms offset %.4f, corrected %.4f m/s\n",
              synced.rmse(), offset.rmse(), corrected.rmse());
  EXPECT_NEAR(corrected.rmse(), synced.rmse(), 0.1 * synced.rmse() + 1e-4);
  EXPECT_GT(offset.rmse(), 1.3 * corrected.rmse());
}

// The offset found online (time_offset.h): IMU stamps 10 ms late, then 10 ms early, then in
// step: the correction is the hidden offset within 2 ms; hovering without tilt swings it is not
// reported (too little rotation).
// A hover with tilt swings of `tilt` [rad] at 1.5 and 2.1 Hz (an identification sweep's upper
// decade), the velocity what they give (a = g tilt), as a quadrotor moves.
synthetic::Truth swinging(double t, double tilt) {
  const double g = 9.81, w1 = 2.0 * M_PI * 1.5, w2 = 2.0 * M_PI * 2.1;
  synthetic::Truth tr;
  tr.roll = tilt * std::sin(w1 * t);
  tr.pitch = tilt * std::sin(w2 * t + 1.0);
  tr.yaw = 0.3;
  tr.q_wb = Eigen::Quaterniond(uav_indoor_nav::frames::eulerToMatrix({tr.roll, tr.pitch, tr.yaw}));
  // pitch (nose down) accelerates forward, roll (right down) to the right: body x, -y
  const Eigen::Vector3d v_body(-g * tilt / w2 * std::cos(w2 * t + 1.0), g * tilt / w1 * std::cos(w1 * t), 0.0);
  const Eigen::Vector3d p_body(-g * tilt / (w2 * w2) * std::sin(w2 * t + 1.0), g * tilt / (w1 * w1) * std::sin(w1 * t), 0.0);
  const Eigen::Matrix3d Ryaw = Eigen::AngleAxisd(tr.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  tr.v_world = Ryaw * v_body;
  tr.p_wb = Ryaw * p_body + Eigen::Vector3d(0.0, 0.0, 1.5);
  return tr;
}

TEST(TimeOffset, EstimatedOnlineFromTheRoughnessOfTheVelocity) {
  const CameraIntrinsics K;
  const int frames = 240;  // 8 s at 30 Hz
  TimeOffsetConfig cfg;
  cfg.min_intervals = 200;  // the flight default (300) wants 10 s
  auto swings = [](double t) { return swinging(t, 0.08); };  // +-4.6 deg
  for (double hidden : {0.010, -0.010, 0.0}) {
    TimeOffsetEstimator est(cfg);
    fly(K, K, frames, hidden, 0.0, 0.0, 0.0, &est, swings);
    const TimeOffsetEstimate e = est.estimate();
    std::printf("[ figures  ] hidden %+.0f ms: %s\n", 1e3 * hidden, e.message.c_str());
    EXPECT_TRUE(e.ready) << e.message;
    EXPECT_NEAR(e.correction_s, hidden, 0.002);
    // Its sigma: positive, below the 2 ms the estimate is held to, and the error within 3 of it.
    EXPECT_GT(e.sigma_s, 0.0);
    EXPECT_LT(e.sigma_s, 0.002);
    EXPECT_LT(std::abs(e.correction_s - hidden), 3.0 * e.sigma_s + 2e-4);
  }
  {  // Fewer intervals: a larger sigma.
    TimeOffsetConfig few = cfg;
    few.min_intervals = 60;
    TimeOffsetEstimator short_run(few), long_run(few);
    fly(K, K, 80, 0.010, 0.0, 0.0, 0.0, &short_run, swings);
    fly(K, K, frames, 0.010, 0.0, 0.0, 0.0, &long_run, swings);
    const TimeOffsetEstimate a = short_run.estimate(), b = long_run.estimate();
    std::printf("[ figures  ] %d intervals: %s; %d: %s\n", a.intervals, a.message.c_str(), b.intervals, b.message.c_str());
    ASSERT_TRUE(a.ready && b.ready) << a.message << " / " << b.message;
    EXPECT_GT(a.sigma_s, b.sigma_s);
  }
  TimeOffsetEstimator still(cfg);
  fly(K, K, frames, 0.010, 0.0, 0.0, 0.5, &still, [](double t) { return swinging(t, 0.0); });
  const TimeOffsetEstimate e = still.estimate();
  std::printf("[ figures  ] no tilt swings, hidden +10 ms: %s\n", e.message.c_str());
  EXPECT_FALSE(e.ready);
  EXPECT_NE(e.message.find("too little rotation"), std::string::npos) << e.message;
  EXPECT_NE(TimeOffsetConfig{0.0}.check().find("span_s"), std::string::npos);
  // Below min_height_m (take-off, landing) nothing is accumulated.
  TimeOffsetConfig high = cfg;
  high.min_height_m = 2.0;
  TimeOffsetEstimator low(high);
  fly(K, K, 60, 0.010, 0.0, 0.0, 0.0, &low, swings);
  EXPECT_EQ(low.estimate().intervals, 0);
  EXPECT_EQ(cfg.check(), "");
}
