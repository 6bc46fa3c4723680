// The only translation unit that includes the generated MAVLink C headers.
#include "uav_indoor_nav/mavlink/codec.h"

#include <common/mavlink.h>

#include <cmath>

namespace uav_indoor_nav {
namespace mavlink {

namespace {
constexpr double kGravity = 9.80665;  // [m/s^2], SCALED_IMU's unit is milli-g
}

struct Codec::Impl {
  mavlink_message_t rx_msg{};
  mavlink_status_t rx_status{};
  mavlink_message_t msg{};
  mavlink_status_t tx_status{};  // our sequence numbers
};

Codec::Codec(uint8_t system_id, uint8_t component_id)
    : impl_(new Impl), system_id_(system_id), component_id_(component_id) {}
Codec::~Codec() = default;

void Codec::feed(const uint8_t* data, std::size_t n, Handler& handler) {
  for (std::size_t i = 0; i < n; ++i) {
    mavlink_message_t msg;
    mavlink_status_t status;
    const uint8_t errors_before = impl_->rx_status.parse_error;
    const uint8_t res = mavlink_frame_char_buffer(&impl_->rx_msg, &impl_->rx_status, data[i], &msg, &status);
    counters_.parse_errors += static_cast<uint8_t>(impl_->rx_status.parse_error - errors_before);
    if (res == MAVLINK_FRAMING_BAD_CRC) {
      // Unknown ids have no CRC_EXTRA, so the parser can only report them as bad CRCs.
      if (mavlink_get_msg_entry(impl_->rx_msg.msgid) == nullptr) {
        ++counters_.unknown;
        counters_.last_unknown_id = impl_->rx_msg.msgid;
      } else {
        ++counters_.bad_crc;
      }
      continue;
    }
    if (res != MAVLINK_FRAMING_OK) continue;
    ++counters_.messages;
    if (msg.magic == MAVLINK_STX_MAVLINK1) ++counters_.mavlink1;
    switch (msg.msgid) {
      case MAVLINK_MSG_ID_HEARTBEAT: {
        mavlink_heartbeat_t p;
        mavlink_msg_heartbeat_decode(&msg, &p);
        Heartbeat hb;
        hb.sysid = msg.sysid;
        hb.compid = msg.compid;
        hb.type = p.type;
        hb.autopilot = p.autopilot;
        hb.base_mode = p.base_mode;
        hb.system_status = p.system_status;
        hb.mavlink_version = p.mavlink_version;
        hb.custom_mode = p.custom_mode;
        handler.onHeartbeat(hb);
        break;
      }
      case MAVLINK_MSG_ID_ATTITUDE_QUATERNION: {
        mavlink_attitude_quaternion_t p;
        mavlink_msg_attitude_quaternion_decode(&msg, &p);
        AttitudeQuaternion a;
        a.time_boot_ms = p.time_boot_ms;
        a.q_wxyz = {p.q1, p.q2, p.q3, p.q4};
        a.rates_frd = {p.rollspeed, p.pitchspeed, p.yawspeed};
        handler.onAttitude(a, false);
        break;
      }
      case MAVLINK_MSG_ID_ATTITUDE: {
        mavlink_attitude_t p;
        mavlink_msg_attitude_decode(&msg, &p);
        float q[4];
        mavlink_euler_to_quaternion(p.roll, p.pitch, p.yaw, q);  // Z-Y-X, NED/FRD
        AttitudeQuaternion a;
        a.time_boot_ms = p.time_boot_ms;
        a.q_wxyz = {q[0], q[1], q[2], q[3]};
        a.rates_frd = {p.rollspeed, p.pitchspeed, p.yawspeed};
        handler.onAttitude(a, true);
        break;
      }
      case MAVLINK_MSG_ID_HIGHRES_IMU: {
        mavlink_highres_imu_t p;
        mavlink_msg_highres_imu_decode(&msg, &p);
        ImuReading r;
        r.time_usec = p.time_usec;
        r.accel_frd = {p.xacc, p.yacc, p.zacc};
        r.gyro_frd = {p.xgyro, p.ygyro, p.zgyro};
        handler.onImu(r);
        break;
      }
      case MAVLINK_MSG_ID_SCALED_IMU: {
        mavlink_scaled_imu_t p;
        mavlink_msg_scaled_imu_decode(&msg, &p);
        ImuReading r;
        r.time_usec = static_cast<uint64_t>(p.time_boot_ms) * 1000;
        r.accel_frd = {p.xacc * kGravity / 1000.0, p.yacc * kGravity / 1000.0, p.zacc * kGravity / 1000.0};
        r.gyro_frd = {p.xgyro / 1000.0, p.ygyro / 1000.0, p.zgyro / 1000.0};
        handler.onImu(r);
        break;
      }
      case MAVLINK_MSG_ID_SCALED_PRESSURE: {
        mavlink_scaled_pressure_t p;
        mavlink_msg_scaled_pressure_decode(&msg, &p);
        Pressure out;
        out.time_boot_ms = p.time_boot_ms;
        out.pressure_pa = p.press_abs * 100.0;  // hPa -> Pa
        out.temperature_c = p.temperature / 100.0;
        handler.onPressure(out);
        break;
      }
      case MAVLINK_MSG_ID_TIMESYNC: {
        mavlink_timesync_t p;
        mavlink_msg_timesync_decode(&msg, &p);
        handler.onTimesync({p.tc1, p.ts1, msg.sysid});
        break;
      }
      case MAVLINK_MSG_ID_SYSTEM_TIME: {
        mavlink_system_time_t p;
        mavlink_msg_system_time_decode(&msg, &p);
        handler.onSystemTime({p.time_unix_usec, p.time_boot_ms});
        break;
      }
      default:
        ++counters_.ignored;
    }
  }
}

namespace {
std::vector<uint8_t> toBytes(const mavlink_message_t& msg) {
  std::vector<uint8_t> out(MAVLINK_MAX_PACKET_LEN);
  out.resize(mavlink_msg_to_send_buffer(out.data(), &msg));
  return out;
}
}  // namespace

std::vector<uint8_t> Codec::heartbeat() {
  mavlink_heartbeat_t p{};
  p.type = MAV_TYPE_ONBOARD_CONTROLLER;
  p.autopilot = MAV_AUTOPILOT_INVALID;
  p.system_status = MAV_STATE_ACTIVE;
  p.mavlink_version = 3;
  mavlink_msg_heartbeat_encode_status(system_id_, component_id_, &impl_->tx_status, &impl_->msg, &p);
  return toBytes(impl_->msg);
}

std::vector<uint8_t> Codec::manualControl(uint8_t target_system, const ManualControl& m) {
  mavlink_manual_control_t p{};
  p.target = target_system;
  p.x = m.x;
  p.y = m.y;
  p.z = m.z;
  p.r = m.r;
  mavlink_msg_manual_control_encode_status(system_id_, component_id_, &impl_->tx_status, &impl_->msg, &p);
  return toBytes(impl_->msg);
}

std::vector<uint8_t> Codec::rcOverride(uint8_t target_system, uint8_t target_component,
                                       const std::array<uint16_t, 18>& c) {
  mavlink_rc_channels_override_t p{};
  p.target_system = target_system;
  p.target_component = target_component;
  uint16_t* fields[18] = {&p.chan1_raw,  &p.chan2_raw,  &p.chan3_raw,  &p.chan4_raw,  &p.chan5_raw,  &p.chan6_raw,
                          &p.chan7_raw,  &p.chan8_raw,  &p.chan9_raw,  &p.chan10_raw, &p.chan11_raw, &p.chan12_raw,
                          &p.chan13_raw, &p.chan14_raw, &p.chan15_raw, &p.chan16_raw, &p.chan17_raw, &p.chan18_raw};
  for (int i = 0; i < 18; ++i) *fields[i] = c[i];
  mavlink_msg_rc_channels_override_encode_status(system_id_, component_id_, &impl_->tx_status, &impl_->msg, &p);
  return toBytes(impl_->msg);
}

std::vector<uint8_t> Codec::timesync(int64_t tc1, int64_t ts1) {
  mavlink_timesync_t p{};
  p.tc1 = tc1;
  p.ts1 = ts1;
  mavlink_msg_timesync_encode_status(system_id_, component_id_, &impl_->tx_status, &impl_->msg, &p);
  return toBytes(impl_->msg);
}

std::vector<uint8_t> Codec::odometry(const Odometry& o) {
  mavlink_odometry_t p{};
  p.time_usec = o.time_usec;
  p.x = o.position_ned[0];
  p.y = o.position_ned[1];
  p.z = o.position_ned[2];
  for (int i = 0; i < 4; ++i) p.q[i] = o.q_wxyz[i];
  p.vx = o.velocity_frd[0];
  p.vy = o.velocity_frd[1];
  p.vz = o.velocity_frd[2];
  p.rollspeed = o.rates_frd[0];
  p.pitchspeed = o.rates_frd[1];
  p.yawspeed = o.rates_frd[2];
  for (int i = 0; i < 21; ++i) {
    p.pose_covariance[i] = o.pose_covariance[i];
    p.velocity_covariance[i] = o.velocity_covariance[i];
  }
  p.frame_id = MAV_FRAME_LOCAL_FRD;  // our odom frame: start-heading aligned, not north
  p.child_frame_id = MAV_FRAME_BODY_FRD;
  p.estimator_type = MAV_ESTIMATOR_TYPE_VIO;
  p.quality = 0;  // unknown
  mavlink_msg_odometry_encode_status(system_id_, component_id_, &impl_->tx_status, &impl_->msg, &p);
  return toBytes(impl_->msg);
}

std::vector<uint8_t> Codec::setMessageInterval(uint8_t target_system, uint8_t target_component, uint32_t message_id,
                                               int32_t interval_us) {
  mavlink_command_long_t p{};
  p.target_system = target_system;
  p.target_component = target_component;
  p.command = MAV_CMD_SET_MESSAGE_INTERVAL;
  p.param1 = static_cast<float>(message_id);
  p.param2 = static_cast<float>(interval_us);
  mavlink_msg_command_long_encode_status(system_id_, component_id_, &impl_->tx_status, &impl_->msg, &p);
  return toBytes(impl_->msg);
}

}  // namespace mavlink
}  // namespace uav_indoor_nav
