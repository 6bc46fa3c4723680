// The flight manager's state machine, ROS-free: who may move the vehicle and how.
//   disarmed -> armed -> taking_off -> hovering <-> mission -> landing -> landed -> disarmed
// Every request is checked against the current state, its stamp and its values; a refused
// request changes nothing and says why. Failsafes escalate (hover < land < open-loop land).
// Heights are up [m] in the estimate's world frame (ENU odom); times are seconds on one clock.
#pragma once

#include <string>

#include "uav_indoor_nav/controller/outer_loop_controller.h"
#include "uav_indoor_nav/model/quadrotor_model.h"

namespace uav_indoor_nav {
namespace flight {

enum class FlightMode { kDisarmed = 0, kArmed = 1, kTakingOff = 2, kHovering = 3, kMission = 4, kLanding = 5, kLanded = 6 };
const char* toString(FlightMode m);

enum class Command { kArm, kTakeoff, kMissionStart, kMissionStop, kLand, kDisarm };
const char* toString(Command c);
/// "arm", "takeoff", "mission_start", "mission_stop", "land", "disarm"; false if unknown.
bool parseCommand(const std::string& s, Command* c);

/// Ordered by severity: a failsafe only ever raises the action in force.
///   kHover: hold position (mission paused); kLand: closed-loop landing; kLandLevel: the horizontal
///   velocity is not trusted: brake the last trusted velocity, then level, height closed loop;
///   kLandNoHeight: no height source: horizontal control kept, open-loop descent on a timer;
///   kLandOpenLoop: no estimate: brake, level, open-loop descent on a timer. kLandLevel and
///   kLandNoHeight together are kLandOpenLoop.
enum class FailsafeAction { kNone = 0, kHover = 1, kLand = 2, kLandLevel = 3, kLandNoHeight = 4, kLandOpenLoop = 5 };
const char* toString(FailsafeAction a);

struct FlightConfig {
  double flight_height_m = 1.5;                      // take-off target (default)
  double min_flight_height_m = 0.5, max_flight_height_m = 4.0;  // accepted take-off targets
  double climb_speed_mps = 0.4;                      // cruise speed of the climb
  double climb_accel_time_s = 1.0;                   // smooth start: rest to climb speed over this
  double climb_approach_time_s = 2.0;                // final approach: exponential with this time constant
  double spoolup_min_s = 1.0;                        // rotors turning on the floor at least this long ...
  double spoolup_max_s = 3.0;                        // ... and at most this long before the climb
  double spoolup_still_mps = 0.05;                   // the climb starts once |estimated climb rate| < this
  double spoolup_col = -0.3;                         // collective while spooling up (held on the floor)
  double preflight_max_speed_mps = 0.2;              // arm / take off only while the estimate is this still
  double takeoff_tolerance_m = 0.15;                 // hovering once within this of the target ...
  double takeoff_settle_s = 3.0;                     // ... or this long after the climb reference ended
  double land_speed_mps = 0.4;                       // descent rate above land_slow_height_m
  double land_slow_speed_mps = 0.2;                  // descent rate below it (touchdown)
  double land_slow_height_m = 1.0;                   // [m above ground_height_m]
  double ground_height_m = 0.0;                      // estimated height when standing on the floor
  double touchdown_height_m = 0.4;                   // [m above ground_height_m] touchdown only below
  double touchdown_speed_mps = 0.08;                 // |climb rate| below this ...
  double touchdown_time_s = 0.6;                     // ... for this long while descending = landed
  double disarm_after_landed_s = 1.0;                // landed -> disarmed
  double request_max_age_s = 1.0;                    // older requests are stale
  double open_loop_descent_col = -0.035;             // collective of the open-loop descent
  double open_loop_descent_speed_mps = 0.2;          // what that collective gives (for the timer)
  double open_loop_margin_s = 3.0;                   // extra time before an open-loop descent ends
  double open_loop_brake_s = 1.0;                    // open loop: brake the last known velocity over this
  double open_loop_accel_per_stick_mps2 = 5.33;      // horizontal acceleration per stick (design model H3)
  double open_loop_brake_max_stick = 0.2;            // largest braking stick
  /// Empty if every value is in range, else one line naming the bad parameter.
  std::string validate() const;
};

/// Answer to a request: accepted or refused, with the reason either way.
struct Decision {
  bool accepted = false;
  std::string reason;
};

/// Where the sticks come from in the current state.
enum class StickSource { kIdle, kController, kManual, kOpenLoop };

class FlightStateMachine {
 public:
  explicit FlightStateMachine(const FlightConfig& cfg = {});

