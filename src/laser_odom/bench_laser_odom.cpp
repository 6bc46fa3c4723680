// bench_laser_odom: scan matching per 1081-beam scan (median and 90th percentile over a 30 s
// synthetic flight through the furnished room at 40 Hz), one core, as configured by default and
// with the optional cost profile (profile_step_m 0.05). Rows as common/bench_report.h.
//   bench_laser_odom [--out rows.json]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>
#include <vector>

#include "uav_indoor_nav/common/bench_report.h"
#include "uav_indoor_nav/laser_odom/scan_matcher.h"
#include "uav_indoor_nav/laser_odom/synthetic_scans.h"

using namespace uav_indoor_nav;
using namespace uav_indoor_nav::laser_odom;

int main(int argc, char** argv) {
  std::mt19937 rng(1);
  const auto world = furnishedRoom();
  const SyntheticLaser laser;
  std::vector<Scan> scans;
  std::vector<Pose2> truth;
  for (int k = 0; k < 1200; ++k) {
    const double t = 0.025 * k, th = 0.2 * t;
    truth.push_back({2.0 + 4.0 * std::cos(th), 1.0 + 2.2 * std::sin(th), th + 1.5707963});
    scans.push_back(simulateScan(world, truth.back(), laser, &rng, t));
    scans.back().yaw_rate = 0.2;
  }
  // The odometry over the scans: per-scan times [ms], the last step, the distance flown.
  auto run = [&](const MatcherConfig& mc, std::vector<double>* ms, OdometryStep* last) {
    LaserOdometry odo(mc);
    double flown = 0.0;
    for (std::size_t k = 0; k < scans.size(); ++k) {
      const auto t0 = std::chrono::steady_clock::now();
      *last = odo.addScan(scans[k]);
      ms->push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
      if (k > 0) flown += (truth[k].t() - truth[k - 1].t()).norm();
    }
    std::sort(ms->begin(), ms->end());
    return flown;
  };
  std::vector<double> s, s_profile;
  OdometryStep last, last_profile;
  const double flown = run(MatcherConfig{}, &s, &last);
  MatcherConfig with_profile;
  with_profile.profile_step_m = 0.05;  // the optional cost profile (docs/laser_odometry.md)
  run(with_profile, &s_profile, &last_profile);
  const double median = s[s.size() / 2], p90 = s[s.size() * 9 / 10];
  const double median_profile = s_profile[s_profile.size() / 2];
  const Pose2 rel = truth.front().inverse() * truth.back();
  const double drift = 100.0 * (last.pose.t() - rel.t()).norm() / flown;
  std::vector<BenchRow> rows = {
      {"laser_odom", "match_ms_median", median, "ms", "<= 2", median <= 2.0},
      {"laser_odom", "match_ms_p90", p90, "ms", "info", true},
      {"laser_odom", "synthetic_drift_percent", drift, "%", "info", true},
      {"laser_odom", "keyframes", static_cast<double>(last.keyframes), "", "info", true},
      {"laser_odom", "match_ms_median_profile", median_profile, "ms", "info", true},
  };
  printBenchRows(rows);
  const std::string out = benchOutPath(argc, argv);
  if (!out.empty() && !writeBenchRows(out, rows)) return 1;
  return 0;
}
