// Closed-loop test harness for the wall follower (tests and tuning only, not the product):
// an occupancy grid world (procedural or a map_server map) turned into the simulator's World,
// the simulator's laser (simulator::LaserSimulator, MRPT ray tracing) and clearance, the
// identified QuadrotorModel (src/model) and the product's Table I controller
// (controller::OuterLoopController) close the loop: a change to any of them is tested here.
#pragma once

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "uav_indoor_nav/common/flight_events.h"
#include "uav_indoor_nav/common/frames.h"
#include "uav_indoor_nav/controller/outer_loop_controller.h"
#include "uav_indoor_nav/simulator/sensors.h"
#include "uav_indoor_nav/simulator/world.h"
#include "uav_indoor_nav/model/quadrotor_model.h"
#include "uav_indoor_nav/model/vehicle.h"
#include "uav_indoor_nav/simulator/realism.h"
#include "uav_indoor_nav/planner/wall_follow.h"

namespace uav_indoor_nav {
namespace planner {
namespace harness {

/// Occupancy grid, ENU map frame; row 0 = lowest y (unlike map_server images).
struct Grid {
  double res = 0.05, ox = 0.0, oy = 0.0;
  cv::Mat occ;   // CV_8U, 1 = occupied
  double sx = 0, sy = 0, syaw = 0;  // start pose
  std::string yaml;                 // the map_server file it came from ("" = procedural)
  bool flip_for_right = false;      // start heading + pi when following the right wall

