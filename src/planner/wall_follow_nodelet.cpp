// WallFollowNodelet: scan + state -> one reference per scan (stamp = scan stamp), markers.
// Thin shell over planner::WallFollower (include/uav_indoor_nav/planner/wall_follow.h).
//   sub  scan (sensor_msgs/LaserScan, frame laser), odom (nav_msgs/Odometry; remap to
//        ground_truth/odom for state_source:=truth)
//   pub  reference (uav_indoor_nav/Reference, frame = the state's frame_id),
//        planner/markers (visualization_msgs/MarkerArray, only while subscribed),
//        planner/status (std_msgs/String, latched, on change: follow | corner | passage | gap |
//        search | wall_lost | leave_island: <reason> | stuck_recovery: <reason> | hover | bad_input)
//   params (dynamic_reconfigure WallFollow.cfg): mode hover|wall_follow, side left|right, ...
//        ~base_frame (base_link), ~hover_position [x, y] (default: where hover started),
//        ~step_at [s] (< 0: none), ~step_m [m]: in hover the hold point steps along the frame x
// Threading: the callbacks are serialised on the nodelet's own queue; the mutex guards the
// planner against onInit's first reconfigure call and keeps it correct on a multi-threaded queue.
#include <dynamic_reconfigure/server.h>
#include <nav_msgs/Odometry.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <ros/ros.h>
#include <sensor_msgs/LaserScan.h>
#include <std_msgs/String.h>
#include <tf2/utils.h>

#include "uav_indoor_nav/common/frames.h"
#include "uav_indoor_nav/common/log_throttle.h"
#include "uav_indoor_nav/common/reference_msg.h"
#include "uav_indoor_nav/common/zero_copy_ledger.h"
#include "uav_indoor_nav/planner/scan_view_msg.h"
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>
#include <visualization_msgs/MarkerArray.h>

#include <cmath>
#include <memory>
#include <mutex>

#include "uav_indoor_nav/Reference.h"
#include "uav_indoor_nav/WallFollowConfig.h"
#include "uav_indoor_nav/planner/wall_follow.h"

namespace uav_indoor_nav {

class WallFollowNodelet : public nodelet::Nodelet {
 public:
  void onInit() override {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    pnh.param<std::string>("base_frame", base_frame_, "base_link");
    std::vector<double> hp;
    if (pnh.getParam("hover_position", hp) && hp.size() >= 2) {
      hover_param_ = true;
      hover_xy_ = Eigen::Vector2d(hp[0], hp[1]);
    }
    // Hover step response (gain checks, docs/identify.md): at ~step_at [s, stamp time; < 0 none]
    // the hold point moves ~step_m [m] along the state frame's x axis.
    pnh.param("step_at", step_at_, -1.0);
    pnh.param("step_m", step_m_, 1.0);
    if (step_at_ >= 0.0 && !(std::isfinite(step_m_) && std::abs(step_m_) <= 5.0)) {
      NODELET_ERROR("~step_m = %g must be finite and within [-5, 5] m: no step", step_m_);
      step_at_ = -1.0;
    }
    tf_buffer_ = std::make_unique<tf2_ros::Buffer>();
    tf_listener_ = std::make_unique<tf2_ros::TransformListener>(*tf_buffer_, nh);
    ref_pub_ = nh.advertise<uav_indoor_nav::Reference>("reference", 100);
    marker_pub_ = nh.advertise<visualization_msgs::MarkerArray>("planner/markers", 2);
    // "<state>" or "<state>: <reason of the last leave/recovery>", latched, on change.
    status_pub_ = nh.advertise<std_msgs::String>("planner/status", 10, true);
    reconf_ = std::make_unique<dynamic_reconfigure::Server<WallFollowConfig>>(reconf_mutex_, pnh);
    reconf_->setCallback([this](WallFollowConfig& c, uint32_t) { configure(c); });
    odom_sub_ = nh.subscribe("odom", 10, &WallFollowNodelet::onOdom, this, ros::TransportHints().tcpNoDelay());
    scan_sub_ = nh.subscribe("scan", 5, &WallFollowNodelet::onScan, this, ros::TransportHints().tcpNoDelay());
  }

