// ROS-free tests of the MAVLink bridge: url parsing, stick scaling, clock offset, the codec on
// good and bad frames, and the bridge core's conversions. Frames are built with the same
// generated common-dialect headers an autopilot uses.
#include <gtest/gtest.h>

#include <common/mavlink.h>

#include <cmath>
#include <random>

#include "uav_indoor_nav/common/frames.h"
#include "uav_indoor_nav/mavlink/bridge_core.h"
#include "uav_indoor_nav/mavlink/url.h"

using namespace uav_indoor_nav;
using namespace uav_indoor_nav::mavlink;

namespace {
constexpr uint8_t kApSys = 1, kApComp = 1;

std::vector<uint8_t> bytes(const mavlink_message_t& m) {
  std::vector<uint8_t> b(MAVLINK_MAX_PACKET_LEN);
  b.resize(mavlink_msg_to_send_buffer(b.data(), &m));
  return b;
}
std::vector<uint8_t> heartbeat(uint8_t sys = kApSys, uint8_t version = 3, uint8_t base_mode = 128 | 1,
                               uint32_t custom_mode = 3u << 16) {
  mavlink_message_t m;
  mavlink_msg_heartbeat_pack(sys, kApComp, &m, MAV_TYPE_QUADROTOR, MAV_AUTOPILOT_PX4, base_mode, custom_mode,
                             MAV_STATE_ACTIVE);
  if (version != 3) {  // rewrite the version byte (last payload byte) and the CRC
    _MAV_PAYLOAD_NON_CONST(&m)[8] = static_cast<char>(version);
    mavlink_finalize_message(&m, sys, kApComp, MAVLINK_MSG_ID_HEARTBEAT_MIN_LEN, MAVLINK_MSG_ID_HEARTBEAT_LEN,
                             MAVLINK_MSG_ID_HEARTBEAT_CRC);
  }
  return bytes(m);
}
std::vector<uint8_t> attitude(uint32_t t_ms, const Eigen::Quaterniond& q_ned_frd, const Eigen::Vector3d& rates_frd) {
  mavlink_message_t m;
  mavlink_attitude_quaternion_t p{};
  p.time_boot_ms = t_ms;
  p.q1 = q_ned_frd.w();
  p.q2 = q_ned_frd.x();
  p.q3 = q_ned_frd.y();
  p.q4 = q_ned_frd.z();
  p.rollspeed = rates_frd.x();
  p.pitchspeed = rates_frd.y();
  p.yawspeed = rates_frd.z();
  mavlink_msg_attitude_quaternion_encode(kApSys, kApComp, &m, &p);
  return bytes(m);
}
std::vector<uint8_t> highresImu(uint64_t t_us, const Eigen::Vector3d& acc_frd, const Eigen::Vector3d& gyro_frd) {
  mavlink_message_t m;
  mavlink_highres_imu_t p{};
  p.time_usec = t_us;
  p.xacc = acc_frd.x();
  p.yacc = acc_frd.y();
  p.zacc = acc_frd.z();
  p.xgyro = gyro_frd.x();
  p.ygyro = gyro_frd.y();
  p.zgyro = gyro_frd.z();
  mavlink_msg_highres_imu_encode(kApSys, kApComp, &m, &p);
  return bytes(m);
}
std::vector<uint8_t> pressure(uint32_t t_ms, float hpa) {
  mavlink_message_t m;
  mavlink_msg_scaled_pressure_pack(kApSys, kApComp, &m, t_ms, hpa, 0.0f, 2150, 0);
  return bytes(m);
}
std::vector<uint8_t> timesync(int64_t tc1, int64_t ts1) {
  mavlink_message_t m;
  mavlink_timesync_t p{tc1, ts1};
  mavlink_msg_timesync_encode(kApSys, kApComp, &m, &p);
  return bytes(m);
}
void feed(BridgeCore& core, const std::vector<uint8_t>& b, int64_t now_ns) { core.receive(b.data(), b.size(), now_ns); }
}  // namespace

