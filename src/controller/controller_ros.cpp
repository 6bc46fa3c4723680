#include "uav_indoor_nav/controller/controller_ros.h"

#include <nodelet/nodelet.h>  // NODELET_* logging macros (use getName())

#include <boost/make_shared.hpp>
#include <Eigen/Geometry>
#include <cmath>

#include "uav_indoor_nav/ControlInput.h"
#include "uav_indoor_nav/common/frames.h"
#include "uav_indoor_nav/common/zero_copy_ledger.h"
#include "uav_indoor_nav/controller/gains_file.h"

namespace uav_indoor_nav {
namespace controller {

VehicleState toVehicleState(const nav_msgs::Odometry& msg) {
  const auto& p = msg.pose.pose.position;
  const auto& o = msg.pose.pose.orientation;
  const auto& v = msg.twist.twist.linear;
  const Eigen::Quaterniond q(o.w, o.x, o.y, o.z);
  VehicleState s;
  s.position = {p.x, p.y, p.z};
  // nav_msgs/Odometry: twist in the child (body FLU) frame -> world (the state's frame).
  const bool usable = frames::usableQuaternion(q);
  s.velocity = (usable ? q.normalized() : q).toRotationMatrix() * Eigen::Vector3d(v.x, v.y, v.z);
  s.yaw = usable ? frames::quaternionToYaw(q) : std::nan("");
  if (!usable) s.velocity.setConstant(std::nan(""));
  return s;
}

ReferenceState toReferenceState(const uav_indoor_nav::Reference& msg) {
  ReferenceState r;
  r.position = {msg.position.x, msg.position.y, msg.position.z};
  r.velocity = {msg.velocity.x, msg.velocity.y, msg.velocity.z};
  r.acceleration = {msg.acceleration.x, msg.acceleration.y, msg.acceleration.z};
  r.yaw = msg.yaw;
  r.yaw_rate = msg.yaw_rate;
  return r;
}

ControllerRos::ControllerRos(ros::NodeHandle nh, ros::NodeHandle pnh, const std::string& name)
    : nh_(nh), pnh_(pnh), name_(name) {
  input_pub_ = nh_.advertise<uav_indoor_nav::ControlInput>("control/input", 100);
  // ~gains_file (controller_gains:=): f1..f5 from a designed gains YAML, set as the private
  // parameters the reconfigure server starts from; empty: Table I (cfg/Controller.cfg defaults).
  std::string gains_file;
  pnh_.param("gains_file", gains_file, gains_file);
  if (!gains_file.empty()) {
    Gains g;
    try {
      g = readGainsFile(gains_file);
    } catch (const std::runtime_error& e) {
      NODELET_FATAL("controller: %s", e.what());
      throw;
    }
    pnh_.setParam("f1", g.f1);
    pnh_.setParam("f2", g.f2);
    pnh_.setParam("f3", g.f3);
    pnh_.setParam("f4", g.f4);
    pnh_.setParam("f5", g.f5);
    NODELET_INFO("controller: gains from %s: f1 %.4f f2 %.4f f3 %.4f f4 %.4f f5 %.4f", gains_file.c_str(), g.f1, g.f2,
                 g.f3, g.f4, g.f5);
  }
  reconfigure_server_.reset(
      new dynamic_reconfigure::Server<uav_indoor_nav::ControllerConfig>(reconfigure_mutex_, pnh_));
  reconfigure_server_->setCallback([this](uav_indoor_nav::ControllerConfig& c, uint32_t level) { reconfigure(c, level); });
  // Lockstep: no message may be dropped, and nothing is copied inside the manager.
  state_sub_ = nh_.subscribe("odom", 10, &ControllerRos::stateCallback, this, ros::TransportHints().tcpNoDelay());
  reference_sub_ =
      nh_.subscribe("reference", 10, &ControllerRos::referenceCallback, this, ros::TransportHints().tcpNoDelay());
  NODELET_INFO_STREAM("controller: state " << state_sub_.getTopic() << ", reference " << reference_sub_.getTopic()
                                       << " -> " << input_pub_.getTopic());
}

void ControllerRos::reconfigure(uav_indoor_nav::ControllerConfig& config, uint32_t) {
  ControllerParams p;
  p.gains.f1 = config.f1;
  p.gains.f2 = config.f2;
  p.gains.f3 = config.f3;
  p.gains.f4 = config.f4;
  p.gains.f5 = config.f5;
  p.feed_forward = config.feed_forward;
  p.limit_lat = config.limit_lat;
  p.limit_lon = config.limit_lon;
  p.limit_col = config.limit_col;
  p.limit_ped = config.limit_ped;
  std::lock_guard<std::mutex> lock(mutex_);
  controller_.setParams(p);
  stale_reference_s_ = config.stale_reference_s;
}

void ControllerRos::referenceCallback(const uav_indoor_nav::Reference::ConstPtr& msg) {
  ZeroCopyLedger::instance().noteReceived(reference_sub_.getTopic(), name_, msg);
  const ReferenceState r = toReferenceState(*msg);
  if (!(r.position.allFinite() && r.velocity.allFinite() && r.acceleration.allFinite() &&
        std::isfinite(r.yaw) && std::isfinite(r.yaw_rate))) {
    if (warn_throttle_.allow("reference_nonfinite")) NODELET_WARN("controller: non-finite reference (stamp %.3f) ignored; keeping the previous one",
                      msg->header.stamp.toSec());
    return;
  }
  std::lock_guard<std::mutex> lock(mutex_);
  reference_ = r;
  reference_stamp_ = msg->header.stamp;
  reference_frame_ = msg->header.frame_id;
  have_reference_ = true;
}

void ControllerRos::stateCallback(const nav_msgs::Odometry::ConstPtr& msg) {
  ZeroCopyLedger::instance().noteReceived(state_sub_.getTopic(), name_, msg);
  const VehicleState s = toVehicleState(*msg);
  ControlOutput out;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const bool state_ok = s.position.allFinite() && s.velocity.allFinite() && std::isfinite(s.yaw);
    if (!have_reference_ && !holding_ && state_ok) {
      reference_ = ReferenceState::holdAt(s);  // no planner yet: hover where we are
      reference_stamp_ = msg->header.stamp;
      reference_frame_ = msg->header.frame_id;
      holding_ = true;
      NODELET_INFO("controller: no reference yet; holding the first state (%.2f, %.2f, %.2f) m, yaw %.1f deg in '%s'",
               s.position.x(), s.position.y(), s.position.z(), s.yaw * 180.0 / M_PI, msg->header.frame_id.c_str());
    }
    if (have_reference_ && reference_frame_ != msg->header.frame_id && state_ok) {
      // A reference in another frame than the state's is meaningless here: hover in place.
      if (!mismatch_hold_) {
        hold_reference_ = ReferenceState::holdAt(s);
        mismatch_hold_ = true;
      }
      out = controller_.compute(s, hold_reference_);
      if (warn_throttle_.allow("frame_mismatch")) NODELET_WARN("controller: reference frame '%s' differs from the state frame '%s'; "
                            "holding position until they agree", reference_frame_.c_str(),
                            msg->header.frame_id.c_str());
    } else if (have_reference_ || holding_) {
      mismatch_hold_ = false;
      out = controller_.compute(s, reference_);
      if (have_reference_ && (msg->header.stamp - reference_stamp_).toSec() > stale_reference_s_) {
        if (warn_throttle_.allow("reference_stale")) NODELET_WARN("controller: reference is stale (%.2f s behind the state); still tracking it",
                          (msg->header.stamp - reference_stamp_).toSec());
      }
    }
    // else: a non-finite first state; neutral sticks until a usable one arrives.
    if (!out.state_finite || !state_ok) {
      if (warn_throttle_.allow("state_nonfinite")) NODELET_WARN("controller: non-finite state (stamp %.3f); affected channels get neutral sticks",
                        msg->header.stamp.toSec());
    }
  }
  uav_indoor_nav::ControlInputPtr input = boost::make_shared<uav_indoor_nav::ControlInput>();
  input->header.stamp = msg->header.stamp;
  input->header.frame_id = msg->child_frame_id;
  input->lat = out.u.lat;
  input->lon = out.u.lon;
  input->col = out.u.col;
  input->ped = out.u.ped;
  ZeroCopyLedger::instance().notePublished(input_pub_.getTopic(), input);
  input_pub_.publish(input);  // never touched after this
}

}  // namespace controller
}  // namespace uav_indoor_nav