 private:
  void configure(WallFollowConfig& c) {
    constexpr double kDeg = M_PI / 180.0;
    planner::WallFollowParams p;
    if (c.side != "left" && c.side != "right") {
      NODELET_WARN("side '%s' is neither left nor right; using left", c.side.c_str());
      c.side = "left";
    }
    if (c.mode != "hover" && c.mode != "wall_follow") {
      NODELET_WARN("mode '%s' is neither hover nor wall_follow; using hover", c.mode.c_str());
      c.mode = "hover";
    }
    p.side = c.side == "right" ? planner::Side::kRight : planner::Side::kLeft;
    p.literal = c.literal;
    p.height = c.height;
    p.field.sigma1 = c.sigma1;
    p.field.sigma2 = c.sigma2;
    p.field.target_distance = c.target_distance;
    p.field.target_bearing = c.target_bearing_deg * kDeg;
    p.field.repulsive_gain = c.repulsive_gain;
    p.window_min = c.window_min_deg * kDeg;
    p.window_max = c.window_max_deg * kDeg;
    p.gain = c.gain;
    p.max_speed = c.max_speed;
    p.velocity_bandwidth = c.velocity_bandwidth;
    p.max_lead = c.max_lead;
    p.heading_rate = c.heading_rate;
    p.side_min = c.side_min_deg * kDeg;
    p.side_max = c.side_max_deg * kDeg;
    p.fit_range = c.fit_range;
    p.line.distance_threshold = c.ransac_threshold;
    p.line.max_iterations = c.ransac_max_iterations;
    p.slow_distance = c.slow_distance;
    p.stop_distance = c.stop_distance;
    p.body_radius = c.body_radius;
    p.guard_distance = c.guard_distance;
    p.guard_stop = c.guard_stop;
    p.corridor_margin = c.corridor_margin;
    p.corner_handling = c.corner_handling;
    p.turn_distance = c.turn_distance;
    p.turn_hysteresis = c.turn_hysteresis;
    p.lost_distance = c.lost_distance;
    p.gap_length = c.gap_length;
    p.min_wall_length = c.min_wall_length;
    p.lost_turn_rate = c.lost_turn_rate;
    p.lost_turn_max = c.lost_turn_max;
    p.gap_closing = c.gap_closing;
    p.door_margin = c.door_margin;
    p.clearance_check = c.clearance_check;
    p.clearance_margin = c.clearance_margin;
    p.reaction_time = c.reaction_time;
    p.max_decel = c.max_decel;
    p.passage_centring = c.passage_centring;
    p.standoff = c.standoff;
    p.orbit_escape = c.orbit_escape;
    p.orbit_max_length = c.orbit_max_length;
    p.stuck_recovery = c.stuck_recovery;
    p.stuck_window = c.stuck_window;
    p.stuck_distance = c.stuck_distance;
    p.escape_distance = c.escape_distance;
    p.junction_turns = c.junction_turns;
    p.junction_side_length = c.junction_side_length;
    p.stall_escape = c.stall_escape;
    p.max_yaw_rate = c.max_yaw_rate;
    p.blind_memory_s = c.blind_memory_s;
    std::lock_guard<std::mutex> lock(mutex_);
    planner_.setParams(p);
    const bool hover = c.mode == "hover";
    if (hover != hover_mode_) {
      hover_mode_ = hover;
      hover_init_ = false;
      planner_.reset();  // wall following starts again from the state
    }
    NODELET_INFO("planner: mode %s, side %s%s, sigma1 %.2f sigma2 %.2f a %.1f%%, target %.1f m at %.1f deg",
                 c.mode.c_str(), c.side.c_str(), c.literal ? " (literal paper law)" : "", c.sigma1, c.sigma2,
                 c.heading_rate, c.target_distance, c.target_bearing_deg);
  }

  void onOdom(const nav_msgs::Odometry::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    odom_ = msg;
  }