TEST(MavlinkUrl, ParsesSerialAndUdp) {
  Endpoint e;
  std::string err;
  ASSERT_TRUE(parseUrl("serial:///dev/ttyACM0:921600", &e, &err)) << err;
  EXPECT_EQ(e.kind, Endpoint::Kind::Serial);
  EXPECT_EQ(e.device, "/dev/ttyACM0");
  EXPECT_EQ(e.baud, 921600);
  ASSERT_TRUE(parseUrl("udp://:14540", &e, &err)) << err;
  EXPECT_EQ(e.kind, Endpoint::Kind::Udp);
  EXPECT_EQ(e.bind_host, "");
  EXPECT_EQ(e.bind_port, 14540);
  EXPECT_TRUE(e.remote_host.empty());
  ASSERT_TRUE(parseUrl("udp://127.0.0.1:14540@127.0.0.1:14580", &e, &err)) << err;
  EXPECT_EQ(e.remote_host, "127.0.0.1");
  EXPECT_EQ(e.remote_port, 14580);
  for (const char* bad : {"tcp://:5760", "serial:///dev/ttyACM0", "serial:///dev/ttyACM0:fast", "udp://:0",
                          "udp://:70000", "udp://host", "udp://:14540@:14580", ""}) {
    err.clear();
    EXPECT_FALSE(parseUrl(bad, &e, &err)) << bad;
    EXPECT_FALSE(err.empty()) << bad;
  }
}

TEST(MavlinkSticks, ManualControlScalesAndSigns) {
  ManualControl m;
  std::string err;
  ASSERT_TRUE(sticksToManualControl(0.25, -0.5, 0.0, 1.0, &m, &err));
  EXPECT_EQ(m.y, 250);   // roll right
  EXPECT_EQ(m.x, -500);  // pitch back
  EXPECT_EQ(m.z, 500);   // centre throttle
  EXPECT_EQ(m.r, 1000);  // yaw clockwise
  ASSERT_TRUE(sticksToManualControl(-1.0, 1.0, -1.0, -1.0, &m, &err));
  EXPECT_EQ(m.y, -1000);
  EXPECT_EQ(m.x, 1000);
  EXPECT_EQ(m.z, 0);
  EXPECT_EQ(m.r, -1000);
  ASSERT_TRUE(sticksToManualControl(0, 0, 1.0, 0, &m, &err));
  EXPECT_EQ(m.z, 1000);
  EXPECT_FALSE(sticksToManualControl(NAN, 0, 0, 0, &m, &err));
  EXPECT_NE(err.find("lat"), std::string::npos);
  EXPECT_FALSE(sticksToManualControl(0, 0, 1.5, 0, &m, &err));
  EXPECT_NE(err.find("col"), std::string::npos);
}

TEST(MavlinkSticks, RcOverrideArdupilotConvention) {
  BridgeConfig cfg;
  std::array<uint16_t, 18> ch;
  std::string err;
  ASSERT_TRUE(sticksToRcChannels(0.5, 0.5, -1.0, -0.2, cfg, &ch, &err));
  EXPECT_EQ(ch[0], 1750);  // roll right: high
  EXPECT_EQ(ch[1], 1250);  // pitch forward: LOW
  EXPECT_EQ(ch[2], 1000);  // throttle down
  EXPECT_EQ(ch[3], 1400);  // yaw left: low
  for (int i = 4; i < 18; ++i) EXPECT_EQ(ch[i], UINT16_MAX);
  cfg.rc_channels = {2, 1, 4, 3};
  ASSERT_TRUE(sticksToRcChannels(0.5, 0.5, -1.0, -0.2, cfg, &ch, &err));
  EXPECT_EQ(ch[1], 1750);
  EXPECT_EQ(ch[3], 1000);
  cfg.rc_channels = {1, 1, 3, 4};
  EXPECT_NE(cfg.check().find("rc_channels"), std::string::npos);
}

