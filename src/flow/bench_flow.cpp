// bench_flow: accuracy and per-frame latency of the optical-flow velocity sensor on
// synthetic downward frames (a procedural floor rendered with cv::warpPerspective through
// a known flight: speeds up to 1 m/s, roll/pitch swings of +-10 deg, 1.5 m height, pixel
// noise sigma 2, AHRS noise at the DESIGN.md floors). ROS-free; one core
// (cv::setNumThreads(1), Ceres single-threaded).
//   bench_flow [--out results/bench_flow.json] [--frames N] [--features N] [--window PX] [--levels N] [--method paper|constrained|joint] [--rotation attitude|gyro]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>
#include <random>
#include <string>
#include <time.h>
#include <vector>

#include "uav_indoor_nav/common/frames.h"
#include "uav_indoor_nav/common/bench_report.h"
#include "uav_indoor_nav/flow/flow_velocity.h"
#include "uav_indoor_nav/flow/stamped_buffer.h"
#include "uav_indoor_nav/flow/synthetic_floor.h"

using namespace uav_indoor_nav;
using namespace uav_indoor_nav::flow;
using Clock = std::chrono::steady_clock;

namespace {

using Row = BenchRow;

double ms(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

// CPU time of this thread [ms]: the machine is shared, so wall time also counts other
// processes' load; both are reported, the targets are checked on CPU time (one core).
double threadMs() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

const TranslationMethod kMethods[] = {TranslationMethod::kPaper, TranslationMethod::kConstrained,
                                      TranslationMethod::kJoint};
const RotationSource kSources[] = {RotationSource::kAttitude, RotationSource::kGyro};
constexpr int kVariants = 7;  // methods x rotation sources, + the default re-detecting every frame

struct MethodStats {
  int valid{0};
  double sum_sq{0.0};
  std::vector<double> latency, cpu;
};

// The simulated AHRS: 100 Hz attitude with the DESIGN.md noise floors, gyro rates.
class NoisyAhrs {
 public:
  explicit NoisyAhrs(unsigned seed) : gen_(seed) {
    std::uniform_real_distribution<double> bias(-0.2, 0.2);
    bias_roll_ = bias(gen_) * M_PI / 180.0;
    bias_pitch_ = bias(gen_) * M_PI / 180.0;
  }
  void fillUntil(double t_end, AttitudeBuffer* buf) {
    std::normal_distribution<double> rp(0.0, 0.1 * M_PI / 180.0), yw(0.0, 0.2 * M_PI / 180.0),
        gyro(0.0, 0.003);  // the simulator's gyro_sigma
    while (next_ <= t_end + 1e-9) {
      const double t = next_;
      const synthetic::Truth tr = synthetic::flight(t);
      const frames::Euler e{tr.roll + bias_roll_ + rp(gen_), tr.pitch + bias_pitch_ + rp(gen_),
                            tr.yaw + (0.5 * M_PI / 180.0 / 60.0) * t + yw(gen_)};
      // body rates from the true attitude, plus gyro noise
      const synthetic::Truth tb = synthetic::flight(t + 1e-4);
      const Eigen::AngleAxisd d(tr.q_wb.inverse() * tb.q_wb);
      const Eigen::Vector3d w = d.axis() * d.angle() / 1e-4 +
                                Eigen::Vector3d(gyro(gen_), gyro(gen_), gyro(gen_));
      buf->add(t, Eigen::Quaterniond(frames::eulerToMatrix(e)), w);
      next_ += 0.01;
    }
  }

 private:
  std::mt19937 gen_;
  double bias_roll_{0.0}, bias_pitch_{0.0};
  double next_{0.0};
};

// GFTT + forward LK detecting as FeatureTracker does: on pyramid level detect_level, topped
// up away from the kept tracks when they drop below topup_fraction * max_features.
class BareSameDetection {
 public:
  explicit BareSameDetection(const FlowConfig& c) : c_(c) {}
  void step(const cv::Mat& img) {
    const cv::Size win(c_.lk_window_px, c_.lk_window_px);
    std::vector<cv::Mat> pyr;
    cv::buildOpticalFlowPyramid(img, pyr, win, c_.lk_levels, true, cv::BORDER_REFLECT_101,
                                cv::BORDER_CONSTANT, false);
    std::vector<cv::Point2f> kept;
    if (!prev_.empty() && !pts_.empty()) {
      std::vector<cv::Point2f> next;
      std::vector<unsigned char> st;
      std::vector<float> err;
      cv::calcOpticalFlowPyrLK(prev_, pyr, pts_, next, st, err, win, c_.lk_levels);
      for (std::size_t i = 0; i < next.size(); ++i)
        if (st[i] && next[i].x >= 0 && next[i].y >= 0 && next[i].x < img.cols && next[i].y < img.rows)
          kept.push_back(next[i]);
    }
    if (static_cast<double>(kept.size()) < c_.topup_fraction * c_.max_features) {
      const int level = std::max(0, std::min(c_.detect_level, static_cast<int>(pyr.size()) / 2 - 1));
      const cv::Mat& d = pyr[2 * level];
      const float s = static_cast<float>(1 << level);
      cv::Mat mask(d.size(), CV_8UC1, cv::Scalar(255));
      const int r = std::max(1, static_cast<int>(c_.min_distance_px / s));
      for (const auto& p : kept) cv::circle(mask, p / s, r, cv::Scalar(0), -1);
      std::vector<cv::Point2f> fresh;
      cv::goodFeaturesToTrack(d, fresh, c_.max_features - static_cast<int>(kept.size()),
                              c_.quality_level, std::max(1.0, c_.min_distance_px / s), mask,
                              c_.block_size);
      for (const auto& f : fresh) kept.push_back(f * s);
    }
    pts_ = std::move(kept);
    prev_ = std::move(pyr);
  }

 private:
  FlowConfig c_;
  std::vector<cv::Mat> prev_;
  std::vector<cv::Point2f> pts_;
};

}  // namespace

int main(int argc, char** argv) {
  std::string out;
  int frames = 600, features = -1, window = -1, levels = -1;  // -1: FlowConfig defaults
  FlowConfig defaults;
  TranslationMethod method = defaults.method;
  RotationSource source = defaults.rotation_source;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--out") && i + 1 < argc) out = argv[++i];
    else if (!std::strcmp(argv[i], "--frames") && i + 1 < argc) frames = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--features") && i + 1 < argc) features = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--window") && i + 1 < argc) window = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--levels") && i + 1 < argc) levels = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--method") && i + 1 < argc) methodFromName(argv[++i], &method);
    else if (!std::strcmp(argv[i], "--rotation") && i + 1 < argc) rotationSourceFromName(argv[++i], &source);
  }
  cv::setNumThreads(1);  // one core, as the target says
  const CameraIntrinsics K;
  CameraMounting mount = CameraMounting::lookingDown();
  mount.t_bc = Eigen::Vector3d(0.05, 0.0, -0.05);
  defaults.method = method;  // the one checked against the targets
  defaults.rotation_source = source;
  if (features > 0) defaults.max_features = features;
  if (window > 0) defaults.lk_window_px = window;
  if (levels >= 0) defaults.lk_levels = levels;
  std::vector<Row> rows;
  std::printf("bench_flow: %d frames per texture at 30 Hz, 640x480, cv::setNumThreads(1), "
              "Ceres 1 thread; AHRS noise roll/pitch 0.1 deg + bias <= 0.2 deg, yaw 0.2 deg; "
              "height noise 1 cm; pixel noise 2 levels; features %d, LK window %d, levels %d\n",
              frames, defaults.max_features, defaults.lk_window_px, defaults.lk_levels);
  std::vector<double> lat_pipeline, lat_bare, cpu_pipeline, cpu_bare, cpu_same;
  BareSameDetection same(defaults);
  for (const std::string texture : {"speckle", "gravel", "low_contrast"}) {
    synthetic::Floor floor;
    floor.texture = synthetic::makeTexture(texture, 4096, 11);
    floor.metres_per_texel = 0.002;
    cv::RNG rng(5);
    std::mt19937 hgen(17);
    std::normal_distribution<double> hnoise(0.0, 0.01);
    NoisyAhrs ahrs(23);
    AttitudeBuffer att(0.05, 0.02);
    std::vector<FlowVelocity> flows;
    std::vector<FlowConfig> cfgs;
    for (RotationSource src : kSources)
      for (TranslationMethod m : kMethods) {
        FlowConfig c = defaults;
        c.method = m;
        c.rotation_source = src;
        cfgs.push_back(c);
        flows.emplace_back(c, K, mount);
      }
    {
      FlowConfig c = defaults;
      c.redetect_every_frame = true;  // instead of keeping tracks and topping them up
      cfgs.push_back(c);
      flows.emplace_back(c, K, mount);
    }
    std::vector<MethodStats> stats(kVariants);
    cv::Mat prev_gray;
    for (int k = 0; k < frames; ++k) {
      const double t = 1.0 + k / 30.0;
      const synthetic::Truth tr = synthetic::flight(t);
      Eigen::Matrix3d R_wc;
      Eigen::Vector3d p_wc;
      synthetic::cameraPose(tr, mount, &R_wc, &p_wc);
      const cv::Mat img = synthetic::render(floor, K, R_wc, p_wc, 2.0, rng);
      ahrs.fillUntil(t, &att);
      FrameInfo info;
      info.stamp = t;
      info.has_attitude = att.lookup(t, &info.q_wb) == LookupStatus::kOk;
      info.has_height = true;
      info.height_m = tr.p_wb.z() + hnoise(hgen);
      // Two references on the same frames, both GFTT + one forward calcOpticalFlowPyrLK:
      // "full" detects from scratch at full size every frame (the textbook loop);
      // "same" detects as the pipeline does (on pyramid level detect_level, topped up in
      // empty cells when tracks drop below topup_fraction) and keeps its tracks, so the ratio
      // against it is the cost of what the pipeline adds (FB check, homography, Ceres).
      if (texture == "speckle" && !prev_gray.empty()) {
        const auto a = Clock::now();
        const double c0 = threadMs();
        std::vector<cv::Point2f> p0, p1;
        std::vector<unsigned char> st;
        std::vector<float> err;
        cv::goodFeaturesToTrack(prev_gray, p0, defaults.max_features, defaults.quality_level,
                                defaults.min_distance_px, cv::noArray(), defaults.block_size);
        cv::calcOpticalFlowPyrLK(prev_gray, img, p0, p1, st, err,
                                 cv::Size(defaults.lk_window_px, defaults.lk_window_px),
                                 defaults.lk_levels);
        cpu_bare.push_back(threadMs() - c0);
        lat_bare.push_back(ms(a, Clock::now()));
      }
      if (texture == "speckle") {
        const double c0 = threadMs();
        same.step(img);
        if (k > 0) cpu_same.push_back(threadMs() - c0);
      }
      prev_gray = img;
      for (int m = 0; m < kVariants; ++m) {
        double t_prev;
        info.has_gyro_rotation =
            flows[m].previousStamp(&t_prev) && t_prev < t &&
            att.integrateRates(t_prev, t, &info.q_from_previous) == LookupStatus::kOk;
        const auto a = Clock::now();
        const double c0 = threadMs();
        const FlowResult r = flows[m].process(img, info);
        const double c = threadMs() - c0;
        const double l = ms(a, Clock::now());
        if (k > 0) {
          stats[m].latency.push_back(l);
          stats[m].cpu.push_back(c);
        }
        if (!r.valid) continue;
        const Eigen::Vector3d v = synthetic::flight(r.stamp).velocityBody();
        stats[m].sum_sq += (r.velocity_body - v).head<2>().squaredNorm();
        ++stats[m].valid;
      }
    }
    double rmse[kVariants];
    for (int m = 0; m < kVariants; ++m) {
      rmse[m] = stats[m].valid ? std::sqrt(stats[m].sum_sq / stats[m].valid) : NAN;
      const double vf = double(stats[m].valid) / (frames - 1);
      const bool is_default = cfgs[m].method == defaults.method &&
                              cfgs[m].rotation_source == defaults.rotation_source &&
                              !cfgs[m].redetect_every_frame;
      const std::string tag = texture + "_" + methodName(cfgs[m].method) + "_" +
                              rotationSourceName(cfgs[m].rotation_source) +
                              (cfgs[m].redetect_every_frame ? "_redetect" : "");
      rows.push_back({"flow", "velocity_rmse_" + tag, rmse[m], "m/s",
                      is_default ? "<= 0.05" : "info", !is_default || rmse[m] <= 0.05});
      rows.push_back({"flow", "valid_fraction_" + tag, vf, "",
                      is_default ? ">= 0.95" : "info", !is_default || vf >= 0.95});
      rows.push_back({"flow", "cpu_median_" + tag, median(stats[m].cpu), "ms", "info", true});
      if (texture == "speckle" && is_default) {
        lat_pipeline = stats[m].latency;
        cpu_pipeline = stats[m].cpu;
      }
    }
    for (int s = 0; s < 2; ++s)  // the constrained estimator against the paper's, same R
      rows.push_back({"flow",
                      "constrained_minus_paper_rmse_" + texture + "_" + rotationSourceName(kSources[s]),
                      rmse[3 * s + 1] - rmse[3 * s], "m/s", "<= 0", rmse[3 * s + 1] <= rmse[3 * s]});
  }
  const double lp = median(lat_pipeline), lb = median(lat_bare);
  const double cp = median(cpu_pipeline), cb = median(cpu_bare);
  rows.push_back({"flow", "pipeline_cpu_median_640x480", cp, "ms", "<= 3", cp <= 3.0});
  rows.push_back({"flow", "bare_gftt_lk_cpu_median_640x480", cb, "ms", "info", true});
  const double cs = median(cpu_same);
  rows.push_back({"flow", "bare_gftt_lk_same_detection_cpu_median_640x480", cs, "ms", "info", true});
  // against the full-size, every-frame loop (the pipeline detects less): flatters the pipeline
  rows.push_back({"flow", "pipeline_over_bare_gftt_lk_cpu", cp / cb, "x", "info", true});
  // like with like: same detection level and top-up; the cost of FB check + homography + Ceres.
  // Neither ratio is a target: the target is the absolute CPU time above (3 ms, one core).
  rows.push_back({"flow", "pipeline_over_bare_gftt_lk_same_detection_cpu", cp / cs, "x", "info", true});
  rows.push_back({"flow", "pipeline_wall_median_640x480", lp, "ms", "info", true});
  rows.push_back({"flow", "bare_gftt_lk_wall_median_640x480", lb, "ms", "info", true});

  printBenchRows(rows);
  bool all = true;
  for (const Row& r : rows) all = all && r.pass;
  if (!out.empty() && !writeBenchRows(out, rows)) return 1;
  std::printf("bench_flow: %s\n", all ? "all targets met" : "some targets missed");
  return 0;
}
