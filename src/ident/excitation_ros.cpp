#include "uav_indoor_nav/ident/excitation_ros.h"

#include <nodelet/nodelet.h>  // NODELET_* logging macros (use getName())

#include <boost/make_shared.hpp>
#include <sstream>
#include <stdexcept>

#include "uav_indoor_nav/common/frames.h"

namespace uav_indoor_nav {
namespace ident {

ExcitationConfig readExcitationConfig(const ros::NodeHandle& pnh) {
  ExcitationConfig c;
  std::string channel = "lat";
  pnh.param("channel", channel, channel);
  if (!parseChannel(channel, c.channel))
    throw std::invalid_argument("identify: parameter channel = '" + channel + "' must be lat, lon, col or ped");
  pnh.param("kind", c.kind, c.kind);
  pnh.param("f_min_hz", c.f_min_hz, c.f_min_hz);
  pnh.param("f_max_hz", c.f_max_hz, c.f_max_hz);
  pnh.param("amplitude", c.amplitude, c.amplitude);
  pnh.param("max_amplitude", c.max_amplitude, c.max_amplitude);
  pnh.param("fit_duration_s", c.fit_duration_s, c.fit_duration_s);
  pnh.param("validation_s", c.validation_s, c.validation_s);
  pnh.param("prbs_bit_s", c.prbs_bit_s, c.prbs_bit_s);
  pnh.param("fade_s", c.fade_s, c.fade_s);
  pnh.param("settle_s", c.settle_s, c.settle_s);
  pnh.param("box_half_m", c.box_half_m, c.box_half_m);
  pnh.param("box_half_height_m", c.box_half_height_m, c.box_half_height_m);
  pnh.param("max_yaw_excursion_rad", c.max_yaw_excursion_rad, c.max_yaw_excursion_rad);
  int seed = static_cast<int>(c.seed);
  pnh.param("seed", seed, seed);
  c.seed = static_cast<std::uint32_t>(seed);
  const std::string err = c.validate();
  if (!err.empty()) throw std::invalid_argument(err);
  return c;
}

ExcitationRos::ExcitationRos(ros::NodeHandle nh, ros::NodeHandle pnh, const std::string& name)
    : nh_(nh), pnh_(pnh), name_(name) {
  ExcitationConfig c;
  try {
    c = readExcitationConfig(pnh_);
  } catch (const std::invalid_argument& e) {
    NODELET_FATAL("%s", e.what());
    throw;
  }
  excitation_.reset(new Excitation(c));
  input_pub_ = nh_.advertise<uav_indoor_nav::ControlInput>("controller/input", 100);
  excitation_pub_ = nh_.advertise<uav_indoor_nav::ControlInput>("identify/excitation", 100);
  status_pub_ = nh_.advertise<std_msgs::String>("identify/status", 10, true);
  const auto nodelay = ros::TransportHints().tcpNoDelay();
  hold_sub_ = nh_.subscribe("controller/hold_input", 10, &ExcitationRos::onHoldInput, this, nodelay);
  state_sub_ = nh_.subscribe("state", 10, &ExcitationRos::onState, this, nodelay);
  flight_sub_ = nh_.subscribe("flight/state", 10, &ExcitationRos::onFlightState, this);
  std::ostringstream o;
  o << "identify: channel " << toString(c.channel) << ", " << c.kind << " " << c.f_min_hz << "-" << c.f_max_hz
    << " Hz, amplitude " << c.amplitude << " (limit " << c.max_amplitude << "), " << c.fit_duration_s << " s + "
    << c.validation_s << " s held out, box +-" << c.box_half_m << " m / +-" << c.box_half_height_m
    << " m; starts " << c.settle_s << " s into the mission";
  status(o.str());
}

void ExcitationRos::status(const std::string& text) {
  NODELET_INFO("%s", text.c_str());
  std_msgs::StringPtr m = boost::make_shared<std_msgs::String>();
  m->data = text;
  status_pub_.publish(m);
}

void ExcitationRos::onState(const nav_msgs::Odometry::ConstPtr& m) {
  const auto& p = m->pose.pose.position;
  const auto& q = m->pose.pose.orientation;
  std::lock_guard<std::mutex> lock(mutex_);
  position_ = Eigen::Vector3d(p.x, p.y, p.z);
  yaw_ = frames::quaternionToYaw(Eigen::Quaterniond(q.w, q.x, q.y, q.z));
  have_state_ = true;
}

void ExcitationRos::onFlightState(const uav_indoor_nav::FlightState::ConstPtr& m) {
  std::lock_guard<std::mutex> lock(mutex_);
  const bool mission = m->state == uav_indoor_nav::FlightState::MISSION;
  if (in_mission_ && !mission && excitation_->started() && excitation_->phase() != Phase::kDone &&
      excitation_->phase() != Phase::kStopped) {
    excitation_.reset(new Excitation(excitation_->config()));  // never resumes: a new flight
    last_phase_ = Phase::kStopped;
    status(std::string("identify: stopped: the flight left the mission (") + m->state_name + ": " + m->reason + ")");
  }
  in_mission_ = mission;
}

void ExcitationRos::onHoldInput(const uav_indoor_nav::ControlInput::ConstPtr& m) {
  uav_indoor_nav::ControlInputPtr out = boost::make_shared<uav_indoor_nav::ControlInput>(*m);
  uav_indoor_nav::ControlInputPtr ex = boost::make_shared<uav_indoor_nav::ControlInput>();
  ex->header.stamp = m->header.stamp;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const double t = m->header.stamp.toSec();
    if (in_mission_ && have_state_ && !excitation_->started() && last_phase_ != Phase::kStopped) {
      excitation_->start(t, position_, yaw_);
      std::ostringstream o;
      o << "identify: started at " << t << " s at (" << position_.x() << ", " << position_.y() << ", " << position_.z()
        << ") m";
      status(o.str());
    }
    const double e = in_mission_ ? excitation_->update(t, position_, yaw_) : 0.0;
    const Phase ph = excitation_->started() ? excitation_->phase() : last_phase_;
    if (ph != last_phase_) {
      if (ph == Phase::kStopped) status("identify: stopped: " + excitation_->stopReason() + "; holding");
      else status(std::string("identify: ") + toString(ph));
      last_phase_ = ph;
    }
    const Channel ch = excitation_->config().channel;
    auto add = [&](double& total, double& only) {
      total = std::max(-1.0, std::min(1.0, total + e));
      only = e;
    };
    if (ch == Channel::kLat) add(out->lat, ex->lat);
    else if (ch == Channel::kLon) add(out->lon, ex->lon);
    else if (ch == Channel::kCol) add(out->col, ex->col);
    else add(out->ped, ex->ped);
    ex->header.frame_id = std::string(toString(ch)) + "/" + toString(ph);
  }
  input_pub_.publish(out);  // neither is touched after publishing
  excitation_pub_.publish(ex);
}

}  // namespace ident
}  // namespace uav_indoor_nav