TEST(MavlinkConfig, NamesBadParameter) {
  BridgeConfig cfg;
  EXPECT_EQ(cfg.check(), "");
  cfg.heartbeat_timeout_s = 0.0;
  EXPECT_NE(cfg.check().find("heartbeat_timeout_s"), std::string::npos);
  cfg = BridgeConfig();
  cfg.system_id = 0;
  EXPECT_NE(cfg.check().find("system_id"), std::string::npos);
}

TEST(MavlinkClock, SmallestRoundTripWins) {
  ClockOffset c;
  EXPECT_FALSE(c.valid());
  const int64_t offset = -123456789012;  // autopilot boot clock = local - 123 s
  c.addSystemTime(static_cast<uint32_t>((200000000000 + offset) / 1000000), 200000000000 + 3000000);  // 3 ms late
  EXPECT_EQ(c.source(), ClockOffset::Source::SystemTime);
  EXPECT_NEAR(c.offsetNs(), offset - 3000000, 1000000);
  std::mt19937 rng(7);
  std::uniform_int_distribution<int64_t> up(100000, 5000000), down(100000, 5000000);
  int64_t t = 300000000000;
  for (int i = 0; i < 20; ++i, t += 100000000) {
    const int64_t u = up(rng), d = down(rng);
    EXPECT_TRUE(c.addRoundTrip(t, t + u + offset, t + u + d));
  }
  EXPECT_EQ(c.source(), ClockOffset::Source::Timesync);
  // Error bound: half the best round trip.
  EXPECT_LE(std::abs(c.offsetNs() - offset), c.roundTripNs() / 2 + 1);
  EXPECT_FALSE(c.addRoundTrip(t, t + offset, t + 100000000));  // 100 ms round trip: rejected
  EXPECT_EQ(c.rejected(), 1);
  // The autopilot reboots: its clock restarts near 0.
  c.addRoundTrip(t + 1000000000, 5000000, t + 1000100000);
  EXPECT_EQ(c.reboots(), 1);
  EXPECT_NEAR(c.offsetNs(), 5000000 - (t + 1000050000), 1);
}

