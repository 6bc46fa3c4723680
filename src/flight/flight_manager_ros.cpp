#include "uav_indoor_nav/flight/flight_manager_ros.h"

#include <nodelet/nodelet.h>  // NODELET_* logging macros (use getName())

#include <boost/make_shared.hpp>
#include <cmath>

#include "uav_indoor_nav/FlightState.h"
#include "uav_indoor_nav/common/reference_msg.h"
#include "uav_indoor_nav/common/zero_copy_ledger.h"
#include "uav_indoor_nav/controller/controller_ros.h"

namespace uav_indoor_nav {
namespace flight {

namespace {

FlightConfig readFlightConfig(ros::NodeHandle& pnh) {
  FlightConfig c;
  pnh.param("flight_height_m", c.flight_height_m, c.flight_height_m);
  pnh.param("min_flight_height_m", c.min_flight_height_m, c.min_flight_height_m);
  pnh.param("max_flight_height_m", c.max_flight_height_m, c.max_flight_height_m);
  pnh.param("climb_speed_mps", c.climb_speed_mps, c.climb_speed_mps);
  pnh.param("climb_accel_time_s", c.climb_accel_time_s, c.climb_accel_time_s);
  pnh.param("climb_approach_time_s", c.climb_approach_time_s, c.climb_approach_time_s);
  pnh.param("spoolup_min_s", c.spoolup_min_s, c.spoolup_min_s);
  pnh.param("spoolup_max_s", c.spoolup_max_s, c.spoolup_max_s);
  pnh.param("spoolup_still_mps", c.spoolup_still_mps, c.spoolup_still_mps);
  pnh.param("spoolup_col", c.spoolup_col, c.spoolup_col);
  pnh.param("preflight_max_speed_mps", c.preflight_max_speed_mps, c.preflight_max_speed_mps);
  pnh.param("takeoff_tolerance_m", c.takeoff_tolerance_m, c.takeoff_tolerance_m);
  pnh.param("takeoff_settle_s", c.takeoff_settle_s, c.takeoff_settle_s);
  pnh.param("land_speed_mps", c.land_speed_mps, c.land_speed_mps);
  pnh.param("land_slow_speed_mps", c.land_slow_speed_mps, c.land_slow_speed_mps);
  pnh.param("land_slow_height_m", c.land_slow_height_m, c.land_slow_height_m);
  pnh.param("ground_height_m", c.ground_height_m, c.ground_height_m);
  pnh.param("touchdown_height_m", c.touchdown_height_m, c.touchdown_height_m);
  pnh.param("touchdown_speed_mps", c.touchdown_speed_mps, c.touchdown_speed_mps);
  pnh.param("touchdown_time_s", c.touchdown_time_s, c.touchdown_time_s);
  pnh.param("disarm_after_landed_s", c.disarm_after_landed_s, c.disarm_after_landed_s);
  pnh.param("request_max_age_s", c.request_max_age_s, c.request_max_age_s);
  pnh.param("open_loop_descent_col", c.open_loop_descent_col, c.open_loop_descent_col);
  pnh.param("open_loop_descent_speed_mps", c.open_loop_descent_speed_mps, c.open_loop_descent_speed_mps);
  pnh.param("open_loop_margin_s", c.open_loop_margin_s, c.open_loop_margin_s);
  return c;
}

HealthConfig readHealthConfig(ros::NodeHandle& pnh) {
  HealthConfig c;
  pnh.param("imu_timeout_s", c.imu_timeout_s, c.imu_timeout_s);
  pnh.param("odom_timeout_s", c.odom_timeout_s, c.odom_timeout_s);
  pnh.param("max_position_sigma_m", c.max_position_sigma_m, c.max_position_sigma_m);
  pnh.param("max_velocity_sigma_mps", c.max_velocity_sigma_mps, c.max_velocity_sigma_mps);
  pnh.param("diverged_time_s", c.diverged_time_s, c.diverged_time_s);
  pnh.param("flow_invalid_hover_s", c.flow_invalid_hover_s, c.flow_invalid_hover_s);
  pnh.param("flow_invalid_land_s", c.flow_invalid_land_s, c.flow_invalid_land_s);
  pnh.param("laser_timeout_s", c.laser_timeout_s, c.laser_timeout_s);
  pnh.param("laser_lost_land_s", c.laser_lost_land_s, c.laser_lost_land_s);
  pnh.param("baro_timeout_s", c.baro_timeout_s, c.baro_timeout_s);
  pnh.param("saturation_time_s", c.saturation_time_s, c.saturation_time_s);
  pnh.param("flow_innovation_sigma_mps", c.flow_innovation_sigma_mps, c.flow_innovation_sigma_mps);
  pnh.param("flow_innovation_gate_chi2", c.flow_innovation_gate_chi2, c.flow_innovation_gate_chi2);
  pnh.param("flow_innovation_scale", c.flow_innovation_scale, c.flow_innovation_scale);
  pnh.param("flow_innovation_gap_s", c.flow_innovation_gap_s, c.flow_innovation_gap_s);
  pnh.param("flow_innovation_grace_s", c.flow_innovation_grace_s, c.flow_innovation_grace_s);
  pnh.param("flow_innovation_window", c.flow_innovation_window, c.flow_innovation_window);
  pnh.param("flow_innovation_failures", c.flow_innovation_failures, c.flow_innovation_failures);
  pnh.param("height_jump_m", c.height_jump_m, c.height_jump_m);
  pnh.param("height_jump_time_s", c.height_jump_time_s, c.height_jump_time_s);
  pnh.param("height_jump_decay_s", c.height_jump_decay_s, c.height_jump_decay_s);
  return c;
}

// Validates before the members are built, so a bad parameter is one clear FATAL line.
template <class C>
C checked(const C& c, const std::string& name) {
  const std::string err = c.validate();
  if (!err.empty()) {
    ROS_FATAL_STREAM_NAMED(name, err);
    throw std::invalid_argument(err);
  }
  return c;
}

}  // namespace

FlightManagerRos::FlightManagerRos(ros::NodeHandle nh, ros::NodeHandle pnh, const std::string& name)
    : nh_(nh), pnh_(pnh), name_(name),
      machine_(checked(readFlightConfig(pnh_), name)), health_(checked(readHealthConfig(pnh_), name)) {
  pnh_.param("auto_takeoff_at_s", auto_takeoff_at_s_, -1.0);
  pnh_.param("auto_mission", auto_mission_, false);
  pnh_.param("auto_land_at_s", auto_land_at_s_, -1.0);
  pnh_.param("start_airborne", start_airborne_, false);
  pnh_.param("manual_timeout_s", manual_timeout_s_, 0.5);
  pnh_.param("open_loop_recover_s", open_loop_recover_s_, 1.0);
  if (!(open_loop_recover_s_ >= 0.0 && open_loop_recover_s_ <= 100.0)) {
    NODELET_FATAL("flight: parameter open_loop_recover_s = %g is out of range [0, 100]", open_loop_recover_s_);
    throw std::invalid_argument("flight: open_loop_recover_s out of range");
  }
  pnh_.param("flow_level_attitude_after_s", flow_level_after_s_, 3.0);
  if (!(flow_level_after_s_ >= 0.0 && flow_level_after_s_ <= 100.0)) {
    NODELET_FATAL("flight: parameter flow_level_attitude_after_s = %g is out of range [0, 100]", flow_level_after_s_);
    throw std::invalid_argument("flight: flow_level_attitude_after_s");
  }
  if (!(manual_timeout_s_ > 0.0 && manual_timeout_s_ <= 10.0)) {
    NODELET_FATAL("flight: parameter manual_timeout_s = %g is out of range (0, 10]", manual_timeout_s_);
    throw std::invalid_argument("flight: manual_timeout_s");
  }
  double tick_hz = 50.0;
  pnh_.param("tick_rate_hz", tick_hz, tick_hz);
  if (!(tick_hz >= 5.0 && tick_hz <= 1000.0)) {
    NODELET_FATAL("flight: parameter tick_rate_hz = %g is out of range [5, 1000]", tick_hz);
    throw std::invalid_argument("flight: tick_rate_hz");
  }

  // Deep queues, as the other lock-stepped publishers: nothing may be lost in the loop.
  reference_pub_ = nh_.advertise<Reference>("reference", 100);
  control_pub_ = nh_.advertise<ControlInput>("control/input", 100);
  state_pub_ = nh_.advertise<FlightState>("flight/state", 10, true);
  diag_pub_ = nh_.advertise<diagnostic_msgs::DiagnosticArray>("/diagnostics", 10);
  // For rviz (on- or offboard): the state and the failing checks as text over the vehicle.
  marker_pub_ = nh_.advertise<visualization_msgs::Marker>("flight/marker", 2, true);
  const auto nodelay = ros::TransportHints().tcpNoDelay();
  state_sub_ = nh_.subscribe("state", 10, &FlightManagerRos::onState, this, nodelay);
  estimate_sub_ = nh_.subscribe("odom", 10, &FlightManagerRos::onEstimate, this, nodelay);
  imu_sub_ = nh_.subscribe("imu/data", 10, &FlightManagerRos::onImu, this, nodelay);
  baro_sub_ = nh_.subscribe("baro/pressure", 10, &FlightManagerRos::onBaro, this, nodelay);
  flow_sub_ = nh_.subscribe("flow/status", 10, &FlightManagerRos::onFlow, this, nodelay);
  flow_twist_sub_ = nh_.subscribe("flow/twist", 10, &FlightManagerRos::onFlowTwist, this, nodelay);
  scan_sub_ = nh_.subscribe("scan", 10, &FlightManagerRos::onScan, this, nodelay);
  planner_sub_ = nh_.subscribe("planner/reference", 10, &FlightManagerRos::onPlannerReference, this, nodelay);
  controller_sub_ = nh_.subscribe("controller/input", 10, &FlightManagerRos::onController, this, nodelay);
  manual_sub_ = nh_.subscribe("manual/input", 10, &FlightManagerRos::onManual, this, nodelay);
  failsafe_sub_ = nh_.subscribe("failsafe/request", 10, &FlightManagerRos::onFailsafeRequest, this, nodelay);
  command_srv_ = nh_.advertiseService("flight/command", &FlightManagerRos::onCommand, this);
  for (Command c : {Command::kArm, Command::kTakeoff, Command::kMissionStart, Command::kMissionStop, Command::kLand,
                    Command::kDisarm}) {
    boost::function<bool(std_srvs::Trigger::Request&, std_srvs::Trigger::Response&)> f =
        [this, c](std_srvs::Trigger::Request& q, std_srvs::Trigger::Response& r) { return onTrigger(c, q, r); };
    trigger_srvs_.push_back(nh_.advertiseService(std::string("flight/") + toString(c), f));
  }
  // Simulation: tick on the 20 ms grid of /clock, so that the sticks are there when the
  // lock-stepped simulator waits for them; otherwise a steady timer.
  bool sim_time = false;
  ros::param::get("/use_sim_time", sim_time);
  tick_period_s_ = 1.0 / tick_hz;
  if (sim_time)
    clock_sub_ = nh_.subscribe("/clock", 100, &FlightManagerRos::onClock, this, nodelay);
  else
    timer_ = nh_.createTimer(ros::Duration(tick_period_s_), &FlightManagerRos::onTimer, this);
  {
    std::lock_guard<std::mutex> l(mutex_);
    publishStateIfChanged(ros::Time::now().toSec(), true);
  }
  NODELET_INFO("flight: state %s, planner %s -> %s, controller %s -> %s; %s%s", state_sub_.getTopic().c_str(),
               planner_sub_.getTopic().c_str(), reference_pub_.getTopic().c_str(), controller_sub_.getTopic().c_str(),
               control_pub_.getTopic().c_str(), start_airborne_ ? "airborne start" : "disarmed on the ground",
               auto_takeoff_at_s_ >= 0.0 ? ", auto take-off" : "");
}

bool FlightManagerRos::manualActive(double now) const {
  return manual_stamp_ >= 0.0 && now - manual_stamp_ <= manual_timeout_s_ && now >= manual_stamp_ - 0.05;
}

void FlightManagerRos::onState(const nav_msgs::Odometry::ConstPtr& m) {
  const controller::VehicleState s = controller::toVehicleState(*m);
  std::lock_guard<std::mutex> l(mutex_);
  const double now = m->header.stamp.toSec();
  state_frame_ = m->header.frame_id;
  const bool finite = s.position.allFinite() && s.velocity.allFinite() && std::isfinite(s.yaw);
  if (!finite && warn_.allow("state non-finite")) NODELET_WARN("flight: non-finite state (stamp %.3f) ignored", now);
  if (start_airborne_ && machine_.mode() == FlightMode::kDisarmed && finite && !started_) {
    const Decision d = machine_.startAirborne(now, s);
    NODELET_INFO("flight: %s", d.reason.c_str());
  }
  machine_.update(now, s, finite && last_verdict_.checks[static_cast<size_t>(Check::kEstimateDiverged)].ok);
  started_ = true;
  publishStateIfChanged(now, false);
}

void FlightManagerRos::onEstimate(const nav_msgs::Odometry::ConstPtr& m) {
  const auto& p = m->pose.covariance;
  const auto& v = m->twist.covariance;
  const double ps = std::sqrt(std::max(p[0], p[7])), vs = std::sqrt(std::max(v[0], v[7]));
  const controller::VehicleState s = controller::toVehicleState(*m);
  const double t = m->header.stamp.toSec();
  std::lock_guard<std::mutex> l(mutex_);
  health_.estimate(t, ps, vs);
  health_.height(t, s.position.z(), s.velocity.z());
  if (!recent_.empty() && t <= recent_.back().t) recent_.clear();  // time went back (bag loop, reset)
  recent_.push_back({t, m->twist.twist.linear.x, m->twist.twist.linear.y, v[0], v[7], s});
  while (!recent_.empty() && recent_.front().t < t - 2.0) recent_.pop_front();
}

void FlightManagerRos::onFlowTwist(const geometry_msgs::TwistWithCovarianceStamped::ConstPtr& m) {
  const double t = m->header.stamp.toSec();
  const auto& lin = m->twist.twist.linear;
  const auto& c = m->twist.covariance;
  if (!(std::isfinite(lin.x) && std::isfinite(lin.y) && std::isfinite(c[0]) && std::isfinite(c[7]))) {
    if (warn_.allow("flow non-finite")) NODELET_WARN("flight: non-finite flow/twist (stamp %.3f) not tested", t);
    return;
  }
  std::lock_guard<std::mutex> l(mutex_);
  // The estimate nearest the frame's stamp (both body FLU): the innovation the estimator sees.
  const Recent* best = nullptr;
  for (const Recent& r : recent_)
    if (!best || std::fabs(r.t - t) < std::fabs(best->t - t)) best = &r;
  if (!best || std::fabs(best->t - t) > 0.1) return;  // no estimate near it: nothing to test
  health_.flowInnovation(t, Eigen::Vector2d(lin.x, lin.y), Eigen::Vector2d(c[0], c[7]),
                         Eigen::Vector2d(best->vx_body, best->vy_body), Eigen::Vector2d(best->var_x, best->var_y));
}

void FlightManagerRos::onImu(const sensor_msgs::Imu::ConstPtr& m) {
  std::lock_guard<std::mutex> l(mutex_);
  health_.imu(m->header.stamp.toSec());
}

void FlightManagerRos::onBaro(const sensor_msgs::FluidPressure::ConstPtr& m) {
  if (!(std::isfinite(m->fluid_pressure) && m->fluid_pressure > 0.0)) return;  // not a reading
  std::lock_guard<std::mutex> l(mutex_);
  health_.baro(m->header.stamp.toSec());
}

void FlightManagerRos::onFlow(const FlowStatus::ConstPtr& m) {
  std::lock_guard<std::mutex> l(mutex_);
  health_.flow(m->header.stamp.toSec(), m->quality > 0.0f);
}

void FlightManagerRos::onScan(const sensor_msgs::LaserScan::ConstPtr& m) {
  bool any = false;
  for (float r : m->ranges)
    if (std::isfinite(r) && r >= m->range_min && r <= m->range_max) {
      any = true;
      break;
    }
  std::lock_guard<std::mutex> l(mutex_);
  health_.scan(m->header.stamp.toSec(), any);
}

void FlightManagerRos::onPlannerReference(const Reference::ConstPtr& m) {
  ZeroCopyLedger::instance().noteReceived(planner_sub_.getTopic(), name_, m);
  const controller::ReferenceState r = controller::toReferenceState(*m);
  const bool finite = r.position.allFinite() && r.velocity.allFinite() && r.acceleration.allFinite() &&
                      std::isfinite(r.yaw) && std::isfinite(r.yaw_rate);
  ReferencePtr out = boost::make_shared<Reference>();
  {
    std::lock_guard<std::mutex> l(mutex_);
    const double now = m->header.stamp.toSec();
    if (finite) {
      planner_ = r;
      have_planner_ = true;
    } else {
      if (warn_.allow("reference non-finite")) NODELET_WARN("flight: non-finite planner reference (stamp %.3f) ignored; keeping the last one", now);
    }
    const controller::ReferenceState x = machine_.reference(now, have_planner_ ? &planner_ : nullptr);
    out->header.stamp = m->header.stamp;  // lockstep: one reference per planner reference
    out->header.frame_id = machine_.mode() == FlightMode::kMission ? m->header.frame_id : state_frame_;
    fillReferenceMsg(x, *out);
  }
  ZeroCopyLedger::instance().notePublished(reference_pub_.getTopic(), out);
  reference_pub_.publish(out);  // never touched after this
}

void FlightManagerRos::onController(const ControlInput::ConstPtr& m) {
  ZeroCopyLedger::instance().noteReceived(controller_sub_.getTopic(), name_, m);
  std::lock_guard<std::mutex> l(mutex_);
  const double now = m->header.stamp.toSec();
  last_controller_ = now;
  const model::StickInput u{m->lat, m->lon, m->col, m->ped};
  if (machine_.stickSource(manualActive(now)) == StickSource::kController) {
    const bool sat = !u.valid() || std::fabs(u.lat) >= saturation_level_ || std::fabs(u.lon) >= saturation_level_ ||
                     std::fabs(u.col) >= saturation_level_ || std::fabs(u.ped) >= saturation_level_;
    health_.control(now, sat);
  } else {
    health_.control(now, false);
  }
  publishSticks(u, m->header.stamp, m->header.frame_id);
}

void FlightManagerRos::onFailsafeRequest(const std_msgs::String::ConstPtr& m) {
  if (m->data.empty()) {
    NODELET_WARN("flight: failsafe/request with no reason ignored");
    return;
  }
  std::lock_guard<std::mutex> l(mutex_);
  const double now = ros::Time::now().toSec();
  if (machine_.failsafe(FailsafeAction::kLand, m->data, now))
    NODELET_WARN("flight: %s -> %s (%s)", toString(FailsafeAction::kLand), toString(machine_.mode()), machine_.reason().c_str());
  else
    NODELET_WARN("flight: failsafe/request '%s' changes nothing in state %s", m->data.c_str(), toString(machine_.mode()));
}

void FlightManagerRos::onManual(const ControlInput::ConstPtr& m) {
  const model::StickInput u{m->lat, m->lon, m->col, m->ped};
  std::lock_guard<std::mutex> l(mutex_);
  if (!u.valid()) {
    if (warn_.allow("manual out of range"))
      NODELET_WARN("flight: manual/input (lat %g, lon %g, col %g, ped %g) refused: each must be finite "
                   "and in [-1, 1]", m->lat, m->lon, m->col, m->ped);
    return;
  }
  const double now = ros::Time::now().toSec();
  const double t = m->header.stamp.toSec();
  if (now - t > manual_timeout_s_ || t > now + 0.05) {
    if (warn_.allow("manual stale"))
      NODELET_WARN("flight: manual/input refused: stale stamp %.3f s (now %.3f s, timeout %.2f s)", t, now,
                   manual_timeout_s_);
    return;
  }
  const bool was = manualActive(now);
  manual_ = u;
  manual_stamp_ = t;
  if (!was) NODELET_WARN("flight: manual override (state %s)", toString(machine_.mode()));
}

void FlightManagerRos::publishSticks(const model::StickInput& controller, const ros::Time& stamp,
                                     const std::string& frame) {
  const double now = stamp.toSec();
  const bool manual = manualActive(now);
  model::StickInput u = machine_.sticks(controller, manual ? &manual_ : nullptr, now);
  if (level_attitude_ && machine_.stickSource(manual) == StickSource::kController) u.lat = u.lon = 0.0;
  ControlInputPtr out = boost::make_shared<ControlInput>();
  out->header.stamp = stamp;
  out->header.frame_id = frame;
  out->lat = u.lat;
  out->lon = u.lon;
  out->col = u.col;
  out->ped = u.ped;
  ZeroCopyLedger::instance().notePublished(control_pub_.getTopic(), out);
  control_pub_.publish(out);
}

void FlightManagerRos::onClock(const rosgraph_msgs::Clock::ConstPtr& m) {
  const double now = m->clock.toSec();
  std::lock_guard<std::mutex> l(mutex_);
  // On the tick grid only (k * period, to the ns), so that lock-stepped sticks line up.
  const int64_t ns = static_cast<int64_t>(m->clock.toNSec()), period_ns = std::llround(tick_period_s_ * 1e9);
  if (ns % period_ns != 0) return;
  tick(now);
  // The controller is silent (no estimate): the manager answers the tick itself.
  if (started_ && now - last_controller_ > 1.5 * tick_period_s_) publishSticks(model::StickInput{}, m->clock, "base_link");
}

void FlightManagerRos::onTimer(const ros::TimerEvent& e) {
  std::lock_guard<std::mutex> l(mutex_);
  const double now = e.current_real.toSec();
  tick(now);
  if (started_ && now - last_controller_ > 1.5 * tick_period_s_) publishSticks(model::StickInput{}, e.current_real, "base_link");
}

void FlightManagerRos::tick(double now) {
  if (!std::isfinite(now) || now <= 0.0) return;
  if (last_tick_ < 0.0) health_.start(now);
  last_tick_ = now;
  const bool flying = machine_.mode() == FlightMode::kHovering || machine_.mode() == FlightMode::kMission;
  const HealthVerdict v = health_.evaluate(now, flying);
  last_verdict_ = v;
  machine_.setPreflight(v.all_ok(), v.reason.empty() ? "" : v.reason);
  if (v.action != FailsafeAction::kNone) {
    // The velocity is not trusted: brake the one from before the first failed flow frame.
    const controller::VehicleState* trusted = nullptr;
    const double since = health_.flowInnovationSince();
    if (v.action == FailsafeAction::kLandLevel && std::isfinite(since))
      for (auto it = recent_.rbegin(); it != recent_.rend(); ++it)
        if (it->t <= since - 0.1) {
          trusted = &it->s;
          break;
        }
    if (machine_.failsafe(v.action, v.reason, now, trusted))
      NODELET_WARN("flight: %s -> %s (%s)", toString(v.action), toString(machine_.mode()), machine_.reason().c_str());
  } else if (v.hover_clear && machine_.failsafeInForce() == FailsafeAction::kHover) {
    if (machine_.clearHover("checks ok", now)) NODELET_INFO("flight: %s", machine_.reason().c_str());
  }
  // An open-loop landing (the IMU or the estimate was lost) once everything it needs is back:
  // IMU, estimate, baro, a valid flow and no failed flow innovation test, for open_loop_recover_s.
  if (machine_.mode() == FlightMode::kLanding && machine_.failsafeInForce() == FailsafeAction::kLandOpenLoop) {
    bool back = health_.flowInvalidFor(now) < 0.2 && std::isnan(health_.flowInnovationSince());
    for (Check c : {Check::kImu, Check::kEstimateStale, Check::kEstimateDiverged, Check::kBaro})
      back = back && v.checks[static_cast<size_t>(c)].ok;
    if (!back) recover_since_ = -1.0;
    else if (recover_since_ < 0.0) recover_since_ = now;
    if (back && now - recover_since_ >= open_loop_recover_s_ &&
        machine_.closeLoopAgain("IMU, estimate and flow back", now))
      NODELET_WARN("flight: land_open_loop -> land (%s)", machine_.reason().c_str());
  } else {
    recover_since_ = -1.0;
  }
  // Flow lost: hover closed loop on the IMU-propagated estimate at first (it still brakes), then
  // hold a level attitude (the estimate's velocity drifts without flow) until it lands.
  level_attitude_ = v.checks[static_cast<size_t>(Check::kFlow)].action == FailsafeAction::kHover &&
                    health_.flowInvalidFor(now) > flow_level_after_s_;
  machine_.tick(now);
  autoSequence(now);
  publishStateIfChanged(now, false);
  if (last_diag_ < 0.0 || now - last_diag_ >= 1.0) {
    last_diag_ = now;
    publishDiagnostics(now, v);
  }
}

void FlightManagerRos::autoSequence(double now) {
  if (auto_takeoff_at_s_ >= 0.0 && !auto_takeoff_done_ && now >= auto_takeoff_at_s_) {
    if (machine_.mode() == FlightMode::kDisarmed) {
      const Decision d = machine_.request(Command::kArm, now, now);
      if (!d.accepted && warn_.allow("auto arm " + LogThrottle::kind(d.reason), 2.0)) NODELET_WARN("flight: auto arm: %s", d.reason.c_str());
    }
    if (machine_.mode() == FlightMode::kArmed) {
      const Decision d = machine_.request(Command::kTakeoff, now, now);
      if (d.accepted) auto_takeoff_done_ = true;
      else if (warn_.allow("auto take-off " + LogThrottle::kind(d.reason), 2.0)) NODELET_WARN("flight: auto take-off: %s", d.reason.c_str());
    }
  }
  if (auto_mission_ && !auto_mission_done_ && machine_.mode() == FlightMode::kHovering &&
      machine_.failsafeInForce() == FailsafeAction::kNone) {
    if (machine_.request(Command::kMissionStart, now, now).accepted) auto_mission_done_ = true;
  }
  if (auto_land_at_s_ >= 0.0 && !auto_land_done_ && now >= auto_land_at_s_ && machine_.airborne()) {
    if (machine_.request(Command::kLand, now, now).accepted) auto_land_done_ = true;
  }
}

Decision FlightManagerRos::handle(Command c, double now, double stamp, double height) {
  const Decision d = machine_.request(c, now, stamp, height);
  if (d.accepted)
    NODELET_INFO("flight: %s: %s", toString(c), d.reason.c_str());
  else
    NODELET_WARN("flight: %s", d.reason.c_str());
  publishStateIfChanged(now, false);
  return d;
}

bool FlightManagerRos::onCommand(FlightCommand::Request& req, FlightCommand::Response& res) {
  std::lock_guard<std::mutex> l(mutex_);
  const double now = ros::Time::now().toSec();
  Command c;
  if (!parseCommand(req.command, &c)) {
    res.accepted = false;
    res.reason = "unknown command '" + req.command + "' (arm, takeoff, mission_start, mission_stop, land, disarm)";
    NODELET_WARN("flight: %s", res.reason.c_str());
  } else {
    const Decision d = handle(c, now, req.stamp.toSec(), req.height == 0.0 ? std::nan("") : req.height);
    res.accepted = d.accepted;
    res.reason = d.reason;
  }
  res.state = toString(machine_.mode());
  return true;
}

bool FlightManagerRos::onTrigger(Command c, std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
  std::lock_guard<std::mutex> l(mutex_);
  const double now = ros::Time::now().toSec();
  const Decision d = handle(c, now, now, std::nan(""));
  res.success = d.accepted;
  res.message = d.reason;
  return true;
}

void FlightManagerRos::publishStateIfChanged(double now, bool force) {
  const bool changed = machine_.mode() != published_mode_ || machine_.reason() != published_reason_;
  if (!force && !changed && now - last_state_pub_ < 1.0) return;
  if (changed) NODELET_INFO("flight: state %s (%s)", toString(machine_.mode()), machine_.reason().c_str());
  published_mode_ = machine_.mode();
  published_reason_ = machine_.reason();
  last_state_pub_ = now;
  FlightStatePtr m = boost::make_shared<FlightState>();
  m->header.stamp = ros::Time(std::max(0.0, now));
  m->state = static_cast<uint8_t>(machine_.mode());
  m->state_name = toString(machine_.mode());
  m->reason = machine_.reason();
  m->time_in_state = machine_.timeInMode(now);
  m->armed = machine_.mode() != FlightMode::kDisarmed;
  m->failsafe = toString(machine_.failsafeInForce());
  m->manual_override = manualActive(now);
  static const char* sources[] = {"idle", "controller", "manual", "open_loop"};
  m->stick_source = sources[static_cast<int>(machine_.stickSource(m->manual_override))];
  state_pub_.publish(m);

  visualization_msgs::MarkerPtr k = boost::make_shared<visualization_msgs::Marker>();
  k->header.stamp = m->header.stamp;
  k->header.frame_id = "base_link";
  k->ns = "flight";
  k->type = visualization_msgs::Marker::TEXT_VIEW_FACING;
  k->action = visualization_msgs::Marker::ADD;
  k->pose.position.z = 0.6;
  k->pose.orientation.w = 1.0;
  k->scale.z = 0.4;  // text height [m], legible in the top-down view of a hall
  std::string text = m->state_name + (m->failsafe != "none" ? " [failsafe " + m->failsafe + "]" : "") + "\n" + m->reason;
  bool failing = false;
  for (size_t i = 0; i < last_verdict_.checks.size(); ++i)
    if (!last_verdict_.checks[i].ok) {
      text += std::string("\n") + toString(static_cast<Check>(i)) + ": " + last_verdict_.checks[i].message;
      failing = true;
    }
  k->text = text;
  const bool ok = m->failsafe == "none" && !failing;
  k->color.r = ok ? 0.2f : 1.0f;
  k->color.g = ok ? 1.0f : (m->failsafe == "none" || m->failsafe == "hover" ? 0.8f : 0.2f);
  k->color.b = 0.2f;
  k->color.a = 1.0f;
  marker_pub_.publish(k);
}

void FlightManagerRos::publishDiagnostics(double now, const HealthVerdict& v) {
  diagnostic_msgs::DiagnosticArrayPtr a = boost::make_shared<diagnostic_msgs::DiagnosticArray>();
  a->header.stamp = ros::Time(now);
  for (size_t i = 0; i < v.checks.size(); ++i) {
    diagnostic_msgs::DiagnosticStatus s;
    const CheckStatus& c = v.checks[i];
    s.name = std::string("flight: ") + toString(static_cast<Check>(i));
    s.hardware_id = "uav";
    s.level = c.ok ? diagnostic_msgs::DiagnosticStatus::OK
                   : c.action >= FailsafeAction::kLand ? diagnostic_msgs::DiagnosticStatus::ERROR
                                                       : diagnostic_msgs::DiagnosticStatus::WARN;
    s.message = c.message;
    diagnostic_msgs::KeyValue kv;
    kv.key = "failsafe_action";
    kv.value = toString(c.action);
    s.values.push_back(kv);
    a->status.push_back(s);
  }
  diagnostic_msgs::DiagnosticStatus s;
  s.name = "flight: state";
  s.hardware_id = "uav";
  s.level = machine_.failsafeInForce() == FailsafeAction::kNone ? diagnostic_msgs::DiagnosticStatus::OK
                                                                : diagnostic_msgs::DiagnosticStatus::WARN;
  s.message = std::string(toString(machine_.mode())) + ": " + machine_.reason();
  a->status.push_back(s);
  diag_pub_.publish(a);
}

}  // namespace flight
}  // namespace uav_indoor_nav
