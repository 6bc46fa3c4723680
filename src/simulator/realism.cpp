#include "uav_indoor_nav/simulator/realism.h"
#include "uav_indoor_nav/common/yaml_file.h"

#include <cmath>
#include <fstream>
#include <stdexcept>

#include <yaml-cpp/yaml.h>

namespace uav_indoor_nav {
namespace simulator {

bool RealismConfig::any() const {
  return timing.enabled || ahrs.enabled || camera.enabled || laser.enabled || baro.enabled || calibration.enabled ||
         draft.enabled;
}

namespace {

struct Reader {
  std::string path;
  [[noreturn]] void fail(const std::string& what) const { throw std::runtime_error("realism " + path + ": " + what); }
  void num(const YAML::Node& sec, const std::string& s, const char* key, double& out, double lo, double hi) const {
    if (!sec[key]) return;
    try {
      out = sec[key].as<double>();
    } catch (const YAML::Exception&) {
      fail(s + "." + key + " must be a number");
    }
    if (!std::isfinite(out) || out < lo || out > hi)
      fail(s + "." + key + " = " + std::to_string(out) + " out of range [" + std::to_string(lo) + ", " +
           std::to_string(hi) + "]");
  }
  void flag(const YAML::Node& sec, const std::string& s, const char* key, bool& out) const {
    if (!sec[key]) return;
    try {
      out = sec[key].as<bool>();
    } catch (const YAML::Exception&) {
      fail(s + "." + key + " must be true or false");
    }
  }
  YAML::Node section(const YAML::Node& root, const char* name, bool& enabled) const {
    const YAML::Node sec = root[name];
    if (!sec) return YAML::Node(YAML::NodeType::Map);
    if (!sec.IsMap()) fail(std::string(name) + " must be a map");
    enabled = true;  // a section present is on unless it says enabled: false
    flag(sec, name, "enabled", enabled);
    return sec;
  }
};

}  // namespace

RealismConfig readRealism(const std::string& path) {
  Reader r{path};
  YAML::Node root = loadYamlFile(path, [&](const std::string& w) { r.fail(w); });
  if (root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
  if (!root.IsMap()) r.fail("must be a map of sections");
  static const char* known[] = {"profile", "timing", "ahrs", "camera", "laser", "baro", "calibration", "draft"};
  for (const auto& kv : root) {
    const std::string k = kv.first.as<std::string>();
    bool ok = false;
    for (const char* n : known) ok = ok || k == n;
    if (!ok) r.fail("unknown section '" + k + "'");
  }
  RealismConfig c;
  if (root["profile"]) c.profile = root["profile"].as<std::string>();
  {
    auto& p = c.timing;
    const YAML::Node s = r.section(root, "timing", p.enabled);
    r.num(s, "timing", "control_delay_s", p.control_delay_s, 0.0, 0.2);
    r.num(s, "timing", "exposure_s", p.exposure_s, 0.0, 0.03);
    r.num(s, "timing", "camera_latency_s", p.camera_latency_s, 0.0, 0.2);
    r.num(s, "timing", "ahrs_latency_s", p.ahrs_latency_s, 0.0, 0.05);
    r.num(s, "timing", "camera_clock_offset_s", p.camera_clock_offset_s, -0.05, 0.05);
    if (p.camera_latency_s < 0.5 * p.exposure_s) r.fail("timing.camera_latency_s must be >= exposure_s / 2");
  }
  {
    auto& p = c.ahrs;
    const YAML::Node s = r.section(root, "ahrs", p.enabled);
    r.num(s, "ahrs", "tilt_error_rms_deg", p.tilt_error_rms_deg, 0.0, 5.0);
    r.num(s, "ahrs", "tilt_error_tau_s", p.tilt_error_tau_s, 0.1, 1000.0);
    r.num(s, "ahrs", "rotor_frequency_hz", p.rotor_frequency_hz, 0.0, 1000.0);
    r.num(s, "ahrs", "rotor_frequency_jitter_hz", p.rotor_frequency_jitter_hz, 0.0, 50.0);
    r.num(s, "ahrs", "accel_vibration_mps2", p.accel_vibration_mps2, 0.0, 5.0);
    r.num(s, "ahrs", "gyro_vibration_radps", p.gyro_vibration_radps, 0.0, 1.0);
  }
  {
    auto& p = c.camera;
    const YAML::Node s = r.section(root, "camera", p.enabled);
    if (s["distortion"]) {
      const YAML::Node d = s["distortion"];
      if (!d.IsSequence() || d.size() != 5) r.fail("camera.distortion must be a list of 5 numbers [k1, k2, p1, p2, k3]");
      for (size_t i = 0; i < 5; ++i) {
        p.distortion[i] = d[i].as<double>();
        if (!std::isfinite(p.distortion[i]) || std::abs(p.distortion[i]) > 2.0) r.fail("camera.distortion values must be finite, |d| <= 2");
      }
    }
    r.flag(s, "camera", "motion_blur", p.motion_blur);
    r.num(s, "camera", "exposure_gain_rms", p.exposure_gain_rms, 0.0, 0.5);
    r.num(s, "camera", "exposure_gain_tau_s", p.exposure_gain_tau_s, 0.1, 1000.0);
    r.num(s, "camera", "vignetting_corner_loss", p.vignetting_corner_loss, 0.0, 0.9);
    r.flag(s, "camera", "fresh_noise", p.fresh_noise);
    r.num(s, "camera", "render_scale", p.render_scale, 0.3, 2.0);
  }
  {
    auto& p = c.laser;
    const YAML::Node s = r.section(root, "laser", p.enabled);
    r.num(s, "laser", "ceiling_height_m", p.ceiling_height_m, 0.5, 100.0);
    r.num(s, "laser", "grazing_start_deg", p.grazing_start_deg, 0.0, 90.0);
    r.num(s, "laser", "grazing_full_deg", p.grazing_full_deg, 0.0, 90.0);
    r.num(s, "laser", "dropout_probability", p.dropout_probability, 0.0, 1.0);
    r.num(s, "laser", "range_sigma_per_m", p.range_sigma_per_m, 0.0, 0.1);
    r.num(s, "laser", "grazing_sigma_gain", p.grazing_sigma_gain, 0.0, 100.0);
    if (!(p.grazing_full_deg > p.grazing_start_deg)) r.fail("laser.grazing_full_deg must be > grazing_start_deg");
  }
  {
    auto& p = c.baro;
    const YAML::Node s = r.section(root, "baro", p.enabled);
    r.num(s, "baro", "temperature_drift_pa_per_s", p.temperature_drift_pa_per_s, -1.0, 1.0);
    r.num(s, "baro", "ventilation_rms_pa", p.ventilation_rms_pa, 0.0, 50.0);
    r.num(s, "baro", "ventilation_tau_s", p.ventilation_tau_s, 0.1, 1000.0);
    r.num(s, "baro", "door_events_per_min", p.door_events_per_min, 0.0, 60.0);
    r.num(s, "baro", "door_step_pa", p.door_step_pa, 0.0, 100.0);
    r.num(s, "baro", "door_decay_s", p.door_decay_s, 0.1, 1000.0);
    r.num(s, "baro", "rotor_wash_pa_per_mps2", p.rotor_wash_pa_per_mps2, 0.0, 50.0);
  }
  {
    auto& p = c.calibration;
    const YAML::Node s = r.section(root, "calibration", p.enabled);
    r.num(s, "calibration", "mount_angle_deg", p.mount_angle_deg, 0.0, 10.0);
    r.num(s, "calibration", "mount_offset_m", p.mount_offset_m, 0.0, 0.1);
    r.num(s, "calibration", "focal_error", p.focal_error, 0.0, 0.1);
    r.num(s, "calibration", "principal_point_px", p.principal_point_px, 0.0, 20.0);
  }
  {
    auto& p = c.draft;
    const YAML::Node s = r.section(root, "draft", p.enabled);
    r.num(s, "draft", "speed_rms_mps", p.speed_rms_mps, 0.0, 3.0);
    r.num(s, "draft", "tau_s", p.tau_s, 0.1, 1000.0);
  }
  return c;
}

GaussMarkov::GaussMarkov(double sigma, double tau_s, std::mt19937& rng) : sigma_(sigma), tau_(tau_s) {
  x_ = sigma_ * n01_(rng);
}

double GaussMarkov::step(double dt, std::mt19937& rng) {
  const double a = std::exp(-std::max(dt, 0.0) / tau_);
  x_ = a * x_ + sigma_ * std::sqrt(std::max(0.0, 1.0 - a * a)) * n01_(rng);
  return x_;
}

Eigen::Isometry3d perturbMount(const Eigen::Isometry3d& T, const CalibrationRealism& c, std::mt19937& rng) {
  std::normal_distribution<double> n01(0.0, 1.0);
  // Per axis sigma / sqrt 3: the total angle and offset have the part's RMS.
  const double a = c.mount_angle_deg * M_PI / 180.0 / std::sqrt(3.0), o = c.mount_offset_m / std::sqrt(3.0);
  const Eigen::Vector3d rot(a * n01(rng), a * n01(rng), a * n01(rng));
  const Eigen::Vector3d off(o * n01(rng), o * n01(rng), o * n01(rng));
  Eigen::Isometry3d P = T;
  if (rot.norm() > 0.0) P.linear() = Eigen::AngleAxisd(rot.norm(), rot.normalized()).toRotationMatrix() * T.linear();
  P.translation() += off;
  return P;
}

Eigen::Vector2d distortNormalized(const Eigen::Vector2d& p, const std::array<double, 5>& d) {
  const double x = p.x(), y = p.y(), r2 = x * x + y * y;
  const double radial = 1.0 + d[0] * r2 + d[1] * r2 * r2 + d[4] * r2 * r2 * r2;
  return {x * radial + 2.0 * d[2] * x * y + d[3] * (r2 + 2.0 * x * x),
          y * radial + d[2] * (r2 + 2.0 * y * y) + 2.0 * d[3] * x * y};
}

}  // namespace simulator
}  // namespace uav_indoor_nav
