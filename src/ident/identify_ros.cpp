#include "uav_indoor_nav/ident/identify_ros.h"

#include <nodelet/nodelet.h>  // NODELET_* logging macros (use getName())
#include <std_msgs/String.h>

#include <boost/make_shared.hpp>
#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "uav_indoor_nav/common/zero_copy_ledger.h"
#include "uav_indoor_nav/controller/controller_ros.h"

namespace uav_indoor_nav {
namespace ident {

namespace {

// A double parameter if set; a set parameter that is not a number throws, naming it.
void optionalDouble(const ros::NodeHandle& pnh, const std::string& name, double* v) {
  if (!pnh.hasParam(name)) return;
  XmlRpc::XmlRpcValue x;
  pnh.getParam(name, x);
  if (x.getType() == XmlRpc::XmlRpcValue::TypeDouble)
    *v = static_cast<double>(x);
  else if (x.getType() == XmlRpc::XmlRpcValue::TypeInt)
    *v = static_cast<int>(x);
  else
    throw std::invalid_argument(pnh.resolveName(name) + " is not a number");
}

}  // namespace

SessionConfig readSessionConfig(const ros::NodeHandle& pnh) {
  SessionConfig c;
  std::string channels = "lat lon col ped";
  if (pnh.hasParam("channels") && !pnh.getParam("channels", channels))
    throw std::invalid_argument(pnh.resolveName("channels") + " is not a string (e.g. \"lat lon col ped\")");
  std::replace(channels.begin(), channels.end(), ',', ' ');
  std::istringstream words(channels);
  c.channels.clear();
  for (std::string w; words >> w;) {
    StickChannel ch;
    if (!parseStickChannel(w, &ch))
      throw std::invalid_argument(pnh.resolveName("channels") + ": '" + w + "' is not lat, lon, col or ped");
    c.channels.push_back(ch);
  }
  optionalDouble(pnh, "start_settle_s", &c.start_settle_s);
  optionalDouble(pnh, "settle_s", &c.settle_s);
  optionalDouble(pnh, "settle_timeout_s", &c.settle_timeout_s);
  optionalDouble(pnh, "max_hover_speed_mps", &c.max_hover_speed_mps);
  optionalDouble(pnh, "max_amplitude", &c.max_amplitude);
  optionalDouble(pnh, "box_horizontal_m", &c.box_horizontal_m);
  optionalDouble(pnh, "box_vertical_m", &c.box_vertical_m);
  optionalDouble(pnh, "max_tilt_deg", &c.max_tilt_deg);
  optionalDouble(pnh, "max_channel_s", &c.max_channel_s);
  optionalDouble(pnh, "soft_tilt_fraction", &c.soft_tilt_fraction);
  optionalDouble(pnh, "min_excitation_gain", &c.min_excitation_gain);
  optionalDouble(pnh, "excitation_recover_s", &c.excitation_recover_s);
  // Overrides for every channel (launch args ident_sweep_s, ident_prbs_s, ident_amplitude); <= 0: unset.
  double sweep_s = 0.0, prbs_s = 0.0, amplitude = 0.0;
  optionalDouble(pnh, "sweep_s", &sweep_s);
  optionalDouble(pnh, "prbs_s", &prbs_s);
  optionalDouble(pnh, "amplitude", &amplitude);
  for (StickChannel ch : {StickChannel::kLat, StickChannel::kLon, StickChannel::kCol, StickChannel::kPed}) {
    ChannelPlan& p = c.plan[static_cast<int>(ch)];
    const std::string n = toString(ch);
    optionalDouble(pnh, n + "/sweep/f0_hz", &p.sweep.f0_hz);
    optionalDouble(pnh, n + "/sweep/f1_hz", &p.sweep.f1_hz);
    optionalDouble(pnh, n + "/sweep/amplitude", &p.sweep.amplitude);
    optionalDouble(pnh, n + "/sweep/duration_s", &p.sweep.duration_s);
    optionalDouble(pnh, n + "/sweep/fade_s", &p.sweep.fade_s);
    optionalDouble(pnh, n + "/prbs/bit_period_s", &p.prbs.bit_period_s);
    optionalDouble(pnh, n + "/prbs/amplitude", &p.prbs.amplitude);
    optionalDouble(pnh, n + "/prbs/duration_s", &p.prbs.duration_s);
    double seed = p.prbs.seed;
    optionalDouble(pnh, n + "/prbs/seed", &seed);
    if (!(seed >= 0.0 && seed <= 4294967295.0 && seed == std::floor(seed)))
      throw std::invalid_argument(pnh.resolveName(n + "/prbs/seed") + " = " + std::to_string(seed) +
                                  " is not an integer in [0, 2^32)");
    p.prbs.seed = static_cast<unsigned>(seed);
    if (sweep_s > 0.0) {
      p.sweep.duration_s = sweep_s;
      p.sweep.fade_s = std::min(p.sweep.fade_s, 0.25 * sweep_s);
    }
    if (prbs_s > 0.0) p.prbs.duration_s = prbs_s;
    if (amplitude > 0.0) p.sweep.amplitude = p.prbs.amplitude = amplitude;
  }
  if (amplitude > c.max_amplitude) c.max_amplitude = amplitude;  // an explicit amplitude raises the cap
  const std::string e = c.check();
  if (!e.empty()) throw std::invalid_argument(pnh.resolveName("") + ": " + e);
  return c;
}

IdentifyRos::IdentifyRos(ros::NodeHandle nh, ros::NodeHandle pnh, const std::string& name)
    : nh_(nh), pnh_(pnh), name_(name), warn_(pnh.param("warn_period_s", 2.0)) {
  SessionConfig config;
  try {
    config = readSessionConfig(pnh_);
    session_.reset(new IdentifySession(config));
  } catch (const std::invalid_argument& e) {
    NODELET_FATAL("identify: bad parameter: %s", e.what());
    throw;
  }
  pnh_.param("ready_state", ready_state_, ready_state_);
  max_state_age_s_ = pnh_.param("max_state_age_s", max_state_age_s_);

  // Lockstep: deep queues, nothing dropped; one controller/input per controller/input_raw.
  input_pub_ = nh_.advertise<uav_indoor_nav::ControlInput>("controller/input", 100);
  excitation_pub_ = nh_.advertise<uav_indoor_nav::ControlInput>("ident/excitation", 100);
  status_pub_ = nh_.advertise<std_msgs::String>("ident/status", 10, true);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    publishStatus();
  }
  const auto nodelay = ros::TransportHints().tcpNoDelay();
  state_sub_ = nh_.subscribe("odom", 10, &IdentifyRos::onState, this, nodelay);
  flight_sub_ = nh_.subscribe("flight/state", 10, &IdentifyRos::onFlightState, this, nodelay);
  stick_sub_ = nh_.subscribe("controller/input_raw", 10, &IdentifyRos::onStick, this, nodelay);
  std::string list;
  for (StickChannel ch : config.channels) list += std::string(list.empty() ? "" : " ") + toString(ch);
  NODELET_INFO("identify: channels %s, %.0f s planned after %s; box +-%.2f m horizontal, +-%.2f m vertical, "
               "tilt %.0f deg; %s + excitation -> %s", list.c_str(), config.plannedDuration(),
               ready_state_.empty() ? "start" : ("flight state " + ready_state_).c_str(), config.box_horizontal_m,
               config.box_vertical_m, config.max_tilt_deg, stick_sub_.getTopic().c_str(),
               input_pub_.getTopic().c_str());
}

void IdentifyRos::publishStatus() {
  std_msgs::StringPtr s = boost::make_shared<std_msgs::String>();
  s->data = session_->status();
  NODELET_INFO("identify: %s", s->data.c_str());
  status_pub_.publish(s);
}

void IdentifyRos::onState(const nav_msgs::Odometry::ConstPtr& msg) {
  ZeroCopyLedger::instance().noteReceived(state_sub_.getTopic(), name_, msg);
  const controller::VehicleState s = controller::toVehicleState(*msg);
  const auto& o = msg->pose.pose.orientation;
  const double n2 = o.w * o.w + o.x * o.x + o.y * o.y + o.z * o.z;
  // Body z in the world: R(2,2) = 1 - 2 (x^2 + y^2) for a unit quaternion.
  const double r22 = n2 > 0.25 ? 1.0 - 2.0 * (o.x * o.x + o.y * o.y) / n2 : std::nan("");
  std::lock_guard<std::mutex> lock(mutex_);
  state_.t = msg->header.stamp.toSec();
  state_.position = s.position;
  state_.velocity = s.velocity;
  state_.tilt_rad = std::acos(std::clamp(r22, -1.0, 1.0));
  if (!std::isfinite(r22)) state_.tilt_rad = std::nan("");
  have_state_ = true;
}

void IdentifyRos::onFlightState(const uav_indoor_nav::FlightState::ConstPtr& msg) {
  std::lock_guard<std::mutex> lock(mutex_);
  const bool was_ready = flight_state_ == ready_state_;
  flight_state_ = msg->state_name;
  if (!ready_state_.empty() && was_ready && flight_state_ != ready_state_ && session_->phase() != Phase::kHold &&
      session_->abort("flight state " + flight_state_))
    publishStatus();
}

void IdentifyRos::onStick(const uav_indoor_nav::ControlInput::ConstPtr& msg) {
  ZeroCopyLedger::instance().noteReceived(stick_sub_.getTopic(), name_, msg);
  const Sticks stick{msg->lat, msg->lon, msg->col, msg->ped};
  const double t = msg->header.stamp.toSec();
  SessionStep out;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    SessionSample in = state_;
    in.t = t;
    in.ready = ready_state_.empty() || flight_state_ == ready_state_;
    const bool active = session_->phase() != Phase::kHold && !session_->finished();
    if (!have_state_ || !(t - state_.t <= max_state_age_s_)) {
      // No usable state: in hold wait; once flying, stop the excitation for good.
      if (active) {
        char b[96];
        std::snprintf(b, sizeof b, "state stale (%.2f s old, limit %.2f s)", have_state_ ? t - state_.t : INFINITY,
                      max_state_age_s_);
        session_->abort(b);
      } else if (warn_.allow("no state")) {
        NODELET_WARN("identify: no state on %s within %.2f s of the stick (stamp %.3f); holding",
                     state_sub_.getTopic().c_str(), max_state_age_s_, t);
      }
      in.ready = false;
      in.position.setConstant(std::nan(""));
    }
    if (!in.ready && session_->phase() == Phase::kHold && !ready_state_.empty() && warn_.allow("not ready", 10.0))
      NODELET_INFO("identify: waiting for flight state '%s' (now '%s')", ready_state_.c_str(),
                   flight_state_.empty() ? "none yet" : flight_state_.c_str());
    const std::string before = session_->status();
    const StickChannel ch = session_->channel();
    out = session_->step(in, stick);
    if (session_->status() != before) {
      if (before.rfind("prbs ", 0) == 0 && session_->minExcitationGain() < 1.0)
        NODELET_INFO("identify: %s flown with the excitation scaled down to %.2f at the least (tilt above %.1f deg)",
                     toString(ch), session_->minExcitationGain(),
                     session_->config().soft_tilt_fraction * session_->config().max_tilt_deg);
      publishStatus();
    }
    if (out.excitation_gain < 0.99 && warn_.allow("tilt governor"))
      NODELET_WARN("identify: tilt governor: excitation on %s at %.2f of its plan (tilt %.1f deg now, scaled "
                   "down above %.1f deg, limit %.1f deg)", toString(session_->channel()), out.excitation_gain,
                   in.tilt_rad * 180.0 / M_PI, session_->config().soft_tilt_fraction * session_->config().max_tilt_deg,
                   session_->config().max_tilt_deg);
  }
  if (out.stick_not_finite && warn_.allow("stick not finite"))
    NODELET_WARN("identify: non-finite stick (lat %g, lon %g, col %g, ped %g, stamp %.3f) passed through "
                 "without excitation", msg->lat, msg->lon, msg->col, msg->ped, t);
  if (out.saturated && warn_.allow("saturated"))
    NODELET_WARN("identify: stick + excitation saturated at +-1 on %s (stamp %.3f): lower the amplitude",
                 toString(session_->channel()), t);

  auto toMsg = [&](const Sticks& s) {  // same header as the stick it answers (lockstep)
    uav_indoor_nav::ControlInputPtr m = boost::make_shared<uav_indoor_nav::ControlInput>();
    m->header = msg->header;
    m->lat = s[0];
    m->lon = s[1];
    m->col = s[2];
    m->ped = s[3];
    return m;
  };
  const uav_indoor_nav::ControlInputPtr input = toMsg(out.sticks), excitation = toMsg(out.excitation);
  ZeroCopyLedger::instance().notePublished(input_pub_.getTopic(), input);
  input_pub_.publish(input);  // never touched after this
  ZeroCopyLedger::instance().notePublished(excitation_pub_.getTopic(), excitation);
  excitation_pub_.publish(excitation);
}

}  // namespace ident
}  // namespace uav_indoor_nav
