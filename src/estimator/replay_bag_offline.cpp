// estimator_replay_offline: replays a bag (imu/data, baro/pressure, flow/twist,
// ground_truth/odom) through the ROS-free StateEstimator in bag order, without a master, and
// prints the accuracy against ground truth (same definitions as metrics.json) and the counters.
// For tuning Q/R on simulator bags and for looking into a failed replay test.
//   estimator_replay_offline BAG [--filter paper|bias] [--initial-height 1.5]
//                            [--start-x X --start-y Y --start-yaw YAW] [--verbose]
//   --max-gap S: IMU gap that resets (default 1 s; rosbag record can drop messages under load)
//   --no-laser, --laser-velocity, --no-laser-height: laser odometry (laser_odom/odom in the bag) off,
//   fused as windowed velocities instead of positions, without the laser/flow height
//   --heading-smoothing-s S: the corrected heading's smoothing time constant (0: off)
//   --no-rescale: feed the flow as recorded (by default it is rescaled by this replay's height
//   over the live one's, as the flow would have scaled it)
//   --recorded: score the bag's own odom (recorded from a live flight) instead of replaying
//   --floor H: the estimate never reads below the body's height H standing on the floor (as
//   floor:=true in sim.launch, floor_height 0.1; the flights' default)
//   --no-range: range/down (a ToF sensor or the laser mirror) not fused; --range-offset M: as the
//   nodelet's range_offset_m
//   --climb-leak-tau S: the climb rate's mount-leak calibration time constant (0: off);
//   --height-rel-sigma R: the laser/flow height window's relative sigma (scale_height_rel_sigma);
//   --laser-sigma-fraction F: the share of the laser's own sigma in it (scale_laser_sigma_fraction)
//   --laser-jump-window S, --laser-jump-reanchor N: laser_jump_window_s, laser_jump_reanchor_rejections
// Messages are fed in the lockstepped simulator's order, not rosbag record's receipt order
// (which interleaves topics at random): by stamp, and at one instant flow, IMU, baro, truth;
// a flow message (stamped at the middle of its frame interval) at its frame end.
#include <geometry_msgs/TwistWithCovarianceStamped.h>
#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/FluidPressure.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/Range.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <deque>
#include <vector>
#include <cstring>
#include <map>
#include <string>

#include "uav_indoor_nav/common/frames.h"
#include "uav_indoor_nav/estimator/flow_sample_msg.h"
#include "uav_indoor_nav/estimator/laser_sample_msg.h"
#include "uav_indoor_nav/estimator/state_estimator.h"
#include "uav_indoor_nav/estimator/synthetic_flight.h"

