// The MAVLink bridge without ROS: decoded autopilot messages -> IMU and barometer samples in
// REP-103 frames stamped in onboard time; sticks -> MANUAL_CONTROL / RC_CHANNELS_OVERRIDE;
// the autopilot's heartbeat watched; version, dialect and system-id mismatches named.
// Not thread-safe: the caller serialises calls (the ROS wrapper holds one mutex).
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "uav_indoor_nav/mavlink/clock_offset.h"
#include "uav_indoor_nav/mavlink/codec.h"

namespace uav_indoor_nav {
namespace mavlink {

struct BridgeConfig {
  int system_id{1};               // ours [1, 255]
  int component_id{191};          // ours, MAV_COMP_ID_ONBOARD_COMPUTER [1, 255]
  int target_system_id{0};        // the autopilot's; 0 = the first autopilot heartbeat heard [0, 255]
  int target_component_id{1};     // MAV_COMP_ID_AUTOPILOT1 [0, 255]
  double heartbeat_timeout_s{2.0};  // autopilot heartbeat older than this = link lost (0, 60]
  double attitude_max_age_s{0.1};   // attitude older than this at an IMU sample = no orientation (0, 1]
  std::array<int, 4> rc_channels{{1, 2, 3, 4}};  // RC override: roll, pitch, throttle, yaw channel [1, 18]
  int rc_pwm_min_us{1000}, rc_pwm_max_us{2000};  // RC override PWM range [800, 2200]
  double imu_rate_hz{100.0};       // asked of the autopilot for attitude + IMU; 0 = leave its streams [0, 1000]
  double pressure_rate_hz{50.0};   // asked for SCALED_PRESSURE; 0 = leave [0, 1000]
  /// One line naming the first bad parameter, or "" if all are fine.
  std::string check() const;
};

/// imu/data content: orientation of FLU body in ENU world, FLU rates and specific force.
struct ImuOut {
  int64_t stamp_ns{0};
  bool synced{false};            // stamp from the clock offset (else: receive time)
  bool has_orientation{false};
  Eigen::Quaterniond orientation_enu_flu{Eigen::Quaterniond::Identity()};
  Eigen::Vector3d angular_velocity_flu{Eigen::Vector3d::Zero()};
  Eigen::Vector3d linear_acceleration_flu{Eigen::Vector3d::Zero()};
};
struct PressureOut {
  int64_t stamp_ns{0};
  bool synced{false};
  double pressure_pa{0.0};
  double temperature_c{0.0};
};

enum class LinkEvent { None, Up, Lost };

/// Sticks (ControlInput: lat, lon, col, ped in [-1, 1], RC stick sense) -> MANUAL_CONTROL:
/// x = 1000 lon (pitch, + forward), y = 1000 lat (roll, + right), z = 500 (1 + col)
/// (throttle 0..1000, 500 = centre), r = 1000 ped (yaw, + clockwise).
/// Returns false (and says why) for non-finite or out-of-range sticks.
bool sticksToManualControl(double lat, double lon, double col, double ped, ManualControl* out,
                           std::string* error);
/// Sticks -> RC channels in microseconds (ArduPilot convention: pitch forward = low PWM);
/// unused channels UINT16_MAX (ignored by the autopilot).
bool sticksToRcChannels(double lat, double lon, double col, double ped, const BridgeConfig& cfg,
                        std::array<uint16_t, 18>* out, std::string* error);

/// Names of the flight modes of PX4 (custom_mode main/sub) and ArduCopter (custom_mode number).
std::string flightModeName(const Heartbeat& hb);

class BridgeCore : private Handler {
 public:
  explicit BridgeCore(const BridgeConfig& cfg);

  /// Bytes from the link at onboard time now_ns.
  void receive(const uint8_t* data, std::size_t n, int64_t now_ns);
  std::vector<ImuOut> takeImu();
  std::vector<PressureOut> takePressure();
  /// Frames to send back at once (answers to the autopilot's TIMESYNC requests).
  std::vector<std::vector<uint8_t>> takeReplies();

  /// Heartbeat watch; call periodically. Up when the first (or a returning) heartbeat is heard,
  /// Lost once it is older than heartbeat_timeout_s.
  LinkEvent updateLink(int64_t now_ns);
  bool linkOk() const { return link_ok_; }
  double heartbeatAgeS(int64_t now_ns) const;

  std::vector<uint8_t> heartbeatFrame() { return codec_.heartbeat(); }
  std::vector<uint8_t> timesyncRequest(int64_t now_ns);
  /// SET_MESSAGE_INTERVAL requests for the streams the bridge reads (send when the link comes up).
  std::vector<std::vector<uint8_t>> streamRequests();
  bool manualControlFrame(double lat, double lon, double col, double ped, std::vector<uint8_t>* out,
                          std::string* error);
  bool rcOverrideFrame(double lat, double lon, double col, double ped, std::vector<uint8_t>* out,
                       std::string* error);
  /// The estimate (odom: ENU position, FLU-in-ENU attitude, FLU body velocity and rates,
  /// ROS 6x6 covariances row-major) as ODOMETRY, converted to NED/FRD. stamp in onboard time.
  std::vector<uint8_t> odometryFrame(int64_t stamp_ns, const Eigen::Vector3d& position_enu,
                                     const Eigen::Quaterniond& q_enu_flu, const Eigen::Vector3d& velocity_flu,
                                     const Eigen::Vector3d& rates_flu, const std::array<double, 36>& pose_cov,
                                     const std::array<double, 36>& twist_cov);

  // State for diagnostics.
  const Heartbeat& autopilotHeartbeat() const { return heartbeat_; }
  bool heardAutopilot() const { return heard_; }
  int targetSystem() const { return target_system_; }
  const ClockOffset& clock() const { return clock_; }
  const CodecCounters& counters() const { return codec_.counters(); }
  uint64_t unsyncedSamples() const { return unsynced_; }
  uint64_t staleAttitude() const { return stale_attitude_; }
  /// Version, dialect and system-id problems, each one line ("" none).
  std::vector<std::string> mismatches() const;

 private:
  void onHeartbeat(const Heartbeat& hb) override;
  void onAttitude(const AttitudeQuaternion& a, bool from_euler) override;
  void onImu(const ImuReading& r) override;
  void onPressure(const Pressure& p) override;
  void onTimesync(const Timesync& t) override;
  void onSystemTime(const SystemTime& s) override;
  /// Onboard time of an autopilot boot-time stamp [ns]; receive time until a clock offset exists.
  int64_t toLocal(int64_t remote_ns, bool* synced);

  BridgeConfig cfg_;
  Codec codec_;
  ClockOffset clock_;
  int64_t now_ns_{0};
  std::vector<ImuOut> imu_;
  std::vector<PressureOut> pressure_;
  std::vector<std::vector<uint8_t>> replies_;
  Heartbeat heartbeat_;
  bool heard_{false}, link_ok_{false}, heard_since_update_{false};
  int64_t last_heartbeat_ns_{0};
  int target_system_{0};
  int other_system_{-1};  // an autopilot heartbeat from another system id
  bool have_attitude_{false}, attitude_from_quaternion_{false};
  AttitudeQuaternion attitude_;
  int64_t unix_minus_boot_ns_{0};
  bool have_unix_{false};
  uint64_t unsynced_{0}, stale_attitude_{0};
};

}  // namespace mavlink
}  // namespace uav_indoor_nav