  void updateMount(const std::string& laser_frame) {
    if (mount_known_ && laser_frame == mount_frame_) return;
    try {
      const auto tf = tf_buffer_->lookupTransform(base_frame_, laser_frame, ros::Time(0));
      mount_.x = tf.transform.translation.x;
      mount_.y = tf.transform.translation.y;
      mount_.yaw = tf2::getYaw(tf.transform.rotation);
      mount_known_ = true;
      mount_frame_ = laser_frame;
      planner_.setMount(mount_);
    } catch (const tf2::TransformException& e) {
      if (warn_.allow("tf mount", 5.0))
        NODELET_WARN("no TF %s -> %s yet (%s); assuming the laser at the body origin",
                     base_frame_.c_str(), laser_frame.c_str(), e.what());
      planner_.setMount(planner::LaserMount{});
    }
  }

  void onScan(const sensor_msgs::LaserScan::ConstPtr& scan) {
    ZeroCopyLedger::instance().noteReceived(scan_sub_.getTopic(), "planner", scan);
    std::lock_guard<std::mutex> lock(mutex_);
    const double t = scan->header.stamp.toSec();
    auto ref = boost::make_shared<uav_indoor_nav::Reference>();
    ref->header.stamp = scan->header.stamp;
    planner::PlannerReference r;
    if (!odom_) {
      // Lockstep needs one reference per scan: hover at the state frame's origin, flight height.
      if (warn_.allow("no state"))
        NODELET_WARN("no state on %s yet: hover reference at %s (%.2f, %.2f, height) in 'odom'",
                     odom_sub_.getTopic().c_str(), hover_param_ ? "~hover_position" : "the origin",
                     hover_xy_.x(), hover_xy_.y());
      ref->header.frame_id = "odom";
      r = planner_.hover(t, hover_xy_, 0.0);
    } else {
      ref->header.frame_id = odom_->header.frame_id;
      planner::PlannerState st;
      const auto& pp = odom_->pose.pose;
      st.position = Eigen::Vector3d(pp.position.x, pp.position.y, pp.position.z);
      st.yaw = frames::quaternionToYaw({pp.orientation.w, pp.orientation.x, pp.orientation.y, pp.orientation.z});
      // Twist is in the child (body) frame: rotate to the world frame by yaw.
      const auto& tw = odom_->twist.twist.linear;
      const double c = std::cos(st.yaw), s = std::sin(st.yaw);
      st.velocity = Eigen::Vector3d(c * tw.x - s * tw.y, s * tw.x + c * tw.y, tw.z);
      if (hover_mode_) {
        if (!hover_init_ && std::isfinite(st.position.x()) && std::isfinite(st.position.y()) &&
            std::isfinite(st.yaw)) {
          hover_init_ = true;
          hover_hold_ = hover_param_ ? hover_xy_ : st.position.head<2>();
          hover_yaw_ = st.yaw;
        }
        const Eigen::Vector2d step(step_at_ >= 0.0 && t >= step_at_ ? step_m_ : 0.0, 0.0);
        r = planner_.hover(t, hover_init_ ? Eigen::Vector2d(hover_hold_ + step) : Eigen::Vector2d::Zero(),
                           hover_init_ ? hover_yaw_ : 0.0);
      } else {
        updateMount(scan->header.frame_id);
        r = planner_.update(t, planner::scanView(*scan), st);  // ranges borrowed from the shared message
        const auto& dbg = planner_.debug();
        if (dbg.status != planner::ScanStatus::kOk && warn_.allow(std::string("bad scan ") + planner::toString(dbg.status)))
          NODELET_WARN("bad scan (%s; %zu beams, increment %.6f rad over [%.4f, %.4f]): hover reference",
                       planner::toString(dbg.status), scan->ranges.size(), scan->angle_increment,
                       scan->angle_min, scan->angle_max);
        else if (dbg.status == planner::ScanStatus::kOk && r.hover && warn_.allow("state not finite"))
          NODELET_WARN("state is not finite: hover reference at the last reference");
        if (marker_pub_.getNumSubscribers() > 0) publishMarkers(*ref, st);
      }
    }
    fillReferenceMsg(r, *ref);
    ZeroCopyLedger::instance().notePublished(ref_pub_.getTopic(), ref);
    ref_pub_.publish(ref);
    publishStatus();
  }

  void publishStatus() {
    const auto& d = planner_.debug();
    const auto mode = d.status_mode;
    const bool escape = mode == planner::PlannerStatus::kLeaveIsland || mode == planner::PlannerStatus::kStuckRecovery;
    std::string text = planner::toString(mode);
    if (escape && !d.reason.empty()) text += ": " + d.reason;
    if (text == last_status_) return;
    last_status_ = text;
    if (escape) NODELET_WARN("planner: %s", text.c_str());
    std_msgs::String m;
    m.data = text;
    status_pub_.publish(m);
  }

