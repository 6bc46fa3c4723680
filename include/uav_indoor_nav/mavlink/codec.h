// MAVLink 2 framing and the messages the bridge uses, in plain structs in MAVLink's own
// frames and units (NED/FRD, autopilot boot time). The only user of the generated C headers.
// Counts bad CRCs, unknown (non-common) message ids and MAVLink 1 frames. ROS-free.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

namespace uav_indoor_nav {
namespace mavlink {

struct Heartbeat {
  uint8_t sysid{0}, compid{0};
  uint8_t type{0}, autopilot{0}, base_mode{0}, system_status{0}, mavlink_version{0};
  uint32_t custom_mode{0};
  bool armed() const { return base_mode & 128; }  // MAV_MODE_FLAG_SAFETY_ARMED
};
struct AttitudeQuaternion {  // ATTITUDE_QUATERNION (or ATTITUDE): FRD body in NED world
  uint32_t time_boot_ms{0};
  std::array<double, 4> q_wxyz{1, 0, 0, 0};
  std::array<double, 3> rates_frd{0, 0, 0};  // [rad/s]
};
struct ImuReading {  // HIGHRES_IMU or SCALED_IMU, FRD, SI units
  uint64_t time_usec{0};  // since the autopilot's boot (or UNIX epoch, see timeIsEpoch)
  std::array<double, 3> accel_frd{0, 0, 0};  // [m/s^2], specific force
  std::array<double, 3> gyro_frd{0, 0, 0};   // [rad/s]
  bool has_gyro{true};
};
struct Pressure {  // SCALED_PRESSURE
  uint32_t time_boot_ms{0};
  double pressure_pa{0.0};
  double temperature_c{0.0};
};
struct Timesync {
  int64_t tc1{0}, ts1{0};
  uint8_t sysid{0};
};
struct SystemTime {
  uint64_t time_unix_usec{0};
  uint32_t time_boot_ms{0};
};

/// Receives decoded messages.
class Handler {
 public:
  virtual ~Handler() = default;
  virtual void onHeartbeat(const Heartbeat&) {}
  virtual void onAttitude(const AttitudeQuaternion&, bool from_euler) { (void)from_euler; }
  virtual void onImu(const ImuReading&) {}
  virtual void onPressure(const Pressure&) {}
  virtual void onTimesync(const Timesync&) {}
  virtual void onSystemTime(const SystemTime&) {}
};

struct CodecCounters {
  uint64_t messages{0};     // frames with a good CRC
  uint64_t bad_crc{0};      // known id, wrong checksum (corrupt frame)
  uint64_t unknown{0};      // id not in the common dialect (CRC cannot be checked)
  uint64_t parse_errors{0}; // framing errors (bad length etc.)
  uint64_t mavlink1{0};     // MAVLink 1 frames (the bridge speaks 2)
  uint64_t ignored{0};      // known but unused by the bridge
  uint32_t last_unknown_id{0};
};

/// Sticks for MANUAL_CONTROL, already in MAVLink's scale: x pitch (+forward), y roll (+right),
/// z throttle 0..1000, r yaw (+clockwise), each in [-1000, 1000].
struct ManualControl {
  int16_t x{0}, y{0}, z{0}, r{0};
};
/// ODOMETRY in MAVLink frames: position NED [m], q FRD in NED, body velocity FRD [m/s].
struct Odometry {
  uint64_t time_usec{0};
  std::array<double, 3> position_ned{0, 0, 0};
  std::array<double, 4> q_wxyz{1, 0, 0, 0};
  std::array<double, 3> velocity_frd{0, 0, 0};
  std::array<double, 3> rates_frd{0, 0, 0};
  std::array<float, 21> pose_covariance{};      // upper triangle, NaN in [0] = unknown
  std::array<float, 21> velocity_covariance{};
};

class Codec {
 public:
  Codec(uint8_t system_id, uint8_t component_id);
  ~Codec();
  Codec(const Codec&) = delete;
  Codec& operator=(const Codec&) = delete;

  /// Parses bytes; calls the handler for each good frame.
  void feed(const uint8_t* data, std::size_t n, Handler& handler);
  const CodecCounters& counters() const { return counters_; }

  // Encoders: one MAVLink 2 frame each.
  std::vector<uint8_t> heartbeat();  // MAV_TYPE_ONBOARD_CONTROLLER, MAV_AUTOPILOT_INVALID
  std::vector<uint8_t> manualControl(uint8_t target_system, const ManualControl& m);
  std::vector<uint8_t> rcOverride(uint8_t target_system, uint8_t target_component,
                                  const std::array<uint16_t, 18>& channels);
  std::vector<uint8_t> timesync(int64_t tc1, int64_t ts1);
  std::vector<uint8_t> odometry(const Odometry& o);
  /// MAV_CMD_SET_MESSAGE_INTERVAL (COMMAND_LONG): stream message_id every interval_us.
  std::vector<uint8_t> setMessageInterval(uint8_t target_system, uint8_t target_component, uint32_t message_id,
                                          int32_t interval_us);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  CodecCounters counters_;
  uint8_t system_id_, component_id_;
};

}  // namespace mavlink
}  // namespace uav_indoor_nav
