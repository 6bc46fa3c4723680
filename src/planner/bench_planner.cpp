// make bench: time per 1081-beam scan of the whole planner (points, eq. 15-17, PCL RANSAC
// line fit, heading law, reference; every real-floor rule on: gap closing, clearance
// guarantee, passage centring, orbit and stuck tracking) and of the line fit alone. Two scan
// sets: a clean room and the same room with chair-leg clutter and a 0.8 m door (gap closing
// and the clearance check's candidate search at work). A third: an L junction of 1.6 m
// corridors (the junction probe and the stall escape at work).
//   bench_planner [--out results/bench_planner.json]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "uav_indoor_nav/common/bench_report.h"
#include "uav_indoor_nav/planner/wall_follow.h"

using namespace uav_indoor_nav::planner;

namespace {
// Scans of a 12 x 8 m room seen from a pose following the left wall (y = 0) at 1.2 m, heading
// west, with 0.01 m range noise.
std::vector<float> roomScan(double x, double y, double yaw, std::mt19937& rng) {
  const int n = 1081;
  std::vector<float> r(n, std::numeric_limits<float>::infinity());
  std::normal_distribution<double> noise(0.0, 0.01);
  for (int i = 0; i < n; ++i) {
    const double a = yaw - 0.75 * M_PI + i * 1.5 * M_PI / (n - 1);
    const double c = std::cos(a), s = std::sin(a);
    double t = std::numeric_limits<double>::infinity();
    if (c > 1e-9) t = std::min(t, (12.0 - x) / c);
    if (c < -1e-9) t = std::min(t, (0.0 - x) / c);
    if (s > 1e-9) t = std::min(t, (8.0 - y) / s);
    if (s < -1e-9) t = std::min(t, (0.0 - y) / s);
    if (t < 30.0) r[i] = static_cast<float>(t + noise(rng));
  }
  return r;
}

// The same with clutter: chair legs (0.06 m) in groups of four 0.45 m apart along the path at
// y = 0.6, and a 0.8 m door (a gap) in the y = 0 wall every 3 m; legs cast shadows.
std::vector<float> clutterScan(double x, double y, double yaw, std::mt19937& rng) {
  std::vector<float> r = roomScan(x, y, yaw, rng);
  const int n = 1081;
  for (int i = 0; i < n; ++i) {
    const double a = yaw - 0.75 * M_PI + i * 1.5 * M_PI / (n - 1);
    const double c = std::cos(a), s = std::sin(a);
    double t = r[i];
    // door gaps in the y = 0 wall: the beam passes to y = -3 (a room behind)
    if (s < -1e-9) {
      const double tw = (0.0 - y) / s, xw = x + tw * c;
      if (std::fmod(xw + 100.0, 3.0) < 0.8 && std::abs(tw - t) < 0.05) t = (-3.0 - y) / s;
    }
    for (double cx = 1.0; cx < 12.0; cx += 2.5)
      for (const double ox : {0.0, 0.45})
        for (const double oy : {0.0, 0.45}) {
          const double lx = cx + ox - x, ly = 2.2 + oy - y;
          const double along = lx * c + ly * s, perp = std::abs(-lx * s + ly * c);
          if (along > 0.0 && perp < 0.03 && along < t) t = along;
        }
    r[i] = static_cast<float>(t);
  }
  return r;
}

// An L junction of 1.6 m corridors (corridor along +x, y = -0.8 .. 0.8, ending at x = 2.6, the
// branch going north over x = 1.0 .. 2.6) seen from (x, 0) heading +x: the junction probe and
// the stall escape at work.
std::vector<float> junctionScan(double x, std::mt19937& rng) {
  struct Seg { double ax, ay, bx, by; };
  const Seg w[] = {{-12, 0.8, 1.0, 0.8}, {1.0, 0.8, 1.0, 12}, {-12, -0.8, 2.6, -0.8}, {2.6, -0.8, 2.6, 12}};
  const int n = 1081;
  std::vector<float> r(n, std::numeric_limits<float>::infinity());
  std::normal_distribution<double> noise(0.0, 0.01);
  for (int i = 0; i < n; ++i) {
    const double a = -0.75 * M_PI + i * 1.5 * M_PI / (n - 1), c = std::cos(a), s = std::sin(a);
    double best = std::numeric_limits<double>::infinity();
    for (const Seg& g : w) {
      const double ax = g.ax - x, ex = g.bx - g.ax, ey = g.by - g.ay;
      const double den = c * (-ey) + s * ex;
      if (std::abs(den) < 1e-12) continue;
      const double t = (ax * (-ey) + g.ay * ex) / den, u = (c * g.ay - s * ax) / den;
      if (t > 0 && u >= 0 && u <= 1) best = std::min(best, t);
    }
    if (best < 30.0) r[i] = static_cast<float>(best + noise(rng));
  }
  return r;
}
}  // namespace