  void publishMarkers(const uav_indoor_nav::Reference& ref, const planner::PlannerState& st) {
    const auto& d = planner_.debug();
    auto arr = boost::make_shared<visualization_msgs::MarkerArray>();
    const double c = std::cos(st.yaw), s = std::sin(st.yaw);
    auto world = [&](const Eigen::Vector2d& b) {
      geometry_msgs::Point p;
      p.x = st.position.x() + c * b.x() - s * b.y();
      p.y = st.position.y() + s * b.x() + c * b.y();
      p.z = st.position.z();
      return p;
    };
    auto base = [&](int id, int type, const char* ns, float r, float g, float b) {
      visualization_msgs::Marker m;
      m.header = ref.header;
      m.ns = ns;
      m.id = id;
      m.type = type;
      m.action = visualization_msgs::Marker::ADD;
      m.pose.orientation.w = 1.0;
      m.color.r = r, m.color.g = g, m.color.b = b, m.color.a = 1.0;
      m.lifetime = ros::Duration(0.5);
      return m;
    };
    auto arrow = [&](int id, const char* ns, const Eigen::Vector2d& f, float r, float g, float b) {
      auto m = base(id, visualization_msgs::Marker::ARROW, ns, r, g, b);
      m.scale.x = 0.04, m.scale.y = 0.08, m.scale.z = 0.1;
      m.points = {world(Eigen::Vector2d::Zero()), world(2.0 * f)};  // 2 m per unit force
      arr->markers.push_back(m);
    };
    arrow(0, "force_attractive", d.forces.attractive, 0.1f, 0.8f, 0.1f);
    arrow(1, "force_repulsive", -d.forces.repulsive, 0.9f, 0.1f, 0.1f);
    arrow(2, "force_total", d.forces.total, 0.1f, 0.3f, 1.0f);
    auto tgt = base(3, visualization_msgs::Marker::SPHERE, "virtual_target", 1.0f, 0.8f, 0.0f);
    tgt.pose.position = world(d.forces.target);
    tgt.scale.x = tgt.scale.y = tgt.scale.z = 0.15;
    arr->markers.push_back(tgt);
    auto line = [&](int id, const char* ns, const planner::WallLine& l, float r, float g, float b) {
      auto m = base(id, visualization_msgs::Marker::LINE_STRIP, ns, r, g, b);
      m.scale.x = 0.05;
      if (l.valid) m.points = {world(l.first), world(l.last)};
      else m.action = visualization_msgs::Marker::DELETE;
      arr->markers.push_back(m);
    };
    line(4, "wall_line", d.side_line, 1.0f, 0.0f, 1.0f);
    line(5, "front_wall_line", d.front_line, 0.0f, 1.0f, 1.0f);
    marker_pub_.publish(arr);
  }

  std::mutex mutex_;
  LogThrottle warn_{2.0};  // per reason, on wall time (sim time may stand still)
  boost::recursive_mutex reconf_mutex_;
  planner::WallFollower planner_;
  nav_msgs::Odometry::ConstPtr odom_;
  std::string base_frame_, mount_frame_;
  planner::LaserMount mount_;
  bool mount_known_ = false;
  bool hover_mode_ = false, hover_init_ = false, hover_param_ = false;
  Eigen::Vector2d hover_xy_ = Eigen::Vector2d::Zero(), hover_hold_ = Eigen::Vector2d::Zero();
  double hover_yaw_ = 0.0;
  double step_at_ = -1.0, step_m_ = 1.0;
  std::unique_ptr<tf2_ros::Buffer> tf_buffer_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  std::unique_ptr<dynamic_reconfigure::Server<WallFollowConfig>> reconf_;
  ros::Publisher ref_pub_, marker_pub_, status_pub_;
  std::string last_status_;
  ros::Subscriber odom_sub_, scan_sub_;
};

}  // namespace uav_indoor_nav

PLUGINLIB_EXPORT_CLASS(uav_indoor_nav::WallFollowNodelet, nodelet::Nodelet)