TEST(MavlinkBridge, ConvertsAttitudeImuPressureAndStamps) {
  BridgeConfig cfg;
  BridgeCore core(cfg);
  const int64_t offset = 1000000000000;  // local = remote + 1000 s
  feed(core, heartbeat(), offset);
  EXPECT_EQ(core.updateLink(offset), LinkEvent::Up);
  EXPECT_EQ(core.targetSystem(), kApSys);
  EXPECT_EQ(flightModeName(core.autopilotHeartbeat()), "POSCTL");
  EXPECT_TRUE(core.autopilotHeartbeat().armed());
  // Before any clock source: arrival time, flagged.
  feed(core, highresImu(1000, {0, 0, -9.81}, {0, 0, 0}), offset + 5000000);
  auto imu = core.takeImu();
  ASSERT_EQ(imu.size(), 1u);
  EXPECT_FALSE(imu[0].synced);
  EXPECT_FALSE(imu[0].has_orientation);
  EXPECT_EQ(imu[0].stamp_ns, offset + 5000000);
  // TIMESYNC: the bridge's request at local L comes back with the autopilot's time.
  const int64_t L = offset + 2000000000;
  const std::vector<uint8_t> req = core.timesyncRequest(L);
  ASSERT_FALSE(req.empty());
  feed(core, timesync(L - offset + 100000, L), L + 200000);  // 0.2 ms round trip
  ASSERT_EQ(core.clock().source(), ClockOffset::Source::Timesync);
  EXPECT_EQ(core.clock().offsetNs(), -offset);
  // Yaw +90 deg NED (facing east), nose up 0.1, rolling right 0.3 rad/s, yawing clockwise 0.5 rad/s.
  const Eigen::Quaterniond q_ned(frames::eulerToMatrix({0.0, 0.1, M_PI_2}));
  feed(core, attitude(2500, q_ned, {0.3, 0.0, 0.5}), L + 600000000);
  feed(core, highresImu(2500000, {0.2, 0.4, -9.8}, {0.3, 0.0, 0.5}), L + 600000000);
  feed(core, pressure(2500, 1013.25f), L + 600000000);
  imu = core.takeImu();
  ASSERT_EQ(imu.size(), 1u);
  EXPECT_TRUE(imu[0].synced);
  EXPECT_EQ(imu[0].stamp_ns, offset + 2500000000);
  ASSERT_TRUE(imu[0].has_orientation);
  const frames::Euler e = frames::matrixToEuler(imu[0].orientation_enu_flu.toRotationMatrix());
  EXPECT_NEAR(e.yaw, 0.0, 1e-6);     // east is REP-103 yaw 0
  EXPECT_NEAR(e.pitch, -0.1, 1e-6);  // nose up is negative pitch about FLU y
  EXPECT_NEAR(e.roll, 0.0, 1e-6);
  EXPECT_NEAR(imu[0].angular_velocity_flu.x(), 0.3, 1e-6);
  EXPECT_NEAR(imu[0].angular_velocity_flu.z(), -0.5, 1e-6);  // clockwise = negative about up
  EXPECT_NEAR(imu[0].linear_acceleration_flu.y(), -0.4, 1e-6);
  EXPECT_NEAR(imu[0].linear_acceleration_flu.z(), 9.8, 1e-5);  // at rest: +g up in FLU
  auto p = core.takePressure();
  ASSERT_EQ(p.size(), 1u);
  EXPECT_NEAR(p[0].pressure_pa, 101325.0, 0.01);
  EXPECT_EQ(p[0].stamp_ns, offset + 2500000000);
  // An IMU sample 0.5 s after the last attitude: no orientation (counted).
  feed(core, highresImu(3000000, {0, 0, -9.8}, {0, 0, 0}), L + 1100000000);
  imu = core.takeImu();
  ASSERT_EQ(imu.size(), 1u);
  EXPECT_FALSE(imu[0].has_orientation);
  EXPECT_EQ(core.staleAttitude(), 1u);
}

TEST(MavlinkBridge, AnswersTimesyncRequests) {
  BridgeCore core(BridgeConfig{});
  feed(core, timesync(0, 777), 5000);
  const auto replies = core.takeReplies();
  ASSERT_EQ(replies.size(), 1u);
  // Parse our own reply back.
  mavlink_message_t msg, rmsg;
  mavlink_status_t st{}, rst;
  int got = 0;
  for (uint8_t b : replies[0])
    if (mavlink_frame_char_buffer(&msg, &st, b, &rmsg, &rst) == MAVLINK_FRAMING_OK) {
      mavlink_timesync_t t;
      mavlink_msg_timesync_decode(&rmsg, &t);
      EXPECT_EQ(t.tc1, 5000);
      EXPECT_EQ(t.ts1, 777);
      EXPECT_EQ(rmsg.sysid, 1);
      EXPECT_EQ(rmsg.compid, 191);
      ++got;
    }
  EXPECT_EQ(got, 1);
  EXPECT_FALSE(core.clock().valid());
}

TEST(MavlinkBridge, HeartbeatLossAndReturn) {
  BridgeConfig cfg;
  cfg.heartbeat_timeout_s = 1.0;
  BridgeCore core(cfg);
  EXPECT_EQ(core.updateLink(0), LinkEvent::None);
  feed(core, heartbeat(), 1000000000);
  EXPECT_EQ(core.updateLink(1000000000), LinkEvent::Up);
  EXPECT_EQ(core.updateLink(1900000000), LinkEvent::None);
  EXPECT_EQ(core.updateLink(2000000000), LinkEvent::None);  // exactly at the limit: still ok
  EXPECT_EQ(core.updateLink(2000000001), LinkEvent::Lost);
  EXPECT_EQ(core.updateLink(3000000000), LinkEvent::None);
  EXPECT_FALSE(core.linkOk());
  feed(core, heartbeat(), 4000000000);
  EXPECT_EQ(core.updateLink(4000000000), LinkEvent::Up);
}