using namespace uav_indoor_nav;

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr,
                 "usage: estimator_replay_offline BAG [--filter paper|bias] [--initial-height H] [--start-x X] "
                 "[--start-y Y] [--start-yaw YAW] [--verbose] [--max-gap S] [--no-laser] [--laser-velocity] "
                 "[--no-laser-height] [--heading-smoothing-s S] [--no-rescale] [--recorded] [--floor H] [--no-range] "
                 "[--range-offset M] [--skip-any-gated] [--climb-leak-tau S] [--height-rel-sigma R] [--laser-sigma-fraction F]\n");
    return 2;
  }
  estimator::EstimatorConfig c;
  c.initial_height = 1.5;
  double sx = 0.0, sy = 0.0, syaw = 0.0;
  bool verbose = false, recorded = false, rescale_flow = true;
  double laser_yaw = 0.0;
  double range_offset = 0.0;
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    const bool more = i + 1 < argc;
    if (a == "--filter" && more) c.filter = std::string(argv[++i]) == "paper" ? estimator::FilterType::kPaper
                                                                               : estimator::FilterType::kBias;
    else if (a == "--initial-height" && more) c.initial_height = std::stod(argv[++i]);
    else if (a == "--start-x" && more) sx = std::stod(argv[++i]);
    else if (a == "--start-y" && more) sy = std::stod(argv[++i]);
    else if (a == "--start-yaw" && more) syaw = std::stod(argv[++i]);
    else if (a == "--verbose") verbose = true;
    else if (a == "--no-laser") c.use_laser = false;
    else if (a == "--no-rescale") rescale_flow = false;
    else if (a == "--laser-velocity") c.laser_position = false;
    else if (a == "--no-laser-height") c.laser_flow_height = false;
    else if (a == "--heading-smoothing-s" && more) c.heading_smoothing_s = std::stod(argv[++i]);
    else if (a == "--recorded") recorded = true;
    else if (a == "--no-range") c.use_range = false;
    else if (a == "--floor" && more) {  // as sim.launch / onboard.launch floor:=true floor_height:=H
      c.use_floor = true;
      c.floor_height_m = std::stod(argv[++i]);
    }
    else if (a == "--skip-any-gated") c.scale_steady_laser_offset = false;
    else if (a == "--laser-mount-yaw-deg" && more) laser_yaw = std::stod(argv[++i]) * M_PI / 180.0;
    else if (a == "--laser-jump-window" && more) c.laser_jump_window_s = std::stod(argv[++i]);
    else if (a == "--laser-jump-reanchor" && more) c.laser_jump_reanchor_rejections = std::stoi(argv[++i]);
    else if (a == "--range-offset" && more) range_offset = std::stod(argv[++i]);
    else if (a == "--max-gap" && more) c.max_gap_s = std::stod(argv[++i]);  // e.g. across a recorder's drop
    else if (a == "--climb-leak-tau" && more) c.climb_leak_tau_s = std::stod(argv[++i]);
    else if (a == "--height-rel-sigma" && more) c.scale_height_rel_sigma = std::stod(argv[++i]);
    else if (a == "--laser-sigma-fraction" && more) c.scale_laser_sigma_fraction = std::stod(argv[++i]);
    else {
      std::fprintf(stderr, "estimator_replay_offline: unknown argument '%s'\n", a.c_str());
      return 2;
    }
  }
  rosbag::Bag bag;
  try {
    bag.open(argv[1], rosbag::bagmode::Read);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "estimator_replay_offline: %s\n", e.what());
    return 1;
  }
  estimator::StateEstimator est(c);
  // Estimates by tick (ms), in the map frame (ENU): p_map = T + Rz p_odom.
  const Eigen::Matrix3d Rz = Eigen::AngleAxisd(syaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d T(sx, sy, 0.0);
  struct State {
    Eigen::Vector3d p, v;  // ENU in map [m], [m/s]
    double yaw;            // ENU in map [rad]
  };
  std::map<long, State> outs, truths;
  struct Item {
    double key;
    int order;
    std::size_t seq;
  };
  std::vector<Item> items;
  std::deque<rosbag::MessageInstance> msgs;
  double last_flow = -1.0;
  for (const rosbag::MessageInstance& m : rosbag::View(bag)) {
    double key = m.getTime().toSec();
    int order = 3;
    if (auto i = m.instantiate<sensor_msgs::Imu>()) {
      key = i->header.stamp.toSec();
      order = 1;
    } else if (auto b = m.instantiate<sensor_msgs::FluidPressure>()) {
      key = b->header.stamp.toSec();
      order = 2;
    } else if (auto f = m.instantiate<geometry_msgs::TwistWithCovarianceStamped>()) {
      const double st = f->header.stamp.toSec();
      key = last_flow > 0.0 && st - last_flow < 0.1 ? st + 0.5 * (st - last_flow) : st + 1.0 / 60.0;
      last_flow = st;
      order = 0;
    } else if (auto o = m.instantiate<nav_msgs::Odometry>()) {
      key = o->header.stamp.toSec();
      if (o->header.frame_id != "map" && o->header.frame_id != "odom") key += 0.005;  // laser odometry: after its match
    } else if (auto r = m.instantiate<sensor_msgs::Range>()) {
      key = r->header.stamp.toSec() + 0.004;  // with its scan (the mirror's beams), before the laser odometry
    } else {
      continue;
    }
    items.push_back({key, order, items.size()});
    msgs.push_back(m);
  }
  // The flow scaled its angular rate by the live estimate's height (odom in the bag): rescale it
  // by this replay's height, as the flow would have (closing the laser/flow height loop).
  std::vector<std::pair<double, double>> live_h;
  for (const rosbag::MessageInstance& m : msgs)
    if (auto o = m.instantiate<nav_msgs::Odometry>())
      if (o->header.frame_id == "odom") live_h.emplace_back(o->header.stamp.toSec(), o->pose.pose.position.z);
  std::sort(live_h.begin(), live_h.end());
  auto liveHeight = [&](double t) {
    auto it = std::lower_bound(live_h.begin(), live_h.end(), std::make_pair(t, -1e300));
    if (it == live_h.begin()) return live_h.empty() ? 0.0 : it->second;
    return (it - 1)->second;  // the last one published before the frame
  };
  std::sort(items.begin(), items.end(), [](const Item& a, const Item& b) {
    if (std::abs(a.key - b.key) > 1e-7) return a.key < b.key;
    return a.order != b.order ? a.order < b.order : a.seq < b.seq;
  });
  for (const Item& it : items) {
    const rosbag::MessageInstance& m = msgs[it.seq];
    if (recorded) {
      const auto o = m.instantiate<nav_msgs::Odometry>();
      if (o && o->header.frame_id == "odom") {
        const auto& q = o->pose.pose.orientation;
        const auto& p = o->pose.pose.position;
        const auto& l = o->twist.twist.linear;
        const Eigen::Quaterniond qe = Eigen::Quaterniond(q.w, q.x, q.y, q.z).normalized();
        outs[std::lround(o->header.stamp.toSec() * 1000)] = {T + Rz * Eigen::Vector3d(p.x, p.y, p.z),
                                                             Rz * (qe * Eigen::Vector3d(l.x, l.y, l.z)),
                                                             frames::quaternionToYaw(qe) + syaw};
        continue;
      }
      if (!o) continue;
    }
    if (auto i = m.instantiate<sensor_msgs::Imu>()) {
      estimator::ImuSample s;
      s.t = i->header.stamp.toSec();
      const auto& q = i->orientation;
      s.q_ned_frd = frames::enuFluToNedFrd(Eigen::Quaterniond(q.w, q.x, q.y, q.z));
      const auto& a = i->linear_acceleration;
      s.specific_force_frd = frames::fluToFrd(Eigen::Vector3d(a.x, a.y, a.z));
      const auto& g = i->angular_velocity;
      s.angular_velocity_frd = frames::fluToFrd(Eigen::Vector3d(g.x, g.y, g.z));
      const auto r = est.addImu(s);
      if (r.reset && verbose) std::printf("reset at %.3f\n", s.t);
      if (r.tick) {
        const auto& o = est.output();
        outs[std::lround(o.t * 1000)] = {T + Rz * frames::nedToEnu(o.position_ned), Rz * frames::nedToEnu(o.velocity_ned),
                                         frames::quaternionToYaw(frames::nedFrdToEnuFlu(o.q_ned_frd)) + syaw};
      }
    } else if (auto b = m.instantiate<sensor_msgs::FluidPressure>()) {
      est.addBaro(b->header.stamp.toSec(), b->fluid_pressure);
    } else if (auto rg = m.instantiate<sensor_msgs::Range>()) {
      estimator::RangeSample r;
      r.t = rg->header.stamp.toSec();
      r.range_m = rg->range;
      r.min_range_m = rg->min_range;
      r.max_range_m = rg->max_range;
      r.offset_m = range_offset;
      est.addRange(r);
    } else if (auto f = m.instantiate<geometry_msgs::TwistWithCovarianceStamped>()) {
      estimator::FlowSample fs = estimator::flowSampleFromTwist(*f);
      const double h_live = liveHeight(fs.t), h_now = -est.output().position_ned.z();
      if (rescale_flow && h_live > 0.3 && h_now > 0.3) {
        fs.velocity_frd *= h_now / h_live;
        fs.climb_frd *= h_now / h_live;
      }
      est.addFlow(fs);
    } else if (auto o = m.instantiate<nav_msgs::Odometry>()) {
      if (o->header.frame_id != "map" && o->header.frame_id != "odom") {  // laser odometry
        estimator::LaserSample ls = estimator::laserSampleFromOdometry(*o);
        if (laser_yaw != 0.0) {  // the laser's axes turned by the mount's yaw, into the body's
          const Eigen::Matrix2d Ry = Eigen::Rotation2Dd(laser_yaw).toRotationMatrix();
          ls.velocity_flu = Ry * ls.velocity_flu;
          ls.covariance = Ry * ls.covariance * Ry.transpose();
          ls.position = Ry * ls.position;
          ls.position_covariance = Ry * ls.position_covariance * Ry.transpose();
        }
        est.addLaser(ls);
        continue;
      }
      if (o->header.frame_id != "map") continue;  // ground truth only
      const auto& q = o->pose.pose.orientation;
      const auto& p = o->pose.pose.position;
      const auto& l = o->twist.twist.linear;
      const Eigen::Quaterniond qe = Eigen::Quaterniond(q.w, q.x, q.y, q.z).normalized();
      truths[std::lround(o->header.stamp.toSec() * 1000)] = {Eigen::Vector3d(p.x, p.y, p.z),
                                                             qe * Eigen::Vector3d(l.x, l.y, l.z), frames::quaternionToYaw(qe)};
    }
  }
  estimator::EstimatorScore score;
  // Heading: estimate - truth, RMS and at the last pair [deg].
  double yaw_sq = 0.0, yaw_last = NAN;
  std::size_t yaw_n = 0;
  for (const auto& t : truths) {
    const auto it = outs.find(t.first);
    if (it == outs.end()) continue;
    const State &e = it->second, &g = t.second;
    score.add(t.first * 1e-3, frames::enuToNed(e.p), frames::enuToNed(e.v), frames::enuToNed(g.p), frames::enuToNed(g.v));
    yaw_last = std::remainder(e.yaw - g.yaw, 2.0 * M_PI) * 180.0 / M_PI;
    yaw_sq += yaw_last * yaw_last;
    ++yaw_n;
    if (verbose && t.first % (t.first < 12000 ? 250 : 1000) == 0)
      std::printf("t %7.2f  velocity error %.3f m/s  height error %+.3f m  horizontal error %.3f m\n", t.first * 1e-3,
                  (e.v - g.v).head<2>().norm(), e.p.z() - g.p.z(), (e.p - g.p).head<2>().norm());
  }
  const auto& k = est.counters();
  std::printf("%s filter: %zu pairs, %.1f m flown: est_height_rmse_m %.4f est_velocity_rmse_mps %.4f drift_percent %.3f "
              "position_drift_m %.3f ate_rmse_m %.3f\n",
              c.filter == estimator::FilterType::kPaper ? "paper" : "bias", score.samples(), score.distance(),
              score.heightRmse(), score.velocityRmse(), score.driftPercent(), score.positionDrift(), score.ateRmse());
  std::printf("heading: yaw_error_deg rms %.3f, final %.3f (ENU yaw in map - truth yaw)\n",
              yaw_n ? std::sqrt(yaw_sq / yaw_n) : NAN, yaw_last);
  std::printf("counters: ticks %lu imu %lu baro %lu flow %lu | gated baro %lu flow %lu | forced baro %lu flow %lu | "
              "non-finite %lu dt<=0 %lu backwards %lu too old %lu resets %lu\n",
              (unsigned long)k.ticks, (unsigned long)k.imu, (unsigned long)k.baro, (unsigned long)k.flow,
              (unsigned long)k.baro_gate_rejections, (unsigned long)k.flow_gate_rejections, (unsigned long)k.baro_forced,
              (unsigned long)k.flow_forced, (unsigned long)k.non_finite, (unsigned long)k.non_positive_dt,
              (unsigned long)k.backwards, (unsigned long)k.too_old, (unsigned long)k.resets);
  std::printf("laser: samples %lu gaps %lu gated %lu forced %lu anchors %lu (weak %lu, weak positions %lu) | laser/flow heights %lu gated %lu | "
              "heading gated %lu | range %lu out of limits %lu gated %lu forced %lu | laser/flow heights skipped: range %lu, laser gated %lu, laser weak %lu | baro offset %+.3f m, flow scale %.3f\n"
              "laser/flow heights forced %lu | laser positions forced %lu, re-anchors after a jump %lu | climb rates %lu, leak per m/s forward %+.4f right %+.4f\n",
              (unsigned long)k.laser, (unsigned long)k.laser_gaps, (unsigned long)k.laser_gate_rejections,
              (unsigned long)k.laser_forced, (unsigned long)k.laser_anchors, (unsigned long)k.laser_weak_reanchors,
              (unsigned long)k.laser_weak_positions, (unsigned long)k.scale_heights,
              (unsigned long)k.scale_gate_rejections, (unsigned long)k.heading_rejections, (unsigned long)k.range,
              (unsigned long)k.range_out_of_limits, (unsigned long)k.range_gate_rejections, (unsigned long)k.range_forced,
              (unsigned long)k.scale_skipped_range, (unsigned long)k.scale_skipped_laser_gated,
              (unsigned long)k.scale_skipped_weak, est.output().baro_offset,
              est.output().flow_scale, (unsigned long)k.scale_forced, (unsigned long)k.laser_position_forced, (unsigned long)k.laser_jump_reanchors, (unsigned long)k.climb, est.output().climb_leak.x(),
              est.output().climb_leak.y());
  return 0;
}
