// planner_replay: the wall follower offline on a recorded flight (flight.bag: /scan, /odom,
// /tf_static, /planner/reference). Each scan is given the latest state recorded before it, as the
// nodelet does; per scan it prints (CSV on stdout, or a summary with --summary) the planner's
// status and debug fields and the recorded reference's velocity beside the replayed one, so a
// planner change can be tried on the scans of a flight that went wrong.
//
//   planner_replay BAG [--side left|right] [--literal] [--from T] [--to T] [--summary]
//                      [--set name=value ...]   (passage_centring, clearance_check, ... 0/1 or numbers)
//
// The replay is open loop (the recorded states do not answer the replayed references): it
// reproduces the flight's references where the planner is unchanged, and shows where a change
// would first command something else.
#include <geometry_msgs/TransformStamped.h>
#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/LaserScan.h>
#include <tf2/utils.h>
#include <tf2_msgs/TFMessage.h>
#include <uav_indoor_nav/Reference.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <string>

#include "uav_indoor_nav/common/frames.h"
#include "uav_indoor_nav/planner/scan_view_msg.h"
#include "uav_indoor_nav/planner/wall_follow.h"

namespace pl = uav_indoor_nav::planner;

namespace {

int usage(const char* why) {
  std::fprintf(stderr,
               "planner_replay: %s\nusage: planner_replay BAG [--side left|right] [--literal] [--from T] [--to T] "
               "[--summary] [--set name=value ...]\n",
               why);
  return 2;
}

// Boolean and numeric parameters that --set may change (names as in WallFollowParams).
bool setParam(pl::WallFollowParams& p, const std::string& kv) {
  const auto eq = kv.find('=');
  if (eq == std::string::npos) return false;
  const std::string k = kv.substr(0, eq);
  char* end = nullptr;
  const double v = std::strtod(kv.c_str() + eq + 1, &end);
  if (end == kv.c_str() + eq + 1 || *end != '\0' || !std::isfinite(v)) return false;
  std::map<std::string, bool*> flags{{"gap_closing", &p.gap_closing},       {"clearance_check", &p.clearance_check},
                                     {"passage_centring", &p.passage_centring}, {"orbit_escape", &p.orbit_escape},
                                     {"stuck_recovery", &p.stuck_recovery}, {"junction_turns", &p.junction_turns},
                                     {"stall_escape", &p.stall_escape},     {"corner_handling", &p.corner_handling}};
  std::map<std::string, double*> nums{{"standoff", &p.standoff},           {"centring_gain", &p.centring_gain},
                                      {"clearance_margin", &p.clearance_margin}, {"reaction_time", &p.reaction_time},
                                      {"max_decel", &p.max_decel},         {"max_speed", &p.max_speed},
                                      {"body_radius", &p.body_radius},     {"velocity_bandwidth", &p.velocity_bandwidth},
                                      {"max_lead", &p.max_lead}};
  if (flags.count(k)) return *flags[k] = v != 0.0, true;
  if (nums.count(k)) return *nums[k] = v, true;
  return false;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) return usage("no bag given");
  std::string bag_path = argv[1];
  pl::WallFollowParams p;
  double from = -1e18, to = 1e18;
  bool summary = false;
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&](const char* what) -> const char* {
      if (i + 1 >= argc) {
        usage((std::string(what) + " needs a value").c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--side") {
      const std::string s = next("--side");
      if (s != "left" && s != "right") return usage("--side is left or right");
      p.side = s == "right" ? pl::Side::kRight : pl::Side::kLeft;
    } else if (a == "--literal") {
      p.literal = true;
    } else if (a == "--from") {
      from = std::atof(next("--from"));
    } else if (a == "--to") {
      to = std::atof(next("--to"));
    } else if (a == "--summary") {
      summary = true;
    } else if (a == "--set") {
      const std::string kv = next("--set");
      if (!setParam(p, kv)) return usage(("--set " + kv + ": unknown name or not a number").c_str());
    } else {
      return usage(("unknown argument " + a).c_str());
    }
  }
  rosbag::Bag bag;
  try {
    bag.open(bag_path, rosbag::bagmode::Read);
  } catch (const rosbag::BagException& e) {
    std::fprintf(stderr, "planner_replay: cannot open %s: %s\n", bag_path.c_str(), e.what());
    return 1;
  }
  pl::WallFollower planner(p);
  // Counts from the bag's index (no message is read).
  const std::size_t scans = rosbag::View(bag, rosbag::TopicQuery("/scan")).size();
  const std::size_t odoms = rosbag::View(bag, rosbag::TopicQuery("/odom")).size();
  if (scans == 0 || odoms == 0) {
    std::fprintf(stderr, "planner_replay: %s has %zu messages on /scan and %zu on /odom; it needs both\n",
                 bag_path.c_str(), scans, odoms);
    return 1;
  }
  nav_msgs::Odometry::ConstPtr odom;
  std::map<std::string, pl::LaserMount> mounts;  // base_link -> frame, from /tf_static
  bool mount_known = false;
  std::string mount_frame;
  // Recorded references by stamp (the nodelet stamps each with its scan's stamp).
  std::map<double, Eigen::Vector2d> recorded;
  for (const auto& m : rosbag::View(bag, rosbag::TopicQuery("/planner/reference")))
    if (auto r = m.instantiate<uav_indoor_nav::Reference>())
      recorded[r->header.stamp.toSec()] = Eigen::Vector2d(r->velocity.x, r->velocity.y);
  if (!summary)
    std::printf("t,x,y,yaw,status,passage_width,front_clearance,nearest,clearance_limited,stalled,"
                "req_vx,req_vy,cmd_vx,cmd_vy,ref_vx,ref_vy,rec_vx,rec_vy\n");
  std::map<std::string, int> status_scans;
  std::size_t compared = 0, differ = 0, limited = 0;
  double max_diff = 0.0;
  std::string last_status;
  for (const auto& m : rosbag::View(bag, rosbag::TopicQuery({"/scan", "/odom", "/tf_static"}))) {
    if (m.getTopic() == "/tf_static") {
      if (auto tf = m.instantiate<tf2_msgs::TFMessage>())
        for (const auto& t : tf->transforms)
          if (t.header.frame_id == "base_link") {
            pl::LaserMount mount;
            mount.x = t.transform.translation.x;
            mount.y = t.transform.translation.y;
            mount.yaw = tf2::getYaw(t.transform.rotation);
            mounts[t.child_frame_id] = mount;
          }
      continue;
    }
    if (m.getTopic() == "/odom") {
      odom = m.instantiate<nav_msgs::Odometry>();
      continue;
    }
    if (m.getTopic() != "/scan" || !odom) continue;
    auto scan = m.instantiate<sensor_msgs::LaserScan>();
    if (!scan) continue;
    if (!mount_known || mount_frame != scan->header.frame_id) {
      const auto mt = mounts.find(scan->header.frame_id);
      planner.setMount(mt != mounts.end() ? mt->second : pl::LaserMount{});
      mount_known = mt != mounts.end();
      mount_frame = scan->header.frame_id;
    }
    const double t = scan->header.stamp.toSec();
    pl::PlannerState st;
    const auto& pp = odom->pose.pose;
    st.position = Eigen::Vector3d(pp.position.x, pp.position.y, pp.position.z);
    st.yaw = uav_indoor_nav::frames::quaternionToYaw({pp.orientation.w, pp.orientation.x, pp.orientation.y, pp.orientation.z});
    const auto& tw = odom->twist.twist.linear;
    const double c = std::cos(st.yaw), s = std::sin(st.yaw);
    st.velocity = Eigen::Vector3d(c * tw.x - s * tw.y, s * tw.x + c * tw.y, tw.z);
    const pl::PlannerReference r = planner.update(t, pl::scanView(*scan), st);
    if (t < from || t > to) continue;
    const auto& d = planner.debug();
    std::string status = pl::toString(d.status_mode);
    ++status_scans[status];
    if (d.clearance_limited) ++limited;
    Eigen::Vector2d rec(NAN, NAN);
    const auto it = recorded.find(t);
    if (it != recorded.end()) {
      rec = it->second;
      const double e = (rec - r.velocity.head<2>()).norm();
      ++compared;
      if (e > 0.02) ++differ;
      max_diff = std::max(max_diff, e);
    }
    if (summary) {
      if (status != last_status && (d.status_mode == pl::PlannerStatus::kLeaveIsland ||
                                    d.status_mode == pl::PlannerStatus::kStuckRecovery))
        std::printf("%.2f %s: %s\n", t, status.c_str(), d.reason.c_str());
      last_status = status;
      continue;
    }
    std::printf("%.3f,%.3f,%.3f,%.4f,%s,%.3f,%.3f,%.3f,%d,%d,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f\n", t,
                st.position.x(), st.position.y(), st.yaw, status.c_str(), d.passage_width, d.front_clearance,
                d.nearest, d.clearance_limited ? 1 : 0, d.stalled ? 1 : 0, d.velocity_requested.x(),
                d.velocity_requested.y(), d.velocity_body.x(), d.velocity_body.y(), r.velocity.x(), r.velocity.y(),
                rec.x(), rec.y());
  }
  if (!mount_known)
    std::fprintf(stderr, "planner_replay: no base_link -> %s in /tf_static: the laser taken at the body origin\n",
                 mount_frame.c_str());
  std::FILE* out = summary ? stdout : stderr;
  std::fprintf(out, "planner_replay: %zu scans replayed; status (scans):", scans);
  for (const auto& kv : status_scans) std::fprintf(out, " %s %d", kv.first.c_str(), kv.second);
  std::fprintf(out, "\nplanner_replay: clearance-limited %zu; against the recorded references: %zu compared, %zu differ "
               "by more than 0.02 m/s, largest %.3f m/s\n",
               limited, compared, differ, max_diff);
  return 0;
}
