#include "uav_indoor_nav/flight/flight_state_machine.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace uav_indoor_nav {
namespace flight {

const char* toString(FlightMode m) {
  switch (m) {
    case FlightMode::kDisarmed: return "disarmed";
    case FlightMode::kArmed: return "armed";
    case FlightMode::kTakingOff: return "taking_off";
    case FlightMode::kHovering: return "hovering";
    case FlightMode::kMission: return "mission";
    case FlightMode::kLanding: return "landing";
    case FlightMode::kLanded: return "landed";
  }
  return "?";
}

const char* toString(Command c) {
  switch (c) {
    case Command::kArm: return "arm";
    case Command::kTakeoff: return "takeoff";
    case Command::kMissionStart: return "mission_start";
    case Command::kMissionStop: return "mission_stop";
    case Command::kLand: return "land";
    case Command::kDisarm: return "disarm";
  }
  return "?";
}

bool parseCommand(const std::string& s, Command* c) {
  for (Command k : {Command::kArm, Command::kTakeoff, Command::kMissionStart, Command::kMissionStop, Command::kLand,
                    Command::kDisarm})
    if (s == toString(k)) {
      *c = k;
      return true;
    }
  return false;
}

const char* toString(FailsafeAction a) {
  switch (a) {
    case FailsafeAction::kNone: return "none";
    case FailsafeAction::kHover: return "hover";
    case FailsafeAction::kLand: return "land";
    case FailsafeAction::kLandLevel: return "land_level";
    case FailsafeAction::kLandNoHeight: return "land_no_height";
    case FailsafeAction::kLandOpenLoop: return "land_open_loop";
  }
  return "?";
}

std::string FlightConfig::validate() const {
  auto bad = [](const char* name, double v, const char* range) {
    std::ostringstream s;
    s << "flight: parameter " << name << " = " << v << " is out of range (" << range << ")";
    return s.str();
  };
  auto pos = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (!(std::isfinite(min_flight_height_m) && min_flight_height_m > 0.0)) return bad("min_flight_height_m", min_flight_height_m, "> 0");
  if (!(std::isfinite(max_flight_height_m) && max_flight_height_m > min_flight_height_m && max_flight_height_m <= 20.0))
    return bad("max_flight_height_m", max_flight_height_m, "> min_flight_height_m, <= 20");
  if (!(flight_height_m >= min_flight_height_m && flight_height_m <= max_flight_height_m))
    return bad("flight_height_m", flight_height_m, "[min_flight_height_m, max_flight_height_m]");
  if (!(pos(climb_speed_mps) && climb_speed_mps <= 3.0)) return bad("climb_speed_mps", climb_speed_mps, "(0, 3]");
  if (!(pos(climb_accel_time_s) && climb_accel_time_s <= 10.0)) return bad("climb_accel_time_s", climb_accel_time_s, "(0, 10]");
  if (!(pos(climb_approach_time_s) && climb_approach_time_s <= 10.0))
    return bad("climb_approach_time_s", climb_approach_time_s, "(0, 10]");
  if (!(spoolup_min_s >= 0.0 && spoolup_min_s <= 10.0)) return bad("spoolup_min_s", spoolup_min_s, "[0, 10]");
  if (!(spoolup_max_s >= spoolup_min_s && spoolup_max_s <= 20.0)) return bad("spoolup_max_s", spoolup_max_s, "[spoolup_min_s, 20]");
  if (!(pos(spoolup_still_mps) && spoolup_still_mps <= 1.0)) return bad("spoolup_still_mps", spoolup_still_mps, "(0, 1]");
  if (!(spoolup_col > -1.0 && spoolup_col < 0.0)) return bad("spoolup_col", spoolup_col, "(-1, 0)");
  if (!(pos(preflight_max_speed_mps) && preflight_max_speed_mps <= 5.0))
    return bad("preflight_max_speed_mps", preflight_max_speed_mps, "(0, 5]");
  if (!(pos(takeoff_tolerance_m) && takeoff_tolerance_m <= 1.0)) return bad("takeoff_tolerance_m", takeoff_tolerance_m, "(0, 1]");
  if (!(takeoff_settle_s >= 0.0 && takeoff_settle_s <= 60.0)) return bad("takeoff_settle_s", takeoff_settle_s, "[0, 60]");
  if (!(pos(land_speed_mps) && land_speed_mps <= 2.0)) return bad("land_speed_mps", land_speed_mps, "(0, 2]");
  if (!(pos(land_slow_speed_mps) && land_slow_speed_mps <= land_speed_mps))
    return bad("land_slow_speed_mps", land_slow_speed_mps, "(0, land_speed_mps]");
  if (!(land_slow_height_m >= 0.0 && land_slow_height_m <= 5.0)) return bad("land_slow_height_m", land_slow_height_m, "[0, 5]");
  if (!(std::isfinite(ground_height_m) && std::fabs(ground_height_m) <= 1.0)) return bad("ground_height_m", ground_height_m, "[-1, 1]");
  if (!(pos(touchdown_height_m) && touchdown_height_m <= 2.0)) return bad("touchdown_height_m", touchdown_height_m, "(0, 2]");
  if (!(pos(touchdown_speed_mps) && touchdown_speed_mps < land_slow_speed_mps))
    return bad("touchdown_speed_mps", touchdown_speed_mps, "(0, land_slow_speed_mps)");
  if (!(pos(touchdown_time_s) && touchdown_time_s <= 10.0)) return bad("touchdown_time_s", touchdown_time_s, "(0, 10]");
  if (!(disarm_after_landed_s >= 0.0 && disarm_after_landed_s <= 60.0)) return bad("disarm_after_landed_s", disarm_after_landed_s, "[0, 60]");
  if (!(pos(request_max_age_s) && request_max_age_s <= 60.0)) return bad("request_max_age_s", request_max_age_s, "(0, 60]");
  if (!(open_loop_descent_col < 0.0 && open_loop_descent_col >= -0.5)) return bad("open_loop_descent_col", open_loop_descent_col, "[-0.5, 0)");
  if (!(pos(open_loop_descent_speed_mps) && open_loop_descent_speed_mps <= 2.0))
    return bad("open_loop_descent_speed_mps", open_loop_descent_speed_mps, "(0, 2]");
  if (!(open_loop_margin_s >= 0.0 && open_loop_margin_s <= 60.0)) return bad("open_loop_margin_s", open_loop_margin_s, "[0, 60]");
  if (!(pos(open_loop_brake_s) && open_loop_brake_s <= 10.0)) return bad("open_loop_brake_s", open_loop_brake_s, "(0, 10]");
  if (!(pos(open_loop_accel_per_stick_mps2) && open_loop_accel_per_stick_mps2 <= 100.0))
    return bad("open_loop_accel_per_stick_mps2", open_loop_accel_per_stick_mps2, "(0, 100]");
  if (!(open_loop_brake_max_stick >= 0.0 && open_loop_brake_max_stick <= 1.0))
    return bad("open_loop_brake_max_stick", open_loop_brake_max_stick, "[0, 1]");
  return "";
}

FlightStateMachine::FlightStateMachine(const FlightConfig& cfg) : cfg_(cfg) {
  const std::string err = cfg_.validate();
  if (!err.empty()) throw std::invalid_argument(err);
}

bool FlightStateMachine::airborne() const {
  return mode_ == FlightMode::kTakingOff || mode_ == FlightMode::kHovering || mode_ == FlightMode::kMission ||
         mode_ == FlightMode::kLanding;
}

void FlightStateMachine::enter(FlightMode m, const std::string& reason, double now) {
  mode_ = m;
  reason_ = reason;
  since_ = now;
}

Decision FlightStateMachine::refuse(const std::string& why) const {
  return Decision{false, why + " (state " + toString(mode_) + ")"};
}

void FlightStateMachine::setPreflight(bool ok, const std::string& reason) {
  preflight_ok_ = ok;
  preflight_reason_ = reason;
}

std::string FlightStateMachine::notAtRest() const {
  // On the floor the vehicle stands still: an estimate that moves has not settled (or drifts).
  const double v = last_.velocity.head<2>().norm();  // horizontal: the height settles on the baro
  if (v <= cfg_.preflight_max_speed_mps) return "";
  std::ostringstream s;
  s.precision(2);
  s << std::fixed << "the estimate moves on the ground (horizontally " << v << " m/s, limit " << cfg_.preflight_max_speed_mps
    << " m/s): the estimator has not settled";
  return s.str();
}

Decision FlightStateMachine::request(Command c, double now, double stamp, double height_m) {
  const std::string name = toString(c);
  if (!std::isfinite(now)) return refuse(name + " refused: the manager's clock is not finite");
  if (!std::isfinite(stamp) || stamp > now + 0.05 || now - stamp > cfg_.request_max_age_s) {
    std::ostringstream s;
    s << name << " refused: stale request (stamp " << stamp << " s, now " << now << " s, max age "
      << cfg_.request_max_age_s << " s)";
    return refuse(s.str());
  }
  switch (c) {
    case Command::kArm:
      if (mode_ != FlightMode::kDisarmed) return refuse("arm refused: already armed");
      if (!preflight_ok_) return refuse("arm refused: pre-flight check failed: " + preflight_reason_);
      if (!have_estimate_) return refuse("arm refused: no finite estimate yet");
      if (!notAtRest().empty()) return refuse("arm refused: " + notAtRest());
      failsafe_ = FailsafeAction::kNone;
      open_loop_ = vertical_open_loop_ = horizontal_open_loop_ = false;
      enter(FlightMode::kArmed, "armed on request", now);
      return Decision{true, reason_};
    case Command::kTakeoff: {
      if (mode_ == FlightMode::kDisarmed) return refuse("takeoff refused: disarmed (arm first)");
      if (mode_ != FlightMode::kArmed) return refuse("takeoff refused: not on the ground and armed");
      if (!preflight_ok_) return refuse("takeoff refused: pre-flight check failed: " + preflight_reason_);
      const double target = std::isnan(height_m) ? cfg_.flight_height_m : height_m;
      if (!(std::isfinite(target) && target >= cfg_.min_flight_height_m && target <= cfg_.max_flight_height_m)) {
        std::ostringstream s;
        s << "takeoff refused: height " << height_m << " m is not in [" << cfg_.min_flight_height_m << ", "
          << cfg_.max_flight_height_m << "] m";
        return refuse(s.str());
      }
      if (!have_estimate_) return refuse("takeoff refused: no finite estimate");
      if (!notAtRest().empty()) return refuse("takeoff refused: " + notAtRest());
      // Spool-up first: the rotors turn with the vehicle held on the floor, so that the height
      // estimate takes the barometer's ground effect in before the climb starts from it.
      spooling_ = true;
      spool_t0_ = takeoff_t0_ = now;
      takeoff_z0_ = last_.position.z();
      takeoff_target_ = target;
      takeoff_duration_ = 1.0;
      hold_ = controller::ReferenceState::holdAt(last_);
      hold_.position.z() = target;
      std::ostringstream s;
      s << "take-off to " << target << " m on request";
      enter(FlightMode::kTakingOff, s.str(), now);
      return Decision{true, reason_};
    }
    case Command::kMissionStart:
      if (mode_ == FlightMode::kMission) return refuse("mission_start refused: mission already running");
      if (mode_ != FlightMode::kHovering) return refuse("mission_start refused: not hovering (take off first)");
      if (failsafe_ != FailsafeAction::kNone) return refuse(std::string("mission_start refused: failsafe ") + toString(failsafe_) + " in force");
      enter(FlightMode::kMission, "mission started on request", now);
      return Decision{true, reason_};
    case Command::kMissionStop:
      if (mode_ != FlightMode::kMission) return refuse("mission_stop refused: no mission running");
      holdHere(now);
      enter(FlightMode::kHovering, "mission stopped on request", now);
      return Decision{true, reason_};
    case Command::kLand:
      if (mode_ == FlightMode::kLanding) return refuse("land refused: already landing");
      if (!airborne()) return refuse("land refused: not flying");
      startLanding("landing on request", now, false);
      return Decision{true, reason_};
    case Command::kDisarm:
      if (airborne()) return refuse("disarm refused: flying (land first)");
      if (mode_ == FlightMode::kDisarmed) return refuse("disarm refused: already disarmed");
      enter(FlightMode::kDisarmed, "disarmed on request", now);
      return Decision{true, reason_};
  }
  return refuse("unknown command");
}

Decision FlightStateMachine::startAirborne(double now, const controller::VehicleState& s) {
  if (mode_ != FlightMode::kDisarmed) return refuse("airborne start refused: not disarmed");
  if (!(s.position.allFinite() && s.velocity.allFinite() && std::isfinite(s.yaw)))
    return refuse("airborne start refused: estimate not finite");
  last_ = s;
  have_estimate_ = true;
  hold_ = controller::ReferenceState::holdAt(s);
  enter(FlightMode::kHovering, "airborne start", now);
  return Decision{true, reason_};
}

void FlightStateMachine::holdHere(double now) {
  (void)now;
  if (have_estimate_) {
    const double z = hold_.position.z();
    hold_ = controller::ReferenceState::holdAt(last_);
    // Hold the flight height that was commanded, not a momentary dip.
    if (mode_ == FlightMode::kMission || mode_ == FlightMode::kHovering) hold_.position.z() = z;
  }
}

void FlightStateMachine::startClimb(double now) {
  spooling_ = false;
  takeoff_t0_ = now;
  takeoff_z0_ = last_.position.z();
  // Smooth start (smoothstep speed over climb_accel_time_s), cruise, then an exponential approach
  // with time constant climb_approach_time_s that joins the cruise speed: the approach is slow
  // next to the heave loop, so a vehicle off its design model does not overshoot the target
  // (a rest-to-rest polynomial does: 0.25 m on airframe_a at 0.4 m/s). Short climbs are slower.
  const double dz = std::fabs(takeoff_target_ - takeoff_z0_), ta = cfg_.climb_accel_time_s, tau = cfg_.climb_approach_time_s;
  climb_v_ = std::min(cfg_.climb_speed_mps, dz / (0.5 * ta + tau));
  climb_d_ = climb_v_ * tau;
  climb_cruise_s_ = climb_v_ > 0.0 ? std::max(0.0, (dz - 0.5 * climb_v_ * ta - climb_d_) / climb_v_) : 0.0;
  // Over when the reference is within the take-off tolerance of the target (the hover's step to
  // the target is then small: 0.007 m overshoot on a linear airframe_a model, as without it).
  const double near = cfg_.takeoff_tolerance_m;
  takeoff_duration_ = ta + climb_cruise_s_ + (climb_d_ > near ? tau * std::log(climb_d_ / near) : 0.0);
}

void FlightStateMachine::climbProfile(double t, double* z, double* v, double* a) const {
  const double sg = takeoff_target_ >= takeoff_z0_ ? 1.0 : -1.0, ta = cfg_.climb_accel_time_s,
               tau = cfg_.climb_approach_time_s;
  double s = 0.0, ds = 0.0, dds = 0.0;  // distance climbed, its rates
  t = std::max(0.0, t);
  if (t < ta) {
    const double x = t / ta;
    s = climb_v_ * ta * (x * x * x - 0.5 * x * x * x * x);
    ds = climb_v_ * (3.0 * x * x - 2.0 * x * x * x);
    dds = climb_v_ * (6.0 * x - 6.0 * x * x) / ta;
  } else if (t < ta + climb_cruise_s_) {
    s = 0.5 * climb_v_ * ta + climb_v_ * (t - ta);
    ds = climb_v_;
  } else {
    const double dz = std::fabs(takeoff_target_ - takeoff_z0_);
    const double e = std::exp(-(t - ta - climb_cruise_s_) / tau);
    s = dz - climb_d_ * e;
    ds = climb_d_ / tau * e;
    dds = -climb_d_ / (tau * tau) * e;
  }
  *z = takeoff_z0_ + sg * s;
  *v = sg * ds;
  *a = sg * dds;
}

void FlightStateMachine::startLanding(const std::string& reason, double now, bool open_loop, bool vertical_open_loop,
                                      bool horizontal_open_loop, const controller::VehicleState* trusted) {
  holdHere(now);
  land_t0_ = now;
  land_z0_ = have_estimate_ ? last_.position.z() : hold_.position.z();
  if (mode_ == FlightMode::kTakingOff) land_z0_ = std::min(land_z0_, reference(now, nullptr).position.z());
  open_loop_ = open_loop;
  vertical_open_loop_ = vertical_open_loop || open_loop;
  horizontal_open_loop_ = horizontal_open_loop || open_loop;
  brake_lat_ = brake_lon_ = 0.0;
  const bool trusted_ok = trusted && trusted->velocity.allFinite() && std::isfinite(trusted->yaw);
  if (horizontal_open_loop_ && (have_estimate_ || trusted_ok)) {
    // Brake the last known velocity: body FLU (forward, left) -> sticks (lon > 0 flies forward,
    // lat > 0 flies right), constant over open_loop_brake_s on the design model.
    const controller::VehicleState& k0 = trusted_ok ? *trusted : last_;
    const double c = std::cos(k0.yaw), s = std::sin(k0.yaw);
    const double v_fwd = c * k0.velocity.x() + s * k0.velocity.y();
    const double v_left = -s * k0.velocity.x() + c * k0.velocity.y();
    const double k = 1.0 / (cfg_.open_loop_accel_per_stick_mps2 * cfg_.open_loop_brake_s), m = cfg_.open_loop_brake_max_stick;
    brake_lon_ = std::max(-m, std::min(m, -k * v_fwd));
    brake_lat_ = std::max(-m, std::min(m, k * v_left));
  }
  const double h = std::max(0.0, land_z0_ - cfg_.ground_height_m);
  open_loop_end_ = now + h / cfg_.open_loop_descent_speed_mps + cfg_.open_loop_margin_s;
  touchdown_since_ = -1.0;
  mission_paused_ = false;
  spooling_ = false;
  enter(FlightMode::kLanding, reason, now);
}

bool FlightStateMachine::failsafe(FailsafeAction a, const std::string& reason, double now,
                                  const controller::VehicleState* trusted) {
  // Velocity untrusted and no height source: nothing left to close a loop on.
  if ((a == FailsafeAction::kLandLevel && failsafe_ == FailsafeAction::kLandNoHeight) ||
      (a == FailsafeAction::kLandNoHeight && failsafe_ == FailsafeAction::kLandLevel))
    a = FailsafeAction::kLandOpenLoop;
  if (a <= failsafe_) return false;
  if (a == FailsafeAction::kNone) return false;
  const FailsafeAction before = failsafe_;
  failsafe_ = a;
  const std::string why = "failsafe: " + reason;
  switch (mode_) {
    case FlightMode::kDisarmed:
    case FlightMode::kLanded:
      return false;  // on the ground: nothing to do (arming is refused by the pre-flight check)
    case FlightMode::kArmed:
      enter(FlightMode::kDisarmed, why, now);
      return true;
    case FlightMode::kTakingOff:
    case FlightMode::kHovering:
    case FlightMode::kMission:
      if (a == FailsafeAction::kHover) {
        if (mode_ == FlightMode::kMission) {
          mission_paused_ = true;
          holdHere(now);
          enter(FlightMode::kHovering, why, now);
          return true;
        }
        if (mode_ == FlightMode::kHovering) {
          reason_ = why;  // already holding
          return before != a;
        }
        return false;  // take-off continues to its hover
      }
      startLanding(why, now, a == FailsafeAction::kLandOpenLoop, a == FailsafeAction::kLandNoHeight,
                   a == FailsafeAction::kLandLevel, trusted);
      return true;
    case FlightMode::kLanding:
      if (a == FailsafeAction::kLandOpenLoop && !open_loop_) {
        startLanding(why, now, true, true, true, trusted);
        return true;
      }
      if (a == FailsafeAction::kLandLevel && !horizontal_open_loop_) {
        startLanding(why, now, false, vertical_open_loop_, true, trusted);
        return true;
      }
      if (a == FailsafeAction::kLandNoHeight && !vertical_open_loop_) {
        startLanding(why, now, false, true);
        return true;
      }
      return false;
  }
  return false;
}

bool FlightStateMachine::closeLoopAgain(const std::string& reason, double now) {
  if (mode_ != FlightMode::kLanding || failsafe_ != FailsafeAction::kLandOpenLoop || !open_loop_ || !have_estimate_)
    return false;
  failsafe_ = FailsafeAction::kLand;
  startLanding("failsafe: land: " + reason, now, false, false);
  return true;
}

bool FlightStateMachine::clearHover(const std::string& reason, double now) {
  if (failsafe_ != FailsafeAction::kHover) return false;
  failsafe_ = FailsafeAction::kNone;
  if (mode_ == FlightMode::kHovering && mission_paused_) {
    mission_paused_ = false;
    enter(FlightMode::kMission, "mission resumed: " + reason, now);
    return true;
  }
  return false;
}

double FlightStateMachine::landingHeightAt(double now) const {
  // Piecewise constant descent rate: fast down to the slow height, then slow, below the floor
  // (the controller keeps pressing down until touchdown is detected).
  const double slow_z = cfg_.ground_height_m + cfg_.land_slow_height_m;
  const double t = std::max(0.0, now - land_t0_);
  if (land_z0_ > slow_z) {
    const double t_fast = (land_z0_ - slow_z) / cfg_.land_speed_mps;
    if (t < t_fast) return land_z0_ - cfg_.land_speed_mps * t;
    return std::max(slow_z - cfg_.land_slow_speed_mps * (t - t_fast), landingFloor());
  }
  return std::max(land_z0_ - cfg_.land_slow_speed_mps * t, landingFloor());
}

double FlightStateMachine::landingFloor() const {
  // 0.3 m below the floor, or below the estimate if that reads lower (a height source that
  // jumped): the reference keeps pressing down until touchdown is detected.
  const double floor = cfg_.ground_height_m - 0.3;
  return have_estimate_ ? std::min(floor, last_.position.z() - 0.3) : floor;
}

void FlightStateMachine::update(double now, const controller::VehicleState& s, bool estimate_ok) {
  const bool finite = s.position.allFinite() && s.velocity.allFinite() && std::isfinite(s.yaw);
  if (finite && estimate_ok) {
    last_ = s;
    have_estimate_ = true;
  }
  switch (mode_) {
    case FlightMode::kTakingOff:
      if (spooling_) {
        const double t = now - spool_t0_;
        if ((t >= cfg_.spoolup_min_s && std::fabs(last_.velocity.z()) < cfg_.spoolup_still_mps) || t >= cfg_.spoolup_max_s)
          startClimb(now);
        break;
      }
      if (now - takeoff_t0_ >= takeoff_duration_) {
        const double off = last_.position.z() - takeoff_target_;
        if (std::fabs(off) < cfg_.takeoff_tolerance_m) {
          enter(FlightMode::kHovering, "take-off complete", now);
        } else if (now - takeoff_t0_ >= takeoff_duration_ + cfg_.takeoff_settle_s) {
          // The height loop has not settled (a steady offset, a slow return): hover at the target
          // anyway rather than stay in take-off; the reason says how far off it was.
          std::ostringstream r;
          r.precision(2);
          r << std::fixed << "take-off complete (estimate " << off << " m from the target after "
            << std::defaultfloat << cfg_.takeoff_settle_s << " s)";
          enter(FlightMode::kHovering, r.str(), now);
        }
      }
      break;
    case FlightMode::kLanding: {
      if (vertical_open_loop_) {
        tick(now);
        break;
      }
      const bool low = last_.position.z() < cfg_.ground_height_m + cfg_.touchdown_height_m;
      const bool still = std::fabs(last_.velocity.z()) < cfg_.touchdown_speed_mps;
      const bool pressing = landingHeightAt(now) < last_.position.z();
      if (finite && estimate_ok && low && still && pressing) {
        if (touchdown_since_ < 0.0) touchdown_since_ = now;
        if (now - touchdown_since_ >= cfg_.touchdown_time_s) {
          enter(FlightMode::kLanded, "touchdown (" + reason_ + ")", now);
        }
      } else {
        touchdown_since_ = -1.0;
      }
      break;
    }
    default:
      tick(now);
  }
}

void FlightStateMachine::tick(double now) {
  if (mode_ == FlightMode::kLanding && vertical_open_loop_ && now >= open_loop_end_)
    enter(FlightMode::kLanded, "open-loop descent complete (" + reason_ + ")", now);
  if (mode_ == FlightMode::kLanded && now - since_ >= cfg_.disarm_after_landed_s)
    enter(FlightMode::kDisarmed, "disarmed after landing", now);
}

controller::ReferenceState FlightStateMachine::reference(double now, const controller::ReferenceState* planner) const {
  controller::ReferenceState r = hold_;
  switch (mode_) {
    case FlightMode::kTakingOff:
      if (spooling_) {
        // Held on the floor (open-loop sticks): the reference holds the estimate.
        if (have_estimate_) r.position.z() = last_.position.z();
        break;
      }
      climbProfile(now - takeoff_t0_, &r.position.z(), &r.velocity.z(), &r.acceleration.z());
      break;
    case FlightMode::kMission:
      if (planner) r = *planner;
      break;
    case FlightMode::kLanding: {
      r.position.z() = landingHeightAt(now);
      const double slow_z = cfg_.ground_height_m + cfg_.land_slow_height_m;
      const bool floor_reached = r.position.z() <= landingFloor() + 1e-9;
      r.velocity.z() = floor_reached ? 0.0 : (r.position.z() > slow_z ? -cfg_.land_speed_mps : -cfg_.land_slow_speed_mps);
      break;
    }
    case FlightMode::kHovering:
      break;
    default:
      // On the ground: hold where the vehicle is (the sticks are idle anyway).
      if (have_estimate_) r = controller::ReferenceState::holdAt(last_);
  }
  return r;
}

StickSource FlightStateMachine::stickSource(bool manual_active) const {
  if (mode_ == FlightMode::kDisarmed) return StickSource::kIdle;
  if (manual_active) return StickSource::kManual;
  if (mode_ == FlightMode::kArmed || mode_ == FlightMode::kLanded) return StickSource::kIdle;
  if (mode_ == FlightMode::kLanding && open_loop_) return StickSource::kOpenLoop;
  if (mode_ == FlightMode::kTakingOff && spooling_) return StickSource::kOpenLoop;
  return StickSource::kController;
}

model::StickInput FlightStateMachine::sticks(const model::StickInput& controller, const model::StickInput* manual,
                                            double now) const {
  switch (stickSource(manual != nullptr && manual->valid())) {
    case StickSource::kIdle: return idleSticks();
    case StickSource::kManual: return *manual;
    case StickSource::kOpenLoop: {
      if (mode_ == FlightMode::kTakingOff) return model::StickInput{0.0, 0.0, cfg_.spoolup_col, 0.0};  // spool-up
      const bool braking = std::isfinite(now) && now - land_t0_ < cfg_.open_loop_brake_s;
      return model::StickInput{braking ? brake_lat_ : 0.0, braking ? brake_lon_ : 0.0, cfg_.open_loop_descent_col, 0.0};
    }
    case StickSource::kController:
      // A non-finite or out-of-range controller output never reaches the vehicle.
      if (!controller.valid()) return model::StickInput{0.0, 0.0, vertical_open_loop_ ? cfg_.open_loop_descent_col : 0.0, 0.0};
      if (mode_ == FlightMode::kLanding && (vertical_open_loop_ || horizontal_open_loop_)) {
        const bool braking = std::isfinite(now) && now - land_t0_ < cfg_.open_loop_brake_s;
        model::StickInput u = controller;
        if (vertical_open_loop_) u.col = cfg_.open_loop_descent_col;
        if (horizontal_open_loop_) {
          u.lat = braking ? brake_lat_ : 0.0;
          u.lon = braking ? brake_lon_ : 0.0;
        }
        return u;
      }
      return controller;
  }
  return idleSticks();
}

}  // namespace flight
}  // namespace uav_indoor_nav