int main(int argc, char** argv) {
  const std::string out = uav_indoor_nav::benchOutPath(argc, argv);
  std::mt19937 rng(1);
  const int kScans = 200;
  std::vector<std::vector<float>> scans;
  for (int k = 0; k < kScans; ++k) scans.push_back(roomScan(11.0 - 0.05 * k, 1.2, M_PI, rng));
  std::vector<std::vector<float>> clutter;
  for (int k = 0; k < kScans; ++k) clutter.push_back(clutterScan(11.0 - 0.05 * k, 1.2, M_PI, rng));
  ScanView v;
  v.count = 1081;
  v.angle_min = -0.75 * M_PI;
  v.angle_max = 0.75 * M_PI;
  v.angle_increment = 1.5 * M_PI / 1080;
  v.range_min = 0.1;
  v.range_max = 30.0;
  WallFollowParams all_on;  // defaults: every real-floor rule on
  if (!(all_on.gap_closing && all_on.clearance_check && all_on.passage_centring && all_on.orbit_escape &&
        all_on.stuck_recovery))
    return 1;
  WallFollower wf(all_on);
  PlannerState st;
  st.position = {11.0, 1.2, 1.5};
  st.yaw = M_PI;
  using clk = std::chrono::steady_clock;
  std::vector<double> t_all, t_fit;
  std::size_t side_pts = 0, fitted = 0, planner_side = 0;
  for (int rep = 0; rep < 5; ++rep)
    for (int k = 0; k < kScans; ++k) {
      v.ranges = scans[k].data();
      st.position.x() = 11.0 - 0.05 * k;
      const auto t0 = clk::now();
      const PlannerReference r = wf.update(0.025 * (rep * kScans + k), v, st);
      const auto t1 = clk::now();
      if (!std::isfinite(r.yaw)) return 1;
      t_all.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
      if (wf.debug().side_line.valid) ++fitted;
      planner_side += wf.debug().side_line.inliers;
    }
  std::vector<double> t_clutter;
  std::size_t gaps = 0, limited = 0;
  {
    WallFollower wc(all_on);
    for (int rep = 0; rep < 5; ++rep)
      for (int k = 0; k < kScans; ++k) {
        v.ranges = clutter[k].data();
        st.position.x() = 11.0 - 0.05 * k;
        const auto t0 = clk::now();
        const PlannerReference r = wc.update(0.025 * (rep * kScans + k), v, st);
        const auto t1 = clk::now();
        if (!std::isfinite(r.yaw)) return 1;
        t_clutter.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
        gaps += wc.debug().gaps_closed;
        limited += wc.debug().clearance_limited ? 1 : 0;
      }
  }
  // Junction scans: 2.5 m before the wall ahead to the crossing, both sides.
  std::vector<double> t_junction;
  std::size_t probed = 0;
  {
    std::vector<std::vector<float>> junction;
    for (int k = 0; k < 100; ++k) junction.push_back(junctionScan(-1.0 + 0.025 * k, rng));
    for (const Side side : {Side::kLeft, Side::kRight})
      for (int rep = 0; rep < 5; ++rep) {
        WallFollowParams jp = all_on;
        jp.side = side;
        WallFollower wj(jp);
        for (int k = 0; k < 100; ++k) {
          v.ranges = junction[k].data();
          PlannerState sj;
          sj.position = {-1.0 + 0.025 * k, 0.0, 1.5};
          sj.velocity = {0.5, 0.0, 0.0};
          const auto t0 = clk::now();
          const PlannerReference r = wj.update(0.025 * k, v, sj);
          const auto t1 = clk::now();
          if (!std::isfinite(r.yaw)) return 1;
          t_junction.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
          probed += (wj.debug().side_opening.found() || wj.debug().other_opening.found() || wj.debug().stalled) ? 1 : 0;
        }
      }
  }
  // Line fit alone on the side points of one scan (~half the beams).
  {
    ScanPoints sp;
    v.ranges = scans[0].data();
    extractPoints(v, {}, -M_PI, M_PI, sp);
    std::vector<Eigen::Vector2d> side;
    for (std::size_t i = 0; i < sp.points.size(); ++i)
      if (sp.bearings[i] > 0.0 && sp.bearings[i] < 2.36) side.push_back(sp.points[i]);
    side_pts = side.size();
    WallLineFit fit;
    for (int k = 0; k < 500; ++k) {
      const auto t0 = clk::now();
      const WallLine l = fit.fit(side);
      const auto t1 = clk::now();
      if (!l.valid) return 1;
      t_fit.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    }
  }
  auto stats = [](std::vector<double> x, double& mean, double& p99, double& median) {
    double s = 0;
    for (double e : x) s += e;
    mean = s / x.size();
    std::sort(x.begin(), x.end());
    p99 = x[static_cast<std::size_t>(0.99 * (x.size() - 1))];
    median = x[x.size() / 2];
  };
  double m_all, p_all, md_all, m_fit, p_fit, md_fit, m_cl, p_cl, md_cl;
  stats(t_all, m_all, p_all, md_all);
  stats(t_fit, m_fit, p_fit, md_fit);
  stats(t_clutter, m_cl, p_cl, md_cl);
  double m_j, p_j, md_j;
  stats(t_junction, m_j, p_j, md_j);
  const bool pass = m_all <= 0.3;
  const std::vector<uav_indoor_nav::BenchRow> rows{
      {"planner", "time_per_1081_beam_scan_mean", m_all, "ms", "<= 0.3", pass},
      {"planner", "time_per_1081_beam_scan_median", md_all, "ms", "<= 0.3", md_all <= 0.3},
      {"planner", "time_per_1081_beam_scan_p99", p_all, "ms", "info", true},
      {"planner", "time_per_1081_beam_clutter_scan_median", md_cl, "ms", "<= 0.3", md_cl <= 0.3},
      {"planner", "time_per_1081_beam_clutter_scan_p99", p_cl, "ms", "info", true},
      {"planner", "time_per_1081_beam_junction_scan_median", md_j, "ms", "<= 0.3", md_j <= 0.3},
      {"planner", "time_per_1081_beam_junction_scan_p99", p_j, "ms", "info", true},
      {"planner", "line_fit_ransac_lsq_mean_" + std::to_string(side_pts) + "_points", m_fit, "ms", "info", true},
  };
  uav_indoor_nav::printBenchRows(rows);
  std::printf("  (%zu timed scans, side line fitted in %zu, %.0f inliers on average; fit alone on %zu points)\n",
              t_all.size(), fitted, double(planner_side) / t_all.size(), side_pts);
  std::printf("  (clutter: %zu scans, %.1f openings closed per scan, clearance check replaced the command in %zu)\n",
              t_clutter.size(), double(gaps) / t_clutter.size(), limited);
  std::printf("  (junction: %zu scans, an opening found or the stall escape on in %zu)\n", t_junction.size(), probed);
  if (fitted < t_all.size() / 2) return 1;  // the bench must exercise the line fit
  if (probed == 0) return 1;                 // ... the junction probe
  if (gaps == 0) return 1;                   // ... and the gap closing
  if (!out.empty() && !uav_indoor_nav::writeBenchRows(out, rows)) return 1;
  return 0;
}
