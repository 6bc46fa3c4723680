// make_estimator_bag: writes a synthetic flight (estimator/synthetic_flight.h) as a bag with the
// simulator's topics and conventions (docs/CONTRACT.md): imu/data (ENU/FLU attitude, FLU specific
// force), baro/pressure, flow/twist (body FLU, stamped mid-frame, recorded at arrival) and
// ground_truth/odom (map -> base_link_truth, twist in the body). Times are offset by 1000 s.
//   make_estimator_bag --out file.bag [--duration 64] [--seed 31] [--hover] [--flow-cut START LEN]
// or, for a simulator bag recorded before the flow nodelet existed:
//   make_estimator_bag --out file.bag --flow-from-bag sim.bag [--seed 31]
// copies imu/data, baro/pressure, ground_truth/odom and adds flow/twist made from the ground
// truth: per camera frame (camera/camera_info stamps), the mean true body velocity over the
// frame interval plus the synthetic flow noise (white + outliers), stamped at the middle of the
// interval and recorded at the frame end (as FlowNodelet would publish it). If the bag holds
// FlowNodelet's own flow/twist, that is copied instead (recorded at its frame end).
#include <geometry_msgs/TwistWithCovarianceStamped.h>
#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/CameraInfo.h>

#include <algorithm>
#include <random>
#include <sensor_msgs/FluidPressure.h>
#include <sensor_msgs/Imu.h>

#include <cstdio>
#include <cstring>
#include <string>

#include "uav_indoor_nav/common/frames.h"
#include "uav_indoor_nav/estimator/synthetic_flight.h"

using namespace uav_indoor_nav;

namespace {
constexpr double kOffset = 1000.0;  // [s] ROS time of the take-off
geometry_msgs::Quaternion toMsg(const Eigen::Quaterniond& q) {
  geometry_msgs::Quaternion m;
  m.w = q.w();
  m.x = q.x();
  m.y = q.y();
  m.z = q.z();
  return m;
}
geometry_msgs::Vector3 toMsg(const Eigen::Vector3d& v) {
  geometry_msgs::Vector3 m;
  m.x = v.x();
  m.y = v.y();
  m.z = v.z();
  return m;
}
// Copies a bag in time order into a compressed one. A bag written out of time order (the copied
// topics first, the flow after them) keeps each part in its own chunks; rosbag play then
// decompresses a chunk per message and cannot keep up even at 1x (a full core, messages late).
int writeSorted(const std::string& unsorted, const std::string& out) {
  try {
    rosbag::Bag src(unsorted, rosbag::bagmode::Read), dst(out, rosbag::bagmode::Write);
    dst.setCompression(rosbag::compression::BZ2);
    for (const rosbag::MessageInstance& m : rosbag::View(src)) dst.write(m.getTopic(), m.getTime(), m);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "make_estimator_bag: cannot write %s: %s\n", out.c_str(), e.what());
    return 1;
  }
  std::remove(unsorted.c_str());
  return 0;
}

