#include "uav_indoor_nav/estimator/estimator_ros.h"
#include "uav_indoor_nav/common/checked_param.h"
#include "uav_indoor_nav/estimator/flow_sample_msg.h"
#include "uav_indoor_nav/estimator/laser_sample_msg.h"

#include <nav_msgs/Odometry.h>

#include <cmath>
#include <limits>

#include <nodelet/nodelet.h>

#include "uav_indoor_nav/common/frames.h"
#include "uav_indoor_nav/common/zero_copy_ledger.h"

namespace uav_indoor_nav {
namespace estimator {

namespace {
const char* statusText(InputStatus s) {
  switch (s) {
    case InputStatus::kRejectedNonFinite: return "NaN/inf or impossible value";
    case InputStatus::kRejectedNonPositiveDt: return "repeated stamp (dt <= 0)";
    case InputStatus::kRejectedBackwards: return "stamp earlier than the previous one";
    case InputStatus::kRejectedTooOld: return "stamp older than the kept history";
    default: return "accepted";
  }
}
Eigen::Quaterniond toEigen(const geometry_msgs::Quaternion& q) { return {q.w, q.x, q.y, q.z}; }
Eigen::Vector3d toEigen(const geometry_msgs::Vector3& v) { return {v.x, v.y, v.z}; }
}  // namespace

EstimatorRos::EstimatorRos(ros::NodeHandle nh, ros::NodeHandle pnh, const std::string& name)
    : nh_(nh), pnh_(pnh), name_(name), updater_(nh, pnh) {
  pnh_.param<std::string>("odom_frame", odom_frame_, "odom");
  pnh_.param<std::string>("base_frame", base_frame_, "base_link");
  pnh_.param("publish_tf", publish_tf_, true);
  pnh_.param("rate", base_config_.rate_hz, 50.0);
  pnh_.param("attitude_sigma_rp", attitude_sigma_rp_, 0.2 * M_PI / 180.0);    // [rad]
  pnh_.param("attitude_sigma_yaw", attitude_sigma_yaw_, 2.0 * M_PI / 180.0);  // [rad]
  pnh_.param("rate_sigma", rate_sigma_, 0.005);                              // [rad/s]
  pnh_.param("gravity", base_config_.gravity, base_config_.gravity);
  pnh_.param("range_offset_m", range_offset_m_, 0.0);
  if (!std::isfinite(range_offset_m_) || std::abs(range_offset_m_) > 1.0) {
    NODELET_ERROR("range_offset_m %.3f is outside [-1, 1] m: using 0", range_offset_m_);
    range_offset_m_ = 0.0;
  }
  // [s] 0 = the AHRS yaw + laser offset as it comes
  base_config_.heading_smoothing_s =
      checkedParam(pnh_, "estimator", "heading_smoothing_s", base_config_.heading_smoothing_s, 0.0, 10.0);
  estimator_.setConfig(base_config_);

  // The reconfigure server reads the private parameters (filter, initial_height, p0, Q, R, ...)
  // and calls reconfigure() once before any data arrive.
  reconfigure_.reset(new dynamic_reconfigure::Server<uav_indoor_nav::EstimatorConfig>(pnh_));
  reconfigure_->setCallback([this](uav_indoor_nav::EstimatorConfig& c, uint32_t level) { reconfigure(c, level); });

  // Deep: out-of-process listeners (metrics, replay checks, rosbag) at several times real time.
  odom_pub_ = nh_.advertise<nav_msgs::Odometry>("odom", 500);
  const ros::TransportHints hints = ros::TransportHints().tcpNoDelay();
  imu_sub_ = nh_.subscribe("imu/data", 200, &EstimatorRos::imuCallback, this, hints);
  baro_sub_ = nh_.subscribe("baro/pressure", 100, &EstimatorRos::baroCallback, this, hints);
  flow_sub_ = nh_.subscribe("flow/twist", 100, &EstimatorRos::flowCallback, this, hints);
  laser_sub_ = nh_.subscribe("laser_odom/odom", 100, &EstimatorRos::laserCallback, this, hints);
  range_sub_ = nh_.subscribe("range/down", 100, &EstimatorRos::rangeCallback, this, hints);
  // The flight manager's state: disarmed, armed and landed mean standing on the floor with idle
  // sticks (zero-velocity updates). Without a flight manager nothing changes.
  flight_state_sub_ = nh_.subscribe("flight/state", 10, &EstimatorRos::flightStateCallback, this, hints);
  recalibrate_srv_ = pnh_.advertiseService("recalibrate_baro", &EstimatorRos::recalibrate, this);

  updater_.setHardwareID("state_estimator");
  updater_.add("estimator", this, &EstimatorRos::diagnose);
  const double period = checkedParam(pnh_, "estimator", "diagnostic_period", 1.0, 0.01, 3600.0);  // [s]
  // Wall timer: diagnostics keep coming when sim time stops; not in the data path.
  diag_timer_ = nh_.createWallTimer(ros::WallDuration(period), [this](const ros::WallTimerEvent&) {
    updater_.force_update();
  });
}

void EstimatorRos::reconfigure(uav_indoor_nav::EstimatorConfig& c, uint32_t /*level*/) {
  std::lock_guard<std::mutex> lock(mutex_);
  EstimatorConfig e = base_config_;
  e.filter = c.filter == "paper" ? FilterType::kPaper : FilterType::kBias;
  if (c.filter != "paper" && c.filter != "bias") {
    NODELET_WARN_STREAM("unknown filter '" << c.filter << "', using 'bias'");
    c.filter = "bias";
  }
  e.initial_height = c.initial_height;
  e.p0_pa = c.p0;
  e.baro_init_samples = c.baro_init_samples;
  e.paper_noise = {c.paper_q_position, c.paper_q_velocity, 0.0};
  e.bias_noise = {c.bias_q_position, c.bias_q_velocity, c.bias_q_bias};
  e.baro_sigma_m = c.baro_sigma;
  e.flow_sigma_mps = c.flow_sigma;
  e.use_flow_covariance = c.use_flow_covariance;
  e.baro_gate_chi2 = c.baro_gate_chi2;
  e.flow_gate_chi2 = c.flow_gate_chi2;
  e.max_consecutive_rejections = c.max_consecutive_rejections;
  e.consistent_rejections = c.consistent_rejections;
  e.history_s = c.history;
  e.time_jump_reset_s = c.time_jump_reset;
  e.max_gap_s = c.max_gap;
  e.use_laser = c.use_laser;
  e.laser_flow_height = c.laser_flow_height;
  e.laser_gate_chi2 = c.laser_gate_chi2;
  e.laser_min_sigma_mps = c.laser_min_sigma;
  e.laser_position = c.laser_position;
  e.laser_position_min_sigma_m = c.laser_position_min_sigma;
  e.scale_window_s = c.scale_window;
  e.scale_max_rel_sigma = c.scale_max_rel_sigma;
  e.scale_height_rel_sigma = c.scale_height_rel_sigma;
  e.scale_laser_sigma_fraction = c.scale_laser_sigma_fraction;
  e.laser_weak_sigma_m = c.laser_weak_sigma;
  e.laser_jump_window_s = c.laser_jump_window;
  e.laser_jump_reanchor_rejections = c.laser_jump_reanchor_rejections;
  e.use_range = c.use_range;
  e.range_min_sigma_m = c.range_min_sigma;
  e.range_step_m = c.range_step;
  e.range_force_after = c.range_force_after;
  e.scale_skip_with_range_s = c.scale_skip_with_range;
  e.scale_steady_laser_offset = c.scale_steady_laser_offset;
  e.baro_offset_noise = c.baro_offset_noise;
  e.baro_offset_sigma0_m = c.baro_offset_sigma0;
  e.at_rest_sigma_mps = c.at_rest_sigma;
  e.baro_offset_tau_s = c.baro_offset_tau;
  e.use_flow_climb = c.use_flow_climb;
  e.climb_min_sigma_mps = c.climb_min_sigma;
  e.climb_gate_chi2 = c.climb_gate_chi2;
  e.climb_max_speed_mps = c.climb_max_speed;
  e.climb_cruise_after_s = c.climb_cruise_after;
  e.climb_mount_sigma_rad = c.climb_mount_sigma;
  e.climb_leak_tau_s = c.climb_leak_tau;
  e.climb_leak_min_excitation = c.climb_leak_min_excitation;
  e.climb_max_rate_mps = c.climb_max_rate;
  e.use_floor = c.use_floor;
  e.floor_height_m = c.floor_height;
  estimator_.setConfig(e);
  NODELET_INFO("filter %s, initial_height %.2f m, P0 %s", c.filter.c_str(),
                 c.initial_height, c.p0 > 0.0 ? std::to_string(c.p0).c_str() : "from the first samples");
}

bool EstimatorRos::recalibrate(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (estimator_.config().p0_pa > 0.0) {
    res.success = false;
    res.message = "P0 is fixed by the p0 parameter";
    return true;
  }
  estimator_.recalibrateBaro();
  res.success = true;
  res.message = "P0 taken from the next baro_init_samples pressures (keep the vehicle at rest)";
  return true;
}

void EstimatorRos::warnRejected(const char* topic, InputStatus s, double stamp) {
  std::size_t held = 0;
  if (warn_.allow(std::string(topic) + ":" + statusText(s), &held))
    NODELET_WARN("%s rejected (%s) at stamp %.3f (%zu more like it since the last warning)", topic, statusText(s),
                 stamp, held);
}

void EstimatorRos::imuCallback(const sensor_msgs::ImuConstPtr& msg) {
  std::lock_guard<std::mutex> lock(mutex_);
  ImuSample s;
  s.t = msg->header.stamp.toSec();
  s.q_ned_frd = frames::enuFluToNedFrd(toEigen(msg->orientation));
  s.specific_force_frd = frames::fluToFrd(toEigen(msg->linear_acceleration));
  s.angular_velocity_frd = frames::fluToFrd(toEigen(msg->angular_velocity));
  // A zero quaternion would convert to the identity: mark it unusable before the conversion hides it.
  if (!frames::usableQuaternion(toEigen(msg->orientation))) s.q_ned_frd.coeffs().setConstant(std::nan(""));
  const StateEstimator::ImuResult r = estimator_.addImu(s);
  if (r.reset && warn_.allow("imu/data reset"))
    NODELET_WARN("IMU stamp jumped to %.3f s (bag loop or dropout): filter reset", s.t);
  if (r.gap > 0.0 && warn_.allow("imu/data gap"))
    NODELET_WARN("imu/data: %.3f s without samples before %.3f (lost: driver, queue overflow or a "
                 "bag played faster than this machine can follow)", r.gap, s.t);
  if (r.status != InputStatus::kAccepted) {
    warnRejected("imu/data", r.status, s.t);
    return;
  }
  if (r.tick) publish(*msg);
}

void EstimatorRos::baroCallback(const sensor_msgs::FluidPressureConstPtr& msg) {
  std::lock_guard<std::mutex> lock(mutex_);
  const InputStatus st = estimator_.addBaro(msg->header.stamp.toSec(), msg->fluid_pressure);
  if (st != InputStatus::kAccepted) warnRejected("baro/pressure", st, msg->header.stamp.toSec());
}

void EstimatorRos::flowCallback(const geometry_msgs::TwistWithCovarianceStampedConstPtr& msg) {
  std::lock_guard<std::mutex> lock(mutex_);
  bool partial = false;
  const FlowSample f = flowSampleFromTwist(*msg, &partial);
  if (partial && warn_.allow("flow/twist partial covariance"))  // one axis given, the other 0 or -1
    NODELET_WARN("flow/twist: covariance given for one axis only (xx %g, yy %g): flow_sigma used",
                 msg->twist.covariance[0], msg->twist.covariance[7]);
  const InputStatus st = estimator_.addFlow(f);
  if (st != InputStatus::kAccepted) warnRejected("flow/twist", st, f.t);
}

void EstimatorRos::laserCallback(const nav_msgs::OdometryConstPtr& msg) {
  std::lock_guard<std::mutex> lock(mutex_);
  const LaserSample l = laserSampleFromOdometry(*msg);
  const InputStatus st = estimator_.addLaser(l);
  if (st != InputStatus::kAccepted) warnRejected("laser_odom/odom", st, l.t);
}

void EstimatorRos::rangeCallback(const sensor_msgs::RangeConstPtr& msg) {
  std::lock_guard<std::mutex> lock(mutex_);
  RangeSample r;
  r.t = msg->header.stamp.toSec();
  r.range_m = msg->range;
  r.min_range_m = msg->min_range;
  r.max_range_m = msg->max_range;
  r.offset_m = range_offset_m_;
  const InputStatus st = estimator_.addRange(r);
  if (st != InputStatus::kAccepted) warnRejected("range/down", st, r.t);
}

void EstimatorRos::flightStateCallback(const uav_indoor_nav::FlightStateConstPtr& msg) {
  std::lock_guard<std::mutex> lock(mutex_);
  using S = uav_indoor_nav::FlightState;
  const bool at_rest = msg->state == S::DISARMED || msg->state == S::ARMED || msg->state == S::LANDED;
  if (at_rest != estimator_.atRest())
    NODELET_INFO("flight state %s: %s", msg->state_name.c_str(),
                 at_rest ? "at rest on the floor (zero-velocity updates)" : "may move (no zero-velocity updates)");
  estimator_.setAtRest(at_rest);
}

void EstimatorRos::publish(const sensor_msgs::Imu& imu) {
  const EstimatorOutput& o = estimator_.output();
  nav_msgs::OdometryPtr odom(new nav_msgs::Odometry);
  odom->header.stamp = ros::Time(o.t);
  odom->header.frame_id = odom_frame_;
  odom->child_frame_id = base_frame_;
  const Eigen::Vector3d p = frames::nedToEnu(o.position_ned);
  const Eigen::Quaterniond q = frames::nedFrdToEnuFlu(o.q_ned_frd).normalized();
  const Eigen::Matrix3d R = q.toRotationMatrix();  // base_link (FLU) -> odom (ENU)
  const Eigen::Matrix3d M = frames::enuToNed();    // symmetric permutation: its own inverse
  const Eigen::Matrix3d Pp = M * o.position_covariance * M;
  const Eigen::Vector3d v_body = R.transpose() * frames::nedToEnu(o.velocity_ned);
  const Eigen::Matrix3d Pv = R.transpose() * (M * o.velocity_covariance * M) * R;
  odom->pose.pose.position.x = p.x();
  odom->pose.pose.position.y = p.y();
  odom->pose.pose.position.z = p.z();
  odom->pose.pose.orientation.w = q.w();
  odom->pose.pose.orientation.x = q.x();
  odom->pose.pose.orientation.y = q.y();
  odom->pose.pose.orientation.z = q.z();
  odom->twist.twist.linear.x = v_body.x();
  odom->twist.twist.linear.y = v_body.y();
  odom->twist.twist.linear.z = v_body.z();
  odom->twist.twist.angular = imu.angular_velocity;
  const bool imu_att_cov = imu.orientation_covariance[0] > 0.0;
  const bool imu_rate_cov = imu.angular_velocity_covariance[0] > 0.0;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      odom->pose.covariance[r * 6 + c] = Pp(r, c);
      odom->twist.covariance[r * 6 + c] = Pv(r, c);
      odom->pose.covariance[(r + 3) * 6 + c + 3] =
          imu_att_cov ? imu.orientation_covariance[r * 3 + c]
                      : (r == c ? std::pow(r < 2 ? attitude_sigma_rp_ : attitude_sigma_yaw_, 2) : 0.0);
      // Heading corrected by the laser: its offset's variance plus the AHRS white noise.
      if (r == 2 && c == 2 && o.heading_variance > 0.0)
        odom->pose.covariance[35] = o.heading_variance + std::pow(estimator_.config().heading_meas_sigma, 2);
      odom->twist.covariance[(r + 3) * 6 + c + 3] =
          imu_rate_cov ? imu.angular_velocity_covariance[r * 3 + c] : (r == c ? rate_sigma_ * rate_sigma_ : 0.0);
    }
  if (publish_tf_) {
    geometry_msgs::TransformStamped tf;
    tf.header = odom->header;
    tf.child_frame_id = base_frame_;
    tf.transform.translation.x = p.x();
    tf.transform.translation.y = p.y();
    tf.transform.translation.z = p.z();
    tf.transform.rotation = odom->pose.pose.orientation;
    tf_.sendTransform(tf);
  }
  ZeroCopyLedger::instance().notePublished(odom_pub_.getTopic(), odom);
  odom_pub_.publish(odom);
}

void EstimatorRos::diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat) {
  std::lock_guard<std::mutex> lock(mutex_);
  const EstimatorCounters& c = estimator_.counters();
  const double now = estimator_.lastImuTime();
  const double span = now - last_diag_stamp_;
  auto rate = [&](std::uint64_t a, std::uint64_t b) {
    return std::isfinite(span) && span > 0.0 && a >= b ? (a - b) / span : 0.0;
  };
  const double since_flow = estimator_.lastFlowTime() > -1e300 ? now - estimator_.lastFlowTime() : -1.0;
  stat.add("filter", estimator_.config().filter == FilterType::kPaper ? "paper" : "bias");
  stat.add("imu samples", c.imu);
  stat.add("baro samples", c.baro);
  stat.add("flow samples", c.flow);
  stat.add("imu rate [Hz, stamp time]", rate(c.imu, last_counters_.imu));
  stat.add("baro rate [Hz, stamp time]", rate(c.baro, last_counters_.baro));
  stat.add("flow rate [Hz, stamp time]", rate(c.flow, last_counters_.flow));
  stat.add("odom rate [Hz, stamp time]", rate(c.ticks, last_counters_.ticks));
  stat.add("time since last flow [s]", since_flow);
  stat.add("baro gate rejections", c.baro_gate_rejections);
  stat.add("flow gate rejections", c.flow_gate_rejections);
  stat.add("baro forced updates", c.baro_forced);
  stat.add("flow forced updates", c.flow_forced);
  stat.add("laser samples", c.laser);
  stat.add("laser gaps", c.laser_gaps);
  stat.add("laser gate rejections", c.laser_gate_rejections);
  stat.add("laser forced updates", c.laser_forced);
  stat.add("laser/flow heights", c.scale_heights);
  stat.add("laser/flow height gate rejections", c.scale_gate_rejections);
  stat.add("laser/flow heights forced", c.scale_forced);
  stat.add("laser heading rejections", c.heading_rejections);
  stat.add("laser anchors", c.laser_anchors);
  stat.add("range samples", c.range);
  stat.add("range out of limits", c.range_out_of_limits);
  stat.add("range gate rejections", c.range_gate_rejections);
  stat.add("range forced", c.range_forced);
  stat.add("flow climb rates", c.climb);
  stat.add("flow climb gate rejections", c.climb_gate_rejections);
  stat.add("flow climb rates not used (moving)", c.climb_skipped_moving);
  stat.add("floor constraints (estimate below the floor)", c.floor_constraints);
  stat.add("laser/flow heights skipped (range)", c.scale_skipped_range);
  stat.add("laser/flow heights skipped (laser gated)", c.scale_skipped_laser_gated);
  stat.add("laser/flow heights skipped (laser weak along the motion)", c.scale_skipped_weak);
  stat.add("laser positions with a weak axis (fused along the strong one)", c.laser_weak_positions);
  stat.add("laser re-anchors after a weak stretch", c.laser_weak_reanchors);
  stat.add("laser positions forced (a steady offset)", c.laser_position_forced);
  stat.add("laser re-anchors after a jump of the chain", c.laser_jump_reanchors);
  stat.add("at rest (flight state)", estimator_.atRest());
  stat.add("zero-velocity updates", c.at_rest_updates);
  stat.add("baro offset [m]", estimator_.output().baro_offset);
  stat.add("baro offset sigma [m]", std::sqrt(std::max(0.0, estimator_.output().baro_offset_variance)));
  stat.add("flow climb leak per m/s forward, right [m/s]", std::to_string(estimator_.output().climb_leak.x()) + ", " +
                                                                 std::to_string(estimator_.output().climb_leak.y()));
  stat.add("heading offset [deg]", estimator_.output().heading_offset * 180.0 / M_PI);
  stat.add("flow scale (laser / flow)", estimator_.output().flow_scale);
  stat.add("rejected non-finite", c.non_finite);
  stat.add("rejected dt <= 0", c.non_positive_dt);
  stat.add("rejected backwards stamps", c.backwards);
  stat.add("rejected too old", c.too_old);
  stat.add("resets", c.resets);
  stat.add("imu gaps", c.imu_gaps);
  stat.add("P0 [Pa]", estimator_.p0());
  stat.add("P0 calibrated", estimator_.baroCalibrated());
  if (!estimator_.initialized())
    stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "no IMU data yet");
  else if (since_flow < 0.0 || since_flow > 0.5)
    stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "no recent flow: velocity from IMU only");
  else if (c.non_finite + c.non_positive_dt + c.backwards > last_counters_.non_finite +
                                                              last_counters_.non_positive_dt + last_counters_.backwards)
    stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "bad input rejected");
  else
    stat.summary(diagnostic_msgs::DiagnosticStatus::OK, "running");
  last_counters_ = c;
  last_diag_stamp_ = now;
}

}  // namespace estimator
}  // namespace uav_indoor_nav
