// bench_simulator: real-time factor of the simulator alone (1 ms physics, camera 640x480 at
// 30 Hz, laser 1081 beams at 40 Hz, IMU, baro, ground truth), laser scan time, camera frame time.
// ROS-free: drives the libraries directly. Usage: bench_simulator [--out file.json]
//   [--world worlds/hall.yaml] [--camera config/camera_down.yaml] [--seconds 20]
//   [--realism config/realism/real.yaml] [--vehicle config/vehicles/airframe_a.yaml] (default:
//   both, the default twin; --realism "" --vehicle "" for the ideal one)
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <numeric>
#include <string>
#include <vector>

#include "uav_indoor_nav/common/bench_report.h"
#include "uav_indoor_nav/simulator/simulation.h"

using namespace uav_indoor_nav;
using Clock = std::chrono::steady_clock;

namespace {
double ms(Clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); }
double percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[std::min(v.size() - 1, static_cast<size_t>(p * (v.size() - 1) + 0.5))];
}
}  // namespace

int main(int argc, char** argv) {
  std::string out, world_path = std::string(UAV_SOURCE_DIR) + "/worlds/hall.yaml",
                   camera_path = std::string(UAV_SOURCE_DIR) + "/config/camera_down.yaml";
  std::string realism = std::string(UAV_SOURCE_DIR) + "/config/realism/real.yaml",
              vehicle = std::string(UAV_SOURCE_DIR) + "/config/vehicles/airframe_a.yaml";
  double seconds = 20.0;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--out") out = argv[i + 1];
    else if (a == "--world") world_path = argv[i + 1];
    else if (a == "--camera") camera_path = argv[i + 1];
    else if (a == "--seconds") seconds = std::stod(argv[i + 1]);
    else if (a == "--realism") realism = argv[i + 1];
    else if (a == "--vehicle") vehicle = argv[i + 1];
  }
  try {
    simulator::World world = simulator::World::load(world_path);
    const simulator::CameraIntrinsics K = simulator::readCameraIntrinsics(camera_path);
    simulator::SimulationConfig cfg;
    if (!realism.empty()) cfg.realism = simulator::readRealism(realism);
    if (!vehicle.empty()) cfg.vehicle = model::readVehicle(vehicle);
    const std::string stage = "simulator (realism " + cfg.realism.profile + ")";
    simulator::Simulation sim(std::move(world), K, cfg);
    std::vector<float> ranges;
    cv::Mat image(K.height, K.width, CV_8UC1);
    std::vector<double> scan_ms, render_ms;
    const auto t0 = Clock::now();
    const uint64_t n = static_cast<uint64_t>(std::llround(seconds / sim.config().dt));
    for (uint64_t k = 0; k < n; ++k) {
      // A slow weave so that the views change (sticks in [-1, 1]).
      const double t = sim.time();
      const model::StickInput u{0.03 * std::sin(0.4 * t), 0.03 * std::cos(0.3 * t), 0.0, 0.02 * std::sin(0.2 * t)};
      const simulator::Due d = sim.step(u);
      if (d.scan) {
        const auto a = Clock::now();
        sim.scan(ranges);
        scan_ms.push_back(ms(Clock::now() - a));
      }
      if (d.image) {
        const auto a = Clock::now();
        sim.render(image);
        render_ms.push_back(ms(Clock::now() - a));
      }
      if (d.imu) sim.imu();
      if (d.baro) sim.pressure();
      if (d.truth) sim.truth();
    }
    const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
    const double rtf = sim.time() / wall;
    const double scan_mean = scan_ms.empty() ? 0 : std::accumulate(scan_ms.begin(), scan_ms.end(), 0.0) / scan_ms.size();
    const double render_mean = render_ms.empty() ? 0 : std::accumulate(render_ms.begin(), render_ms.end(), 0.0) / render_ms.size();
    std::vector<BenchRow> rows{
        {stage, "real_time_factor", rtf, "x", ">= 2.0", rtf >= 2.0},
        {stage, "laser_scan_time_mean", scan_mean, "ms", "<= 1.0", scan_mean <= 1.0},
        {stage, "laser_scan_time_p95", percentile(scan_ms, 0.95), "ms", "info", true},
        {stage, "camera_render_time_mean", render_mean, "ms", "<= 15.0", render_mean <= 15.0},
        {stage, "camera_render_time_p95", percentile(render_ms, 0.95), "ms", "info", true},
        {stage, "sim_seconds", sim.time(), "s", "info", true},
        {stage, "scans", static_cast<double>(scan_ms.size()), "count", "info", true},
        {stage, "frames", static_cast<double>(render_ms.size()), "count", "info", true},
    };
    printBenchRows(rows);
    if (!out.empty() && !writeBenchRows(out, rows)) return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_simulator: %s\n", e.what());
    return 1;
  }
  return 0;
}