  /// A client's request at `now`, sent at `stamp` (its own clock reading, same clock).
  /// height_m: take-off target (NaN = the configured flight height); ignored by other commands.
  Decision request(Command c, double now, double stamp, double height_m = std::nan(""));
  /// Start in the air (a flight that begins airborne, e.g. the simulator's air start): armed and
  /// hovering at the current estimate. Refused unless disarmed and the estimate is finite.
  Decision startAirborne(double now, const controller::VehicleState& s);

  /// Pre-flight health: arming and take-off are refused while not ok (reason kept).
  void setPreflight(bool ok, const std::string& reason);
  /// A health verdict. Raises the action in force (never lowers it); kHover pauses the mission
  /// (resumed by clearHover()). Returns true if the state changed.
  /// trusted: the last estimate before the fault (kLandLevel brakes its velocity; else the latest).
  bool failsafe(FailsafeAction a, const std::string& reason, double now,
                const controller::VehicleState* trusted = nullptr);
  /// The hover failsafe's cause went away: resume the mission if it had paused one.
  bool clearHover(const std::string& reason, double now);
  /// An open-loop landing (IMU or estimate lost) whose cause is gone: land closed loop from where
  /// the estimate is now (the one exception to "failsafes only escalate": it still lands).
  bool closeLoopAgain(const std::string& reason, double now);

  /// Latest estimate (finite or not) at `now`: advances take-off, landing and touchdown.
  void update(double now, const controller::VehicleState& s, bool estimate_ok);
  /// Time only (no estimate, e.g. the IMU is gone): advances an open-loop descent.
  void tick(double now);

  /// The reference for the controller at `now`; `planner` is the planner's latest (used in
  /// mission only; nullptr if none or not finite).
  controller::ReferenceState reference(double now, const controller::ReferenceState* planner) const;
  /// The sticks to send: controller's, manual (always wins while armed), idle or open loop.
  model::StickInput sticks(const model::StickInput& controller, const model::StickInput* manual,
                           double now = std::nan("")) const;
  StickSource stickSource(bool manual_active) const;

  FlightMode mode() const { return mode_; }
  const std::string& reason() const { return reason_; }
  double timeInMode(double now) const { return now - since_; }
  FailsafeAction failsafeInForce() const { return failsafe_; }
  bool openLoop() const { return open_loop_; }
  /// Taking off, rotors spinning up on the floor (the climb has not started).
  bool spoolingUp() const { return mode_ == FlightMode::kTakingOff && spooling_; }
  bool airborne() const;  // taking off, hovering, mission or landing
  const FlightConfig& config() const { return cfg_; }
  /// Idle sticks (motors at idle: collective fully down, nothing else).
  static model::StickInput idleSticks() { return model::StickInput{0.0, 0.0, -1.0, 0.0}; }

 private:
  void enter(FlightMode m, const std::string& reason, double now);
  void startLanding(const std::string& reason, double now, bool open_loop, bool vertical_open_loop = false,
                    bool horizontal_open_loop = false, const controller::VehicleState* trusted = nullptr);
  void holdHere(double now);
  double landingHeightAt(double now) const;
  double landingFloor() const;
  Decision refuse(const std::string& why) const;
  std::string notAtRest() const;  // "" while the estimate stands still (pre-flight)

  FlightConfig cfg_;
  FlightMode mode_ = FlightMode::kDisarmed;
  std::string reason_ = "start";
  double since_ = 0.0;
  bool preflight_ok_ = true;
  std::string preflight_reason_;
  FailsafeAction failsafe_ = FailsafeAction::kNone;
  bool mission_paused_ = false;  // a hover failsafe interrupted the mission
  bool open_loop_ = false;           // every channel open loop (no estimate)
  bool vertical_open_loop_ = false;  // collective open loop (no height source)
  bool horizontal_open_loop_ = false;  // lat/lon open loop (velocity not trusted)

  controller::VehicleState last_;  // latest finite estimate
  bool have_estimate_ = false;
  // Take-off: spool-up on the floor, then the climb from z0 to the target (smooth start, cruise,
  // exponential approach), holding xy and yaw.
  bool spooling_ = false;
  double spool_t0_ = 0.0;
  double takeoff_t0_ = 0.0, takeoff_z0_ = 0.0, takeoff_target_ = 1.5, takeoff_duration_ = 1.0;
  double climb_v_ = 0.4, climb_cruise_s_ = 0.0, climb_d_ = 0.0;  // speed, cruise time, approach distance
  void startClimb(double now);
  void climbProfile(double t, double* z, double* v, double* a) const;
  controller::ReferenceState hold_;  // hover / landing hold point
  double land_t0_ = 0.0, land_z0_ = 0.0, open_loop_end_ = 0.0;
  double brake_lat_ = 0.0, brake_lon_ = 0.0;  // open-loop braking sticks, for open_loop_brake_s
  double touchdown_since_ = -1.0;
};

}  // namespace flight
}  // namespace uav_indoor_nav