TEST(MavlinkBridge, BadInputCountedNotFatal) {
  BridgeConfig cfg;
  cfg.target_system_id = 1;
  BridgeCore core(cfg);
  std::mt19937 rng(42);
  std::uniform_int_distribution<int> byte(0, 255);
  // Random garbage, including stray start bytes.
  std::vector<uint8_t> junk(5000);
  for (auto& b : junk) b = static_cast<uint8_t>(byte(rng));
  junk[100] = 0xFD;
  feed(core, junk, 1);
  const uint64_t after_junk = core.counters().bad_crc + core.counters().unknown + core.counters().parse_errors;
  EXPECT_GT(after_junk, 0u);
  // Junk can leave the parser inside a would-be frame: a run of zeros (no start byte) ends it.
  feed(core, std::vector<uint8_t>(300, 0), 1);
  // A corrupt frame (payload bit flipped): bad CRC, and nothing decoded from it.
  std::vector<uint8_t> hb = heartbeat();
  hb[12] ^= 0x10;
  const uint64_t crc_before = core.counters().bad_crc;
  feed(core, hb, 2);
  EXPECT_EQ(core.counters().bad_crc, crc_before + 1);
  EXPECT_FALSE(core.heardAutopilot());
  // A wrong checksum byte.
  std::vector<uint8_t> p = pressure(10, 1000.0f);
  p[p.size() - 1] ^= 0xFF;
  feed(core, p, 3);
  EXPECT_EQ(core.counters().bad_crc, crc_before + 2);
  EXPECT_TRUE(core.takePressure().empty());
  // A message of another dialect (ArduPilot's AHRS2, id 178): unknown, named in the mismatches.
  mavlink_message_t m = {};
  const uint8_t payload[24] = {0};
  mavlink_status_t st{};
  std::memcpy(_MAV_PAYLOAD_NON_CONST(&m), payload, sizeof(payload));
  m.msgid = 178;
  mavlink_finalize_message_buffer(&m, 1, 1, &st, 24, 24, 47);
  const uint64_t unknown_before = core.counters().unknown;
  feed(core, bytes(m), 4);
  EXPECT_EQ(core.counters().unknown, unknown_before + 1);
  EXPECT_EQ(core.counters().last_unknown_id, 178u);
  // Good frames still decode after all that.
  feed(core, heartbeat(), 5);
  EXPECT_TRUE(core.heardAutopilot());
  bool dialect = false;
  for (const auto& s : core.mismatches()) dialect |= s.find("common dialect") != std::string::npos;
  EXPECT_TRUE(dialect);
}

TEST(MavlinkBridge, NamesVersionAndSystemMismatches) {
  BridgeConfig cfg;
  cfg.target_system_id = 1;
  BridgeCore core(cfg);
  feed(core, heartbeat(2), 1);  // another vehicle
  EXPECT_FALSE(core.heardAutopilot());
  feed(core, heartbeat(1, 2), 2);  // old version byte
  ASSERT_TRUE(core.heardAutopilot());
  ASSERT_FALSE(core.mismatches().empty());
  EXPECT_NE(core.mismatches().front().find("version 2"), std::string::npos) << core.mismatches().front();
  // A MAVLink 1 frame.
  mavlink_message_t m;
  mavlink_status_t* st = mavlink_get_channel_status(MAVLINK_COMM_1);
  st->flags |= MAVLINK_STATUS_FLAG_OUT_MAVLINK1;
  mavlink_msg_heartbeat_pack_chan(1, 1, MAVLINK_COMM_1, &m, MAV_TYPE_QUADROTOR, MAV_AUTOPILOT_ARDUPILOTMEGA, 1, 5, 4);
  feed(core, bytes(m), 3);
  EXPECT_EQ(core.counters().mavlink1, 1u);
  EXPECT_EQ(flightModeName(core.autopilotHeartbeat()), "LOITER");
  const auto mm = core.mismatches();
  std::string all;
  for (const auto& s : mm) all += s + "\n";
  EXPECT_NE(all.find("MAVLink 1 frames"), std::string::npos) << all;
  EXPECT_NE(all.find("system 2"), std::string::npos) << all;
}

