// bag_laser_odom: runs the scan matcher alone on a recorded flight (sensor_msgs/LaserScan, the
// AHRS for levelling and de-skew, converted as LaserOdomNodelet converts them: scan_msg.h) and
// scores its heading against the bag's ground truth: the chain's yaw error at the end and its
// largest, and the yaw error of each match against its keyframe.
//   bag_laser_odom BAG [--scan /scan] [--imu /imu/data] [--truth /ground_truth/odom]
//                  [--skip-beams N] [--keyframe-distance-m 2] [--keyframe-angle-deg 30]
//                  [--keyframe-age-s 20] [--keyframe-min-overlap 0.4] [--no-symmetric]
//                  [--no-level] [--no-deskew] [--truth-shift-s 0] [--csv out.csv]
//                  [--odom /odom] [--no-floor] [--laser-above-base-m 0.1] [--profile-step-m 0.05]
//                  [--no-prior] [--max-normal-angle-deg 45] [--out-bag OUT.bag] [--no-lever]
//                  [--use-mount-rotation]
// The floor a tilted scan sees is dropped as the nodelet drops it, with the height of --odom; the
// odom's velocity is the guess along a degenerate match's weak axis, as in the nodelet
// (--no-prior: without it). The laser --laser-above-base-m over the body is its lever arm, taken
// out of the reported motion as the nodelet takes it (--no-lever: the laser's own). --out-bag: a
// copy of the bag with laser_odom/odom (and without laser_odom/status) from this run, for
// estimator_replay_offline. --use-mount-rotation: the laser's mount rotation from the bag's
// /tf_static (base_link <- the scan's frame) turns the points, as the nodelet's use_mount_rotation.
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <nav_msgs/Odometry.h>
#include <tf2_msgs/TFMessage.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "uav_indoor_nav/laser_odom/scan_matcher.h"
#include "uav_indoor_nav/laser_odom/scan_msg.h"

using namespace uav_indoor_nav::laser_odom;

namespace {
struct Stamped {
  double t;
  double v;
};
}  // namespace