  Grid(double w, double h, double resolution) : res(resolution) {
    occ = cv::Mat::zeros(static_cast<int>(std::ceil(h / res)), static_cast<int>(std::ceil(w / res)), CV_8U);
  }
  void fill(double x0, double y0, double x1, double y1, bool occupied = true) {
    for (int r = std::max(0, int((y0 - oy) / res)); r < std::min(occ.rows, int(std::ceil((y1 - oy) / res))); ++r)
      for (int c = std::max(0, int((x0 - ox) / res)); c < std::min(occ.cols, int(std::ceil((x1 - ox) / res))); ++c)
        occ.at<unsigned char>(r, c) = occupied ? 1 : 0;
  }
  /// Walls of thickness t around the inside of [x0,x1]x[y0,y1].
  void box(double x0, double y0, double x1, double y1, double t = 0.2) {
    fill(x0 - t, y0 - t, x1 + t, y0);
    fill(x0 - t, y1, x1 + t, y1 + t);
    fill(x0 - t, y0, x0, y1);
    fill(x1, y0, x1 + t, y1);
  }
};

/// map_server YAML + image (occupied: p > occupied_thresh, with negate = 0).
inline Grid loadMapServer(const std::string& yaml_path) {
  YAML::Node y = YAML::LoadFile(yaml_path);
  std::string img = y["image"].as<std::string>();
  if (img[0] != '/') img = yaml_path.substr(0, yaml_path.find_last_of('/') + 1) + img;
  cv::Mat im = cv::imread(img, cv::IMREAD_GRAYSCALE);
  if (im.empty()) throw std::runtime_error(yaml_path + ": cannot read " + img);
  const double res = y["resolution"].as<double>();
  const double occ_t = y["occupied_thresh"] ? y["occupied_thresh"].as<double>() : 0.65;
  const bool negate = y["negate"] ? y["negate"].as<int>() != 0 : false;
  Grid g(im.cols * res, im.rows * res, res);
  g.ox = y["origin"][0].as<double>();
  g.oy = y["origin"][1].as<double>();
  for (int r = 0; r < im.rows; ++r)
    for (int c = 0; c < im.cols; ++c) {
      double v = im.at<unsigned char>(r, c) / 255.0;
      const double p = negate ? v : 1.0 - v;
      g.occ.at<unsigned char>(im.rows - 1 - r, c) = p > occ_t ? 1 : 0;
    }
  if (y["start_pose"]) {
    g.sx = y["start_pose"][0].as<double>();
    g.sy = y["start_pose"][1].as<double>();
    g.syaw = y["start_pose"][2].as<double>();
  }
  g.yaml = yaml_path;
  return g;
}

/// The simulator's World of a grid: the map_server file itself if it came from one (unknown
/// cells stop the laser there, as in the simulator), else the occupancy as cells.
inline simulator::World toWorld(const Grid& g) {
  if (!g.yaml.empty()) return simulator::World::load(g.yaml);
  cv::Mat cells(g.occ.rows, g.occ.cols, CV_8U);
  for (int r = 0; r < g.occ.rows; ++r)
    for (int c = 0; c < g.occ.cols; ++c)
      cells.at<unsigned char>(g.occ.rows - 1 - r, c) = static_cast<unsigned char>(
          g.occ.at<unsigned char>(r, c) ? simulator::Cell::Occupied : simulator::Cell::Free);
  return simulator::World(cells, g.res, g.ox, g.oy);
}

/// Procedural worlds (interior free space, 0.2 m walls).
inline Grid hall() {  // 20 x 12 m hall, a 2 x 1.5 m block on the south wall, a 1 m doorway
  Grid g(22, 14, 0.05);
  g.ox = g.oy = -1.0;
  g.box(0, 0, 20, 12);
  g.fill(9, 0, 11, 1.5);          // block standing on the south wall (2 convex corners)
  g.fill(14, 12, 15, 12.2, false);  // doorway in the north wall...
  g.box(13.5, 12.2, 15.5, 13.0);    // ...into a shallow closet
  g.fill(14, 12.0, 15, 12.2, false);
  g.flip_for_right = true;
  g.sx = 3.0, g.sy = 1.5, g.syaw = M_PI;  // wall on the left when heading west
  return g;
}
/// 24 x 16 m outer, a corridor of the given width [m] around an inner block.
inline Grid corridorLoop(double width = 3.0) {
  Grid g(26, 18, 0.05);
  g.ox = g.oy = -1.0;
  g.box(0, 0, 24, 16);
  g.fill(width, width, 24 - width, 16 - width);
  g.flip_for_right = true;
  g.sx = 12.0, g.sy = 0.5 * width, g.syaw = M_PI;
  return g;
}
inline Grid lRoom() {  // 12 x 12 m minus the 6 x 6 m north-east quarter
  Grid g(14, 14, 0.05);
  g.ox = g.oy = -1.0;
  g.box(0, 0, 12, 12);
  g.fill(6, 6, 12.2, 12.2);
  g.flip_for_right = true;
  g.sx = 8.0, g.sy = 1.5, g.syaw = M_PI;
  return g;
}


struct Result {
  bool loop_closed = false;
  int collisions = 0;
  double min_clearance = std::numeric_limits<double>::infinity();
  double distance = 0.0, time = 0.0, max_speed = 0.0;
  double max_ref_jump = 0.0;  // largest |dp_ref - v_ref dt| between scans [m]
  int yaw_reversals = 0;      // sign changes of the yaw-rate reference beyond +-0.1 rad/s
  std::vector<Eigen::Vector3d> reversal_at;  // (x, y, t) of each
  std::vector<int> reversal_heading;         // PlannerDebug::Heading there
  bool finite = true;
  int island_orbits = 0, stuck_events = 0;  // the planner's own counts (PlannerDebug)
  std::string reason;                       // the planner's last escape reason
};

/// Flies the planner in g from its start pose for up to t_max [s] (stops after loop closure
/// plus 5 s), with the product's controller, the simulator's laser and world, and the metric
/// definitions of metrics_node.py (contact and loop closure, config/metrics.yaml).
inline Result fly(const Grid& g, const WallFollowParams& wp, double t_max, bool stop_at_loop = true,
                  std::vector<Eigen::Vector2d>* path = nullptr) {
  // Optional realistic plant (VEHICLE=<name>: config/vehicles/<name>.yaml, its actuator delay plus
  // CONTROL_DELAY [s] (default 0.02), and a draft of DRAFT m/s RMS (default 0.3, tau 20 s,
  // seeded by EST_SEED), as the realistic twin flies it); else the controller's design model.
  const char* vehicle_name = std::getenv("VEHICLE");
  model::VehicleParams vp;
  if (vehicle_name) vp = model::readVehicle(std::string(UAV_CONFIG_DIR "/vehicles/") + vehicle_name + ".yaml");
  const double delay_s = vehicle_name ? vp.actuator_delay_s + (std::getenv("CONTROL_DELAY") ? std::atof(std::getenv("CONTROL_DELAY")) : 0.02) : 0.0;
  const double draft_rms = vehicle_name ? (std::getenv("DRAFT") ? std::atof(std::getenv("DRAFT")) : 0.3) : 0.0;
  std::mt19937 draft_rng(std::getenv("EST_SEED") ? 1000 + std::atoi(std::getenv("EST_SEED")) : 1011);
  simulator::GaussMarkov draft_x(draft_rms, 20.0, draft_rng), draft_y(draft_rms, 20.0, draft_rng);
  model::QuadrotorModel m(vp.model, 0.001);
  std::vector<model::StickInput> delay_line(static_cast<std::size_t>(std::lround(delay_s / 0.001)) + 1);
  std::size_t delay_head = 0;
  const double syaw = g.syaw + (g.flip_for_right && wp.side == Side::kRight ? M_PI : 0.0);
  const double yaw0_ned = frames::yawEnuToNed(syaw);
  m.reset(frames::enuToNed(Eigen::Vector3d(g.sx, g.sy, wp.height)), yaw0_ned);
  WallFollower planner(wp);
  const simulator::World world = toWorld(g);
  simulator::LaserConfig lc;
  lc.seed = 7;
  simulator::LaserSimulator laser(world, lc);
  std::vector<float> ranges;
  controller::OuterLoopController ctl;  // Table I + feed-forward, as in the product
  Result res;
  FlightEvents events(loadFlightEventDefs(UAV_CONFIG_DIR "/metrics.yaml"), g.sx, g.sy);
  PlannerReference ref;
  ref.position = Eigen::Vector3d(g.sx, g.sy, wp.height);
  ref.yaw = syaw;
  model::StickInput u;
  Eigen::Vector2d last(g.sx, g.sy), prev_ref = ref.position.head<2>();
  Eigen::Vector2d prev_vref = Eigen::Vector2d::Zero();
  double loop_time = -1.0;
  int last_turn_sign = 0;
  const bool trace = std::getenv("TRACE") != nullptr;
  // Optional estimate errors (EST_NOISE=<m/s>): a Gauss-Markov velocity bias (tau 5 s) on the
  // state the planner and the controller get, and the position drift it integrates, as the
  // flow-based estimate of the realistic twin (about 0.1 m/s RMSE).
  const double est_noise = std::getenv("EST_NOISE") ? std::atof(std::getenv("EST_NOISE")) : 0.0;
  std::mt19937 est_rng(std::getenv("EST_SEED") ? std::atoi(std::getenv("EST_SEED")) : 11);
  std::normal_distribution<double> est_n(0.0, 1.0);
  Eigen::Vector3d est_bias = Eigen::Vector3d::Zero(), est_drift = Eigen::Vector3d::Zero();
  const int steps = static_cast<int>(t_max / m.dt());
  for (int k = 0; k <= steps; ++k) {
    const double t = k * m.dt();
    const Eigen::Vector3d p_true = frames::nedToEnu(m.positionNed()), v_true = frames::nedToEnu(m.velocityNed());
    if (est_noise > 0.0) {
      const double tau = 5.0, h = m.dt();
      for (int i = 0; i < 2; ++i)
        est_bias(i) += -est_bias(i) / tau * h + est_noise * std::sqrt(2.0 * h / tau) * est_n(est_rng);
      est_drift += h * est_bias;
    }
    const Eigen::Vector3d p = p_true + est_drift, v = v_true + est_bias;
    const double yaw = frames::yawNedToEnu(m.yaw());
    if (k % 25 == 0) {  // 40 Hz scan -> reference
      laser.scan(simulator::Pose2D{p_true.x(), p_true.y(), yaw}, ranges);
      ScanView sv;
      sv.ranges = ranges.data();
      sv.count = ranges.size();
      sv.angle_min = laser.angleMin();
      sv.angle_increment = laser.angleIncrement();
      sv.angle_max = sv.angle_min + (sv.count - 1) * sv.angle_increment;
      sv.range_min = lc.range_min;
      sv.range_max = lc.range_max;
      PlannerState st{p, v, yaw};
      ref = planner.update(t, sv, st);
      if (trace && k % (std::getenv("TRACE_FINE") ? 25 : 250) == 0) {
        const auto& d = planner.debug();
        std::printf("t %6.2f p (%6.2f %6.2f) yaw %6.2f yref %6.2f clr %.2f %s vreq (%5.2f %5.2f) v (%5.2f %5.2f) "
                    "width %.2f front %.2f side %d gaps %zu heading %d stalled %d sidestep %.2f opening %d/%d "
                    "front_line %d (%.2f %.2f)-(%.2f %.2f) side_line (%.2f %.2f)-(%.2f %.2f)\n", t, p.x(), p.y(), yaw, ref.yaw, world.clearance(p_true.x(), p_true.y()),
                    toString(d.status_mode), d.velocity_requested.x(), d.velocity_requested.y(), d.velocity_body.x(),
                    d.velocity_body.y(), d.passage_width, d.front_clearance, d.side_line.valid ? 1 : 0, d.gaps_closed,
                    static_cast<int>(d.heading), d.stalled ? 1 : 0, d.sidestep, d.side_opening.found() ? 1 : 0,
                    d.other_opening.found() ? 1 : 0, d.front_line.valid ? 1 : 0, d.front_line.first.x(),
                    d.front_line.first.y(), d.front_line.last.x(), d.front_line.last.y(), d.side_line.first.x(),
                    d.side_line.first.y(), d.side_line.last.x(), d.side_line.last.y());
        std::printf("   ref_v (%5.2f %5.2f) lead (%5.2f %5.2f) v_true (%5.2f %5.2f) limited %d\n", ref.velocity.x(),
                    ref.velocity.y(), ref.position.x() - p.x(), ref.position.y() - p.y(), v_true.x(), v_true.y(),
                    d.clearance_limited ? 1 : 0);
      }
      const Eigen::Vector2d pr = ref.position.head<2>();
      if (k > 0) res.max_ref_jump = std::max(res.max_ref_jump, (pr - prev_ref - 0.025 * prev_vref).norm());
      prev_ref = pr;
      prev_vref = ref.velocity.head<2>();
      if (!ref.position.allFinite() || !ref.velocity.allFinite() || !std::isfinite(ref.yaw)) res.finite = false;
      if (std::abs(ref.yaw_rate) > 0.1) {
        const int sgn = ref.yaw_rate > 0 ? 1 : -1;
        if (last_turn_sign != 0 && sgn != last_turn_sign) {
          ++res.yaw_reversals;
          res.reversal_at.emplace_back(p.x(), p.y(), t);
          res.reversal_heading.push_back(static_cast<int>(planner.debug().heading));
        }
        last_turn_sign = sgn;
      }
    }
    if (k % 20 == 0) {  // 50 Hz controller (the product's, ENU in, sticks out)
      controller::VehicleState vs;
      vs.position = p;
      vs.velocity = v;
      vs.yaw = yaw;
      controller::ReferenceState rs;
      rs.position = ref.position;
      rs.velocity = ref.velocity;
      rs.acceleration = ref.acceleration;
      rs.yaw = ref.yaw;
      rs.yaw_rate = ref.yaw_rate;
      u = ctl.compute(vs, rs).u;
    }
    if (vehicle_name) {
      // The draft and the air speed's drag, as the simulator applies them.
      const Eigen::Vector3d w_ned = frames::enuToNed(Eigen::Vector3d(draft_x.step(m.dt(), draft_rng), draft_y.step(m.dt(), draft_rng), 0.0));
      m.setExternalAccelerationNed(model::airAccelerationNed(vp, m.velocityNed(), w_ned));
    }
    delay_line[delay_head] = u;  // the stick applied delay_s after it was computed
    delay_head = (delay_head + 1) % delay_line.size();
    m.step(delay_line[delay_head]);
    if (k % 10 == 0) {  // metrics at 100 Hz
      const double c = world.clearance(p_true.x(), p_true.y());
      res.min_clearance = std::min(res.min_clearance, c);
      if (events.add(p_true.x(), p_true.y(), c)) loop_time = t;
      res.collisions = events.contacts();
      res.loop_closed = events.loopClosed();
      res.distance += (p_true.head<2>() - last).norm();
      last = p_true.head<2>();
      res.max_speed = std::max(res.max_speed, v_true.head<2>().norm());
      if (path && k % 100 == 0) path->push_back(p_true.head<2>());
      res.time = t;
      if (stop_at_loop && res.loop_closed && t > loop_time + 5.0) break;
    }
  }
  res.island_orbits = planner.debug().island_orbits;
  res.stuck_events = planner.debug().stuck_events;
  res.reason = planner.debug().reason;
  return res;
}

}  // namespace harness
}  // namespace planner
}  // namespace uav_indoor_nav