TEST(MavlinkBridge, SticksAndOdometryFrames) {
  BridgeCore core(BridgeConfig{});
  feed(core, heartbeat(7), 1);
  std::vector<uint8_t> f;
  std::string err;
  ASSERT_TRUE(core.manualControlFrame(0.1, 0.2, 0.4, -0.3, &f, &err));
  mavlink_message_t msg, rmsg;
  mavlink_status_t st{}, rst;
  int n = 0;
  for (uint8_t b : f)
    if (mavlink_frame_char_buffer(&msg, &st, b, &rmsg, &rst) == MAVLINK_FRAMING_OK) {
      ASSERT_EQ(rmsg.msgid, static_cast<uint32_t>(MAVLINK_MSG_ID_MANUAL_CONTROL));
      mavlink_manual_control_t mc;
      mavlink_msg_manual_control_decode(&rmsg, &mc);
      EXPECT_EQ(mc.target, 7);
      EXPECT_EQ(mc.x, 200);
      EXPECT_EQ(mc.y, 100);
      EXPECT_EQ(mc.z, 700);
      EXPECT_EQ(mc.r, -300);
      ++n;
    }
  EXPECT_EQ(n, 1);
  EXPECT_FALSE(core.manualControlFrame(0, 0, INFINITY, 0, &f, &err));
  // Stream requests: COMMAND_LONG SET_MESSAGE_INTERVAL to the learned autopilot.
  const auto req = core.streamRequests();
  ASSERT_EQ(req.size(), 4u);
  n = 0;
  for (uint8_t b : req[1])
    if (mavlink_frame_char_buffer(&msg, &st, b, &rmsg, &rst) == MAVLINK_FRAMING_OK) {
      mavlink_command_long_t c;
      mavlink_msg_command_long_decode(&rmsg, &c);
      EXPECT_EQ(c.command, MAV_CMD_SET_MESSAGE_INTERVAL);
      EXPECT_EQ(c.target_system, 7);
      EXPECT_FLOAT_EQ(c.param1, 105.0f);
      EXPECT_FLOAT_EQ(c.param2, 10000.0f);
      ++n;
    }
  EXPECT_EQ(n, 1);
  // ODOMETRY: 1 m east, 2 m north, 3 m up; facing north; flying forward 0.5 m/s.
  std::array<double, 36> pc{}, tc{};
  pc[0] = 0.01;
  pc[7] = 0.04;
  const Eigen::Quaterniond north(Eigen::AngleAxisd(M_PI_2, Eigen::Vector3d::UnitZ()));
  f = core.odometryFrame(0, {1, 2, 3}, north, {0.5, 0, 0}, {0, 0, 0.1}, pc, tc);
  n = 0;
  for (uint8_t b : f)
    if (mavlink_frame_char_buffer(&msg, &st, b, &rmsg, &rst) == MAVLINK_FRAMING_OK) {
      mavlink_odometry_t o;
      mavlink_msg_odometry_decode(&rmsg, &o);
      EXPECT_FLOAT_EQ(o.x, 2.0f);
      EXPECT_FLOAT_EQ(o.y, 1.0f);
      EXPECT_FLOAT_EQ(o.z, -3.0f);
      EXPECT_NEAR(o.q[0], 1.0, 1e-6);  // facing north = NED identity
      EXPECT_FLOAT_EQ(o.vx, 0.5f);
      EXPECT_FLOAT_EQ(o.yawspeed, -0.1f);
      EXPECT_FLOAT_EQ(o.pose_covariance[0], 0.04f);  // north variance = ENU y variance
      EXPECT_FLOAT_EQ(o.pose_covariance[6], 0.01f);
      ++n;
    }
  EXPECT_EQ(n, 1);
}
