#include "uav_indoor_nav/mavlink/bridge_core.h"

#include <cmath>
#include <limits>
#include <sstream>

#include "uav_indoor_nav/common/frames.h"

namespace uav_indoor_nav {
namespace mavlink {

namespace {
constexpr uint8_t kAutopilotInvalid = 8;  // MAV_AUTOPILOT_INVALID: not a flight controller
constexpr uint8_t kAutopilotArdupilot = 3, kAutopilotPx4 = 12;
constexpr uint8_t kTypeGcs = 6;
constexpr uint64_t kEpochUsec = 1000000000000000ULL;  // time_usec above this is UNIX time (after 2001)

bool checkSticks(double lat, double lon, double col, double ped, std::string* error) {
  const double v[4] = {lat, lon, col, ped};
  const char* names[4] = {"lat", "lon", "col", "ped"};
  for (int i = 0; i < 4; ++i) {
    if (!std::isfinite(v[i]) || std::abs(v[i]) > 1.0) {
      std::ostringstream s;
      s << "control input " << names[i] << " = " << v[i] << " is " << (std::isfinite(v[i]) ? "outside [-1, 1]" : "not finite");
      *error = s.str();
      return false;
    }
  }
  return true;
}
int16_t scale(double v, double k) { return static_cast<int16_t>(std::lround(v * k)); }

// Upper triangle of a 6x6 (MAVLink's 21-float covariance).
std::array<float, 21> upperTriangle(const Eigen::Matrix<double, 6, 6>& m) {
  std::array<float, 21> out{};
  int k = 0;
  for (int r = 0; r < 6; ++r)
    for (int c = r; c < 6; ++c) out[k++] = static_cast<float>(m(r, c));
  return out;
}
}  // namespace

std::string BridgeConfig::check() const {
  auto bad = [](const std::string& name, double v, const std::string& range) {
    std::ostringstream s;
    s << "parameter " << name << " = " << v << " is outside " << range;
    return s.str();
  };
  if (system_id < 1 || system_id > 255) return bad("system_id", system_id, "[1, 255]");
  if (component_id < 1 || component_id > 255) return bad("component_id", component_id, "[1, 255]");
  if (target_system_id < 0 || target_system_id > 255) return bad("target_system_id", target_system_id, "[0, 255]");
  if (target_component_id < 0 || target_component_id > 255) return bad("target_component_id", target_component_id, "[0, 255]");
  if (!(heartbeat_timeout_s > 0.0 && heartbeat_timeout_s <= 60.0)) return bad("heartbeat_timeout_s", heartbeat_timeout_s, "(0, 60]");
  if (!(attitude_max_age_s > 0.0 && attitude_max_age_s <= 1.0)) return bad("attitude_max_age_s", attitude_max_age_s, "(0, 1]");
  for (int i = 0; i < 4; ++i) {
    if (rc_channels[i] < 1 || rc_channels[i] > 18) return bad("rc_channels[" + std::to_string(i) + "]", rc_channels[i], "[1, 18]");
    for (int j = 0; j < i; ++j)
      if (rc_channels[i] == rc_channels[j]) return "parameter rc_channels uses channel " + std::to_string(rc_channels[i]) + " twice";
  }
  if (!(imu_rate_hz >= 0.0 && imu_rate_hz <= 1000.0)) return bad("imu_rate_hz", imu_rate_hz, "[0, 1000]");
  if (!(pressure_rate_hz >= 0.0 && pressure_rate_hz <= 1000.0)) return bad("pressure_rate_hz", pressure_rate_hz, "[0, 1000]");
  if (rc_pwm_min_us < 800 || rc_pwm_min_us > 2200) return bad("rc_pwm_min_us", rc_pwm_min_us, "[800, 2200]");
  if (rc_pwm_max_us < 800 || rc_pwm_max_us > 2200 || rc_pwm_max_us <= rc_pwm_min_us)
    return bad("rc_pwm_max_us", rc_pwm_max_us, "(rc_pwm_min_us, 2200]");
  return "";
}

bool sticksToManualControl(double lat, double lon, double col, double ped, ManualControl* out, std::string* error) {
  if (!checkSticks(lat, lon, col, ped, error)) return false;
  out->x = scale(lon, 1000.0);           // pitch: + forward (nose down)
  out->y = scale(lat, 1000.0);           // roll: + right
  out->z = scale(0.5 * (col + 1.0), 1000.0);  // throttle 0..1000, 500 = centre stick
  out->r = scale(ped, 1000.0);           // yaw: + clockwise (right), as PX4 and ArduPilot read r
  return true;
}

bool sticksToRcChannels(double lat, double lon, double col, double ped, const BridgeConfig& cfg,
                        std::array<uint16_t, 18>* out, std::string* error) {
  if (!checkSticks(lat, lon, col, ped, error)) return false;
  out->fill(std::numeric_limits<uint16_t>::max());  // "ignore this field"
  const double mid = 0.5 * (cfg.rc_pwm_min_us + cfg.rc_pwm_max_us), half = 0.5 * (cfg.rc_pwm_max_us - cfg.rc_pwm_min_us);
  // ArduPilot's RC convention: roll right, throttle up, yaw right = high PWM; pitch forward = LOW PWM.
  const double v[4] = {lat, -lon, col, ped};
  for (int i = 0; i < 4; ++i) (*out)[cfg.rc_channels[i] - 1] = static_cast<uint16_t>(std::lround(mid + half * v[i]));
  return true;
}

std::string flightModeName(const Heartbeat& hb) {
  if (!(hb.base_mode & 1)) return "base_mode " + std::to_string(hb.base_mode);  // no custom mode
  if (hb.autopilot == kAutopilotPx4) {
    const int main_mode = (hb.custom_mode >> 16) & 0xFF, sub_mode = (hb.custom_mode >> 24) & 0xFF;
    static const char* names[] = {"?", "MANUAL", "ALTCTL", "POSCTL", "AUTO", "ACRO", "OFFBOARD", "STABILIZED", "RATTITUDE"};
    std::string s = (main_mode >= 1 && main_mode <= 8) ? names[main_mode] : "PX4 main mode " + std::to_string(main_mode);
    if (main_mode == 4) s += "." + std::to_string(sub_mode);
    return s;
  }
  if (hb.autopilot == kAutopilotArdupilot) {
    switch (hb.custom_mode) {  // ArduCopter
      case 0: return "STABILIZE";
      case 1: return "ACRO";
      case 2: return "ALT_HOLD";
      case 3: return "AUTO";
      case 4: return "GUIDED";
      case 5: return "LOITER";
      case 6: return "RTL";
      case 9: return "LAND";
      case 16: return "POSHOLD";
      default: return "ArduPilot mode " + std::to_string(hb.custom_mode);
    }
  }
  return "custom mode " + std::to_string(hb.custom_mode);
}

BridgeCore::BridgeCore(const BridgeConfig& cfg)
    : cfg_(cfg),
      codec_(static_cast<uint8_t>(cfg.system_id), static_cast<uint8_t>(cfg.component_id)),
      target_system_(cfg.target_system_id) {}

void BridgeCore::receive(const uint8_t* data, std::size_t n, int64_t now_ns) {
  now_ns_ = now_ns;
  codec_.feed(data, n, *this);
}

std::vector<ImuOut> BridgeCore::takeImu() { return std::move(imu_); }
std::vector<PressureOut> BridgeCore::takePressure() { return std::move(pressure_); }
std::vector<std::vector<uint8_t>> BridgeCore::takeReplies() { return std::move(replies_); }

int64_t BridgeCore::toLocal(int64_t remote_ns, bool* synced) {
  *synced = clock_.valid();
  if (!*synced) {
    ++unsynced_;
    return now_ns_;
  }
  return clock_.toLocalNs(remote_ns);
}

void BridgeCore::onHeartbeat(const Heartbeat& hb) {
  // Only a flight controller's heartbeat counts (not a GCS's, not another companion's).
  if (hb.autopilot == kAutopilotInvalid || hb.type == kTypeGcs) return;
  if (cfg_.target_component_id != 0 && hb.compid != cfg_.target_component_id) return;
  if (target_system_ == 0) target_system_ = hb.sysid;  // learn the first autopilot's id
  if (hb.sysid != target_system_) {
    other_system_ = hb.sysid;
    return;
  }
  heartbeat_ = hb;
  heard_ = true;
  heard_since_update_ = true;
  last_heartbeat_ns_ = now_ns_;
}

void BridgeCore::onAttitude(const AttitudeQuaternion& a, bool from_euler) {
  // ATTITUDE_QUATERNION is preferred; ATTITUDE only while no quaternion has come.
  if (from_euler && attitude_from_quaternion_) return;
  if (!from_euler) attitude_from_quaternion_ = true;
  attitude_ = a;
  have_attitude_ = true;
}

void BridgeCore::onImu(const ImuReading& r) {
  int64_t remote_ns = static_cast<int64_t>(r.time_usec) * 1000;
  if (r.time_usec > kEpochUsec) {
    if (!have_unix_) {  // UNIX time without SYSTEM_TIME to relate it to boot time: use arrival
      remote_ns = -1;
    } else {
      remote_ns -= unix_minus_boot_ns_;
    }
  }
  ImuOut out;
  if (remote_ns < 0) {
    ++unsynced_;
    out.stamp_ns = now_ns_;
  } else {
    out.stamp_ns = toLocal(remote_ns, &out.synced);
  }
  out.linear_acceleration_flu = frames::frdToFlu(Eigen::Vector3d(r.accel_frd[0], r.accel_frd[1], r.accel_frd[2]));
  if (have_attitude_) {
    const int64_t att_ns = static_cast<int64_t>(attitude_.time_boot_ms) * 1000000;
    const int64_t imu_ns = static_cast<int64_t>(r.time_usec) * 1000;
    if (r.time_usec <= kEpochUsec && std::abs(static_cast<double>(imu_ns - att_ns)) > cfg_.attitude_max_age_s * 1e9) {
      ++stale_attitude_;
    } else {
      const Eigen::Quaterniond q_ned_frd(attitude_.q_wxyz[0], attitude_.q_wxyz[1], attitude_.q_wxyz[2], attitude_.q_wxyz[3]);
      if (frames::usableQuaternion(q_ned_frd)) {
        out.orientation_enu_flu = frames::nedFrdToEnuFlu(q_ned_frd.normalized());
        out.has_orientation = true;
      }  // else the sample goes out without orientation (covariance -1), as without ATTITUDE_QUATERNION
    }
  }
  const Eigen::Vector3d rates_frd = r.has_gyro ? Eigen::Vector3d(r.gyro_frd[0], r.gyro_frd[1], r.gyro_frd[2])
                                               : Eigen::Vector3d(attitude_.rates_frd[0], attitude_.rates_frd[1], attitude_.rates_frd[2]);
  out.angular_velocity_flu = frames::frdToFlu(rates_frd);
  imu_.push_back(out);
}

void BridgeCore::onPressure(const Pressure& p) {
  PressureOut out;
  out.stamp_ns = toLocal(static_cast<int64_t>(p.time_boot_ms) * 1000000, &out.synced);
  out.pressure_pa = p.pressure_pa;
  out.temperature_c = p.temperature_c;
  pressure_.push_back(out);
}

void BridgeCore::onTimesync(const Timesync& t) {
  if (t.tc1 == 0) {
    // The autopilot asks: answer with our time, its stamp mirrored.
    replies_.push_back(codec_.timesync(now_ns_, t.ts1));
  } else if (target_system_ == 0 || t.sysid == target_system_) {
    // An answer to our request: ts1 is our send time, tc1 the autopilot's.
    clock_.addRoundTrip(t.ts1, t.tc1, now_ns_);
  }
}

void BridgeCore::onSystemTime(const SystemTime& s) {
  clock_.addSystemTime(s.time_boot_ms, now_ns_);
  if (s.time_unix_usec > kEpochUsec) {
    unix_minus_boot_ns_ = static_cast<int64_t>(s.time_unix_usec) * 1000 - static_cast<int64_t>(s.time_boot_ms) * 1000000;
    have_unix_ = true;
  }
}

LinkEvent BridgeCore::updateLink(int64_t now_ns) {
  if (heard_since_update_ && !link_ok_ && now_ns - last_heartbeat_ns_ <= cfg_.heartbeat_timeout_s * 1e9) {
    heard_since_update_ = false;
    link_ok_ = true;
    return LinkEvent::Up;
  }
  heard_since_update_ = false;
  if (link_ok_ && now_ns - last_heartbeat_ns_ > cfg_.heartbeat_timeout_s * 1e9) {
    link_ok_ = false;
    return LinkEvent::Lost;
  }
  return LinkEvent::None;
}

double BridgeCore::heartbeatAgeS(int64_t now_ns) const {
  return heard_ ? (now_ns - last_heartbeat_ns_) * 1e-9 : std::numeric_limits<double>::infinity();
}

std::vector<uint8_t> BridgeCore::timesyncRequest(int64_t now_ns) { return codec_.timesync(0, now_ns); }

std::vector<std::vector<uint8_t>> BridgeCore::streamRequests() {
  std::vector<std::vector<uint8_t>> out;
  const uint8_t sys = static_cast<uint8_t>(target_system_), comp = static_cast<uint8_t>(cfg_.target_component_id);
  auto ask = [&](uint32_t id, double hz) {
    if (hz > 0.0) out.push_back(codec_.setMessageInterval(sys, comp, id, static_cast<int32_t>(std::lround(1e6 / hz))));
  };
  ask(31, cfg_.imu_rate_hz);        // ATTITUDE_QUATERNION
  ask(105, cfg_.imu_rate_hz);       // HIGHRES_IMU
  ask(29, cfg_.pressure_rate_hz);   // SCALED_PRESSURE
  ask(2, cfg_.imu_rate_hz > 0.0 ? 1.0 : 0.0);  // SYSTEM_TIME
  return out;
}

bool BridgeCore::manualControlFrame(double lat, double lon, double col, double ped, std::vector<uint8_t>* out,
                                    std::string* error) {
  ManualControl m;
  if (!sticksToManualControl(lat, lon, col, ped, &m, error)) return false;
  *out = codec_.manualControl(static_cast<uint8_t>(target_system_), m);
  return true;
}

bool BridgeCore::rcOverrideFrame(double lat, double lon, double col, double ped, std::vector<uint8_t>* out,
                                 std::string* error) {
  std::array<uint16_t, 18> ch;
  if (!sticksToRcChannels(lat, lon, col, ped, cfg_, &ch, error)) return false;
  *out = codec_.rcOverride(static_cast<uint8_t>(target_system_), static_cast<uint8_t>(cfg_.target_component_id), ch);
  return true;
}

std::vector<uint8_t> BridgeCore::odometryFrame(int64_t stamp_ns, const Eigen::Vector3d& position_enu,
                                               const Eigen::Quaterniond& q_enu_flu, const Eigen::Vector3d& velocity_flu,
                                               const Eigen::Vector3d& rates_flu, const std::array<double, 36>& pose_cov,
                                               const std::array<double, 36>& twist_cov) {
  Odometry o;
  // The autopilot's boot time, so that its EKF can place the sample.
  const int64_t remote_ns = clock_.valid() ? stamp_ns + clock_.offsetNs() : 0;
  o.time_usec = remote_ns > 0 ? static_cast<uint64_t>(remote_ns / 1000) : 0;
  const Eigen::Vector3d p = frames::enuToNed(position_enu), v = frames::fluToFrd(velocity_flu), w = frames::fluToFrd(rates_flu);
  const Eigen::Quaterniond q = frames::enuFluToNedFrd(q_enu_flu);
  o.position_ned = {p.x(), p.y(), p.z()};
  o.q_wxyz = {q.w(), q.x(), q.y(), q.z()};
  o.velocity_frd = {v.x(), v.y(), v.z()};
  o.rates_frd = {w.x(), w.y(), w.z()};
  const Eigen::Matrix<double, 6, 6> pc = Eigen::Map<const Eigen::Matrix<double, 6, 6, Eigen::RowMajor>>(pose_cov.data());
  const Eigen::Matrix<double, 6, 6> tc = Eigen::Map<const Eigen::Matrix<double, 6, 6, Eigen::RowMajor>>(twist_cov.data());
  o.pose_covariance = upperTriangle(frames::poseCovarianceEnuFluToNedFrd(pc));
  o.velocity_covariance = upperTriangle(frames::twistCovarianceFluToFrd(tc));
  return codec_.odometry(o);
}

std::vector<std::string> BridgeCore::mismatches() const {
  std::vector<std::string> out;
  const CodecCounters& c = codec_.counters();
  if (heard_ && heartbeat_.mavlink_version != 3)
    out.push_back("autopilot heartbeat says MAVLink version " + std::to_string(heartbeat_.mavlink_version) +
                  " (expected 3, the MAVLink 2 common dialect)");
  if (c.mavlink1 > 0)
    out.push_back(std::to_string(c.mavlink1) +
                  " MAVLink 1 frames received: set the autopilot's link to MAVLink 2 (PX4 MAV_PROTO_VER, ArduPilot SERIALn_PROTOCOL=2)");
  if (c.unknown > 0)
    out.push_back(std::to_string(c.unknown) + " messages with ids outside the common dialect (last id " +
                  std::to_string(c.last_unknown_id) + "): dialect mismatch, or corrupt frames");
  if (other_system_ >= 0)
    out.push_back("autopilot heartbeat from system " + std::to_string(other_system_) + ", but the target is system " +
                  std::to_string(target_system_) + " (parameter target_system_id)");
  return out;
}

}  // namespace mavlink
}  // namespace uav_indoor_nav