int main(int argc, char** argv) {
  std::string bag_path, scan_topic = "/scan", imu_topic = "/imu/data", truth_topic = "/ground_truth/odom", csv;
  std::string out_bag, laser_odom_topic = "/laser_odom/odom";
  int skip_beams = 0;
  double truth_shift = 0.0;
  bool level = true, deskew = true, floor = true, prior = true, lever = true, mount_rotation = false;
  std::string odom_topic = "/odom";
  double laser_above_base = 0.1;
  const double height_max_age_s = 0.5;  // as LaserOdomNodelet's ~height_max_age_s default
  MatcherConfig mc;
  KeyframeConfig kc;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "bag_laser_odom: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--scan") scan_topic = next();
    else if (a == "--imu") imu_topic = next();
    else if (a == "--truth") truth_topic = next();
    else if (a == "--skip-beams") skip_beams = std::atoi(next().c_str());
    else if (a == "--keyframe-distance-m") kc.max_distance_m = std::atof(next().c_str());
    else if (a == "--keyframe-angle-deg") kc.max_angle_rad = std::atof(next().c_str()) * M_PI / 180.0;
    else if (a == "--keyframe-age-s") kc.max_age_s = std::atof(next().c_str());
    else if (a == "--keyframe-min-overlap") kc.min_overlap = std::atof(next().c_str());
    else if (a == "--truth-shift-s") truth_shift = std::atof(next().c_str());
    else if (a == "--no-symmetric") kc.symmetric = false;
    else if (a == "--no-level") level = false;
    else if (a == "--no-deskew") deskew = false;
    else if (a == "--csv") csv = next();
    else if (a == "--out-bag") out_bag = next();
    else if (a == "--odom") odom_topic = next();
    else if (a == "--no-floor") floor = false;
    else if (a == "--no-prior") prior = false;
    else if (a == "--no-lever") lever = false;
    else if (a == "--use-mount-rotation") mount_rotation = true;
    else if (a == "--laser-above-base-m") laser_above_base = std::atof(next().c_str());
    else if (a == "--profile-step-m") mc.profile_step_m = std::atof(next().c_str());
    else if (a == "--max-normal-angle-deg") mc.max_normal_angle_rad = std::atof(next().c_str()) * M_PI / 180.0;
    else if (a[0] != '-' && bag_path.empty()) bag_path = a;
    else {
      std::fprintf(stderr, "bag_laser_odom: unknown argument %s\n", a.c_str());
      return 2;
    }
  }
  if (bag_path.empty()) {
    std::fprintf(stderr, "usage: bag_laser_odom BAG [--scan T] [--imu T] [--truth T] [--skip-beams N] "
                         "[--keyframe-distance-m D] [--keyframe-angle-deg A] [--keyframe-age-s S] [--keyframe-min-overlap F] "
                         "[--no-symmetric] [--no-level] [--no-deskew] [--truth-shift-s S] [--csv out.csv] "
                         "[--odom T] [--no-floor] [--laser-above-base-m H] [--no-prior] [--max-normal-angle-deg A] [--out-bag B] "
                         "[--no-lever] [--use-mount-rotation]\n");
    return 2;
  }
  rosbag::Bag bag;
  try {
    bag.open(bag_path, rosbag::bagmode::Read);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bag_laser_odom: cannot open %s: %s\n", bag_path.c_str(), e.what());
    return 1;
  }
  // Truth first (its yaw at any scan stamp, interpolated on the unwrapped angle).
  std::vector<Stamped> truth;
  {
    rosbag::View v(bag, rosbag::TopicQuery(truth_topic));
    double last = 0.0;
    for (const rosbag::MessageInstance& m : v) {
      auto o = m.instantiate<nav_msgs::Odometry>();
      if (!o) continue;
      const auto& q = o->pose.pose.orientation;
      double y = uav_indoor_nav::frames::quaternionToYaw(Eigen::Quaterniond(q.w, q.x, q.y, q.z));
      if (!truth.empty()) y = last + wrapAngle(y - last);
      last = y;
      truth.push_back({o->header.stamp.toSec(), y});
    }
  }
  if (truth.size() < 2) {
    std::fprintf(stderr, "bag_laser_odom: %s has no %s (nav_msgs/Odometry) to score against\n", bag_path.c_str(),
                 truth_topic.c_str());
    return 1;
  }
  auto truthYaw = [&](double t) {
    auto it = std::lower_bound(truth.begin(), truth.end(), t, [](const Stamped& s, double x) { return s.t < x; });
    if (it == truth.begin()) return it->v;
    if (it == truth.end()) return truth.back().v;
    const Stamped& a = *(it - 1);
    const Stamped& b = *it;
    return a.v + (b.v - a.v) * (t - a.t) / (b.t - a.t);
  };
  Eigen::Matrix3d mount = Eigen::Matrix3d::Identity();
  if (mount_rotation) {
    // The scan's own frame, as the nodelet looks it up (base_link <- header.frame_id).
    std::string laser_frame;
    for (const rosbag::MessageInstance& m : rosbag::View(bag, rosbag::TopicQuery(scan_topic))) {
      if (auto msg = m.instantiate<sensor_msgs::LaserScan>()) laser_frame = msg->header.frame_id;
      break;
    }
    bool found = false;
    rosbag::View tv(bag, rosbag::TopicQuery("/tf_static"));
    for (const rosbag::MessageInstance& m : tv) {
      auto tf = m.instantiate<tf2_msgs::TFMessage>();
      if (!tf) continue;
      for (const auto& t : tf->transforms) {
        if (found || t.header.frame_id != "base_link" || t.child_frame_id != laser_frame) continue;
        const auto& q = t.transform.rotation;
        mount = Eigen::Quaterniond(q.w, q.x, q.y, q.z).normalized().toRotationMatrix();
        found = true;
      }
    }
    if (!found) {
      std::fprintf(stderr, "bag_laser_odom: --use-mount-rotation: %s has no /tf_static base_link <- '%s' (the frame of %s)\n",
                   bag_path.c_str(), laser_frame.c_str(), scan_topic.c_str());
      return 1;
    }
    std::printf("bag_laser_odom: mount rotation from /tf_static, %.3f deg\n",
                Eigen::AngleAxisd(mount).angle() * 180.0 / M_PI);
  }
  LaserOdometry odo(mc, kc);
  ImuLevelling imu;
  bool have_imu = false;
  std::ofstream out;
  if (!csv.empty()) {
    out.open(csv);
    out << "t,chain_yaw_error_deg,match_yaw_error_deg,new_keyframe,status,overlap,x,y,floor_points,"
           "match_sigma_x,match_sigma_y,profile_ratio\n";
  }
  double yaw0 = NAN, truth0 = NAN, last_yaw = 0.0, kf_truth = NAN;
  std::vector<double> match_err;
  double chain = 0.0, max_chain = 0.0;
  int scans = 0, unusable = 0, keyframes = 0;
  double height = NAN, height_t = -1e9;
  Eigen::Vector2d odom_v = Eigen::Vector2d::Zero();  // odom twist (base frame; the laser's yaw in it taken as 0)
  int floor_points = 0;
  std::vector<std::pair<ros::Time, nav_msgs::Odometry>> odom_out;
  rosbag::View v(bag, rosbag::TopicQuery(std::vector<std::string>{scan_topic, imu_topic, odom_topic}));
  for (const rosbag::MessageInstance& m : v) {
    if (auto msg = m.instantiate<sensor_msgs::Imu>()) {
      if (imuLevelling(*msg, &imu)) have_imu = true;
      continue;
    }
    if (auto msg = m.instantiate<nav_msgs::Odometry>()) {
      if (std::isfinite(msg->pose.pose.position.z)) {
        height = msg->pose.pose.position.z;
        height_t = msg->header.stamp.toSec();
        odom_v = Eigen::Vector2d(msg->twist.twist.linear.x, msg->twist.twist.linear.y);
      }
      continue;
    }
    auto msg = m.instantiate<sensor_msgs::LaserScan>();
    if (!msg) continue;
    Scan s = scanFromMsg(*msg);
    if (!deskew) s.time_increment = 0.0;
    for (int k = 0; k < skip_beams && k < static_cast<int>(s.ranges.size()); ++k) s.ranges[k] = NAN;
    if (have_imu) {
      s.yaw_rate = deskew ? imu.yaw_rate : 0.0;
      if (level) {
        s.roll = imu.roll;
        s.pitch = imu.pitch;
      }
    }
    const bool odom_fresh = std::abs(s.stamp - height_t) <= height_max_age_s;
    if (floor && odom_fresh) s.floor_below_m = height + laser_above_base;
    if (prior && odom_fresh && odom_v.allFinite()) s.prior_velocity = odom_v;
    if (lever) s.lever_arm = mount.transpose() * Eigen::Vector3d(0.0, 0.0, laser_above_base);
    s.mount_rotation = mount;
    const OdometryStep st = odo.addScan(s);
    if (!out_bag.empty() && st.has_increment) {
      nav_msgs::Odometry o;
      odometryMsg(st, msg->header.stamp, "laser_odom", msg->header.frame_id, &o);
      odom_out.emplace_back(m.getTime(), o);
    }
    floor_points += static_cast<int>(st.floor_points);
    ++scans;
    const double ty = truthYaw(s.stamp + truth_shift);
    if (std::isnan(yaw0)) {
      yaw0 = st.pose.yaw;
      truth0 = ty;
    }
    const double y = last_yaw + wrapAngle(st.pose.yaw - last_yaw);
    last_yaw = y;
    chain = (y - yaw0) - (ty - truth0);
    max_chain = std::max(max_chain, std::abs(chain));
    double match = NAN;
    if (st.match.usable() && !std::isnan(kf_truth)) {
      // The match's relative yaw against the truth's since the keyframe's stamp.
      match = wrapAngle(st.match.pose.yaw - (ty - kf_truth));
      match_err.push_back(std::abs(match));
    } else if (!st.new_keyframe) {
      ++unusable;
    }
    if (st.new_keyframe) {
      kf_truth = ty;
      ++keyframes;
    }
    if (out) out << s.stamp << ',' << chain * 180.0 / M_PI << ',' << match * 180.0 / M_PI << ',' << st.new_keyframe << ','
                 << toString(st.status) << ',' << st.match.overlap << ',' << st.pose.x << ',' << st.pose.y << ','
                 << st.floor_points << ',' << std::sqrt(st.match.covariance(0, 0)) << ','
                 << std::sqrt(st.match.covariance(1, 1)) << ',' << st.match.profile_ratio << '\n';
  }
  if (scans == 0) {
    std::fprintf(stderr, "bag_laser_odom: %s has no %s (sensor_msgs/LaserScan)\n", bag_path.c_str(), scan_topic.c_str());
    return 1;
  }
  if (!out_bag.empty()) {
    try {
      rosbag::Bag out(out_bag, rosbag::bagmode::Write);
      out.setCompression(rosbag::compression::LZ4);
      for (const rosbag::MessageInstance& m : rosbag::View(bag))
        if (m.getTopic() != laser_odom_topic && m.getTopic() != "/laser_odom/status") out.write(m.getTopic(), m.getTime(), m);
      for (const auto& o : odom_out) out.write(laser_odom_topic, o.first, o.second);
      std::printf("bag_laser_odom: wrote %s (%zu %s messages of this run)\n", out_bag.c_str(), odom_out.size(),
                  laser_odom_topic.c_str());
    } catch (const std::exception& e) {
      std::fprintf(stderr, "bag_laser_odom: cannot write %s: %s\n", out_bag.c_str(), e.what());
      return 1;
    }
  }
  std::sort(match_err.begin(), match_err.end());
  const std::size_t n = match_err.size();
  const double median = n ? match_err[n / 2] : NAN, p95 = n ? match_err[static_cast<std::size_t>(0.95 * (n - 1))] : NAN;
  std::printf("bag_laser_odom: %d scans, %d keyframes, %d without a match; chain yaw error final %.3f deg, "
              "max %.3f deg; match yaw error median %.4f deg, 95%% %.4f deg\n",
              scans, keyframes, unusable, chain * 180.0 / M_PI, max_chain * 180.0 / M_PI,
              median * 180.0 / M_PI, p95 * 180.0 / M_PI);
  std::printf("bag_laser_odom: %d floor returns dropped (%.1f per scan)%s\n", floor_points,
              scans > 0 ? static_cast<double>(floor_points) / scans : 0.0,
              !floor ? ", --no-floor" : std::isfinite(height) ? "" : (", no " + odom_topic + " height in the bag").c_str());
  return 0;
}