int flowFromBag(const std::string& in, const std::string& out, std::uint32_t seed) {
  const estimator::SyntheticNoise noise;
  rosbag::Bag src, dst;
  const std::string unsorted = out + ".unsorted";
  try {
    src.open(in, rosbag::bagmode::Read);
    dst.open(unsorted, rosbag::bagmode::Write);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "make_estimator_bag: %s\n", e.what());
    return 1;
  }
  std::vector<std::pair<double, Eigen::Vector3d>> truth_v;  // (stamp, body FLU velocity)
  std::vector<double> frames;
  std::vector<geometry_msgs::TwistWithCovarianceStamped> recorded_flow;  // FlowNodelet's, if recorded
  std::size_t copied = 0;
  // Record times = the stamps, in the simulator's publishing order at one instant (flow, IMU,
  // baro, truth): the lockstepped simulator publishes each message at its stamp, while
  // rosbag record's receipt times interleave the topics at random.
  const ros::Duration us(0, 1000);
  for (const rosbag::MessageInstance& m : rosbag::View(src)) {
    const std::string& topic = m.getTopic();
    const std::string t = topic[0] == '/' ? topic.substr(1) : topic;
    if (t == "imu/data") {
      const auto i = m.instantiate<sensor_msgs::Imu>();
      dst.write(t, i->header.stamp, *i);
      ++copied;
    } else if (t == "baro/pressure") {
      const auto b = m.instantiate<sensor_msgs::FluidPressure>();
      dst.write(t, b->header.stamp + us, *b);
      ++copied;
    } else if (t == "ground_truth/odom") {
      const auto o = m.instantiate<nav_msgs::Odometry>();
      dst.write(t, o->header.stamp + us + us, *o);
      ++copied;
      const auto& l = o->twist.twist.linear;
      truth_v.emplace_back(o->header.stamp.toSec(), Eigen::Vector3d(l.x, l.y, l.z));
    } else if (t == "camera/camera_info") {
      frames.push_back(m.instantiate<sensor_msgs::CameraInfo>()->header.stamp.toSec());
    } else if (t == "flow/twist") {
      recorded_flow.push_back(*m.instantiate<geometry_msgs::TwistWithCovarianceStamped>());
    }
  }
  std::sort(truth_v.begin(), truth_v.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::sort(frames.begin(), frames.end());
  if (!recorded_flow.empty()) {
    // The bag has FlowNodelet's own flow/twist: keep it, at the end of its frame interval
    // (the first camera frame at or after the mid-frame stamp), before that frame's IMU.
    for (const auto& f : recorded_flow) {
      const double st = f.header.stamp.toSec();
      const auto it = std::lower_bound(frames.begin(), frames.end(), st);
      const double arrival = it == frames.end() ? st : *it;
      dst.write("flow/twist", ros::Time(arrival) - us, f);
    }
    dst.close();
    if (writeSorted(unsorted, out) != 0) return 1;
    std::printf("make_estimator_bag: %zu messages and %zu recorded flow/twist copied -> %s\n", copied,
                recorded_flow.size(), out.c_str());
    return 0;
  }
  std::mt19937 rng(seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  std::size_t flows = 0;
  for (std::size_t k = 1; k < frames.size(); ++k) {
    const double t1 = frames[k - 1], t2 = frames[k];
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    int n = 0;
    for (const auto& tv : truth_v)
      if (tv.first > t1 - 1e-9 && tv.first <= t2 + 1e-9) {
        sum += tv.second;
        ++n;
      }
    if (n == 0) continue;
    Eigen::Vector3d v = sum / n;
    v.head<2>() += noise.flow_white * Eigen::Vector2d(gauss(rng), gauss(rng));
    if (uni(rng) < noise.flow_outlier_probability)
      v.head<2>() += noise.flow_outlier * Eigen::Vector2d(gauss(rng) > 0 ? 1 : -1, gauss(rng) > 0 ? 1 : -1);
    geometry_msgs::TwistWithCovarianceStamped f;
    f.header.stamp = ros::Time(0.5 * (t1 + t2));
    f.header.frame_id = "base_link";
    f.twist.twist.linear.x = v.x();
    f.twist.twist.linear.y = v.y();
    f.twist.covariance[0] = f.twist.covariance[7] = noise.flow_white * noise.flow_white;
    f.twist.covariance[14] = 1e6;  // z not measured
    dst.write("flow/twist", ros::Time(t2) - us, f);  // answered before the simulator goes on
    ++flows;
  }
  dst.close();
  if (writeSorted(unsorted, out) != 0) return 1;
  std::printf("make_estimator_bag: %zu messages copied, %zu flow/twist from ground truth (%zu frames) -> %s\n",
              copied, flows, frames.size(), out.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::string out, from_bag;
  estimator::SyntheticPlan plan;
  plan.duration = 64.0;
  plan.seed = 31;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--out") && i + 1 < argc) out = argv[++i];
    else if (!std::strcmp(argv[i], "--duration") && i + 1 < argc) plan.duration = std::stod(argv[++i]);
    else if (!std::strcmp(argv[i], "--seed") && i + 1 < argc) plan.seed = static_cast<std::uint32_t>(std::stoul(argv[++i]));
    else if (!std::strcmp(argv[i], "--hover")) plan.loop = false;
    else if (!std::strcmp(argv[i], "--flow-from-bag") && i + 1 < argc) from_bag = argv[++i];
    else if (!std::strcmp(argv[i], "--flow-cut") && i + 2 < argc) {
      plan.flow_cut_start = std::stod(argv[++i]);
      plan.flow_cut_length = std::stod(argv[++i]);
    } else {
      std::fprintf(stderr, "make_estimator_bag: unknown argument '%s'\n", argv[i]);
      return 2;
    }
  }
  if (out.empty()) {
    std::fprintf(stderr, "usage: make_estimator_bag --out file.bag [--duration s] [--seed n] [--hover] [--flow-cut t len]\n");
    return 2;
  }
  if (!from_bag.empty()) return flowFromBag(from_bag, out, plan.seed);
  const estimator::SyntheticNoise noise;
  const auto events = estimator::simulateFlight(plan, noise);
  rosbag::Bag bag;
  try {
    bag.open(out, rosbag::bagmode::Write);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "make_estimator_bag: cannot write %s: %s\n", out.c_str(), e.what());
    return 1;
  }
  const double deg = M_PI / 180.0;
  std::size_t n = 0;
  for (const auto& e : events) {
    const ros::Time stamp(kOffset + e.stamp), arrival(kOffset + e.arrival);
    switch (e.type) {
      case estimator::SyntheticEvent::kImu: {
        sensor_msgs::Imu m;
        m.header.stamp = stamp;
        m.header.frame_id = "base_link";
        m.orientation = toMsg(frames::nedFrdToEnuFlu(e.q_ned_frd));
        m.linear_acceleration = toMsg(frames::frdToFlu(e.specific_force_frd));
        m.angular_velocity = toMsg(frames::frdToFlu(e.angular_velocity_frd));
        m.orientation_covariance[0] = m.orientation_covariance[4] = std::pow(noise.rp_white_deg * deg, 2);
        m.orientation_covariance[8] = std::pow(noise.yaw_white_deg * deg, 2);
        for (int i : {0, 4, 8}) {
          m.linear_acceleration_covariance[i] = noise.accel_white * noise.accel_white;
          m.angular_velocity_covariance[i] = noise.gyro_white * noise.gyro_white;
        }
        bag.write("imu/data", arrival, m);
        break;
      }
      case estimator::SyntheticEvent::kBaro: {
        sensor_msgs::FluidPressure m;
        m.header.stamp = stamp;
        m.header.frame_id = "base_link";
        m.fluid_pressure = e.pressure;
        m.variance = noise.baro_white_pa * noise.baro_white_pa;
        bag.write("baro/pressure", arrival, m);
        break;
      }
      case estimator::SyntheticEvent::kFlow: {
        geometry_msgs::TwistWithCovarianceStamped m;
        m.header.stamp = stamp;
        m.header.frame_id = "base_link";
        const Eigen::Vector3d v = frames::frdToFlu(Eigen::Vector3d(e.flow_frd.x(), e.flow_frd.y(), 0.0));
        m.twist.twist.linear.x = v.x();
        m.twist.twist.linear.y = v.y();
        m.twist.covariance[0] = e.flow_covariance(0, 0);
        m.twist.covariance[1] = -e.flow_covariance(0, 1);
        m.twist.covariance[6] = -e.flow_covariance(1, 0);
        m.twist.covariance[7] = e.flow_covariance(1, 1);
        m.twist.covariance[14] = 1e6;  // z not measured
        bag.write("flow/twist", arrival, m);
        break;
      }
      case estimator::SyntheticEvent::kTruth: {
        nav_msgs::Odometry m;
        m.header.stamp = stamp;
        m.header.frame_id = "map";
        m.child_frame_id = "base_link_truth";
        const Eigen::Vector3d p = frames::nedToEnu(e.position_ned);
        const Eigen::Quaterniond q = frames::nedFrdToEnuFlu(e.truth_q_ned_frd);
        m.pose.pose.position.x = p.x();
        m.pose.pose.position.y = p.y();
        m.pose.pose.position.z = p.z();
        m.pose.pose.orientation = toMsg(q);
        m.twist.twist.linear = toMsg(q.conjugate() * frames::nedToEnu(e.velocity_ned));
        bag.write("ground_truth/odom", arrival, m);
        break;
      }
    }
    ++n;
  }
  bag.close();
  std::printf("make_estimator_bag: %zu messages, %.1f s -> %s\n", n, plan.duration, out.c_str());
  return 0;
}
