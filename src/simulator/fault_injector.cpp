#include "uav_indoor_nav/simulator/fault_injector.h"

#include <cmath>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>

#include <yaml-cpp/yaml.h>

namespace uav_indoor_nav {
namespace simulator {

namespace {

const FaultKind kAllKinds[] = {FaultKind::kCameraBlack, FaultKind::kCameraFrozen, FaultKind::kLightsDim,
                               FaultKind::kLaserBlocked, FaultKind::kLaserDropout, FaultKind::kImuGap,
                               FaultKind::kBaroSpike, FaultKind::kBaroStep, FaultKind::kTopicStop};
const std::set<std::string> kStoppableTopics = {"imu/data", "baro/pressure", "scan", "camera/image_raw"};

[[noreturn]] void fail(const std::string& src, const YAML::Node& n, const std::string& what) {
  std::ostringstream s;
  s << "faults " << src;
  if (n.IsDefined() && n.Mark().line >= 0) s << ":" << n.Mark().line + 1;
  s << ": " << what;
  throw FaultError(s.str());
}

double number(const std::string& src, const YAML::Node& entry, const std::string& key, double lo, double hi) {
  const YAML::Node n = entry[key];
  double v = 0.0;
  try {
    v = n.as<double>();
  } catch (const YAML::Exception&) {
    fail(src, n.IsDefined() ? n : entry, "'" + key + "' must be a number");
  }
  if (!(std::isfinite(v) && v >= lo && v <= hi)) {
    std::ostringstream s;
    s << "'" << key << "' = " << v << " is out of range [" << lo << ", " << hi << "]";
    fail(src, n, s.str());
  }
  return v;
}

}  // namespace

const char* toString(FaultKind k) {
  switch (k) {
    case FaultKind::kCameraBlack: return "camera_black";
    case FaultKind::kCameraFrozen: return "camera_frozen";
    case FaultKind::kLightsDim: return "lights_dim";
    case FaultKind::kLaserBlocked: return "laser_blocked";
    case FaultKind::kLaserDropout: return "laser_dropout";
    case FaultKind::kImuGap: return "imu_gap";
    case FaultKind::kBaroSpike: return "baro_spike";
    case FaultKind::kBaroStep: return "baro_step";
    case FaultKind::kTopicStop: return "topic_stop";
  }
  return "?";
}

FaultInjector FaultInjector::parse(const std::string& text, const std::string& src, unsigned seed) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw FaultError("faults " + src + ": is not valid YAML (" + e.msg + ", line " + std::to_string(e.mark.line + 1) + ")");
  }
  FaultInjector f;
  f.rng_.seed(seed * 7919u + 11u);
  if (root.IsNull()) return f;  // an empty file: no faults
  YAML::Node list = root;
  if (root.IsMap()) {
    for (const auto& kv : root)
      if (kv.first.as<std::string>() != "faults") fail(src, kv.first, "unknown key '" + kv.first.as<std::string>() + "' (expected 'faults')");
    list = root["faults"];
  }
  if (!list.IsSequence()) fail(src, list, "expected a list of {at, duration, what, ...} entries");
  for (const YAML::Node& e : list) {
    if (!e.IsMap()) fail(src, e, "each fault must be a map {at, duration, what, ...}");
    Fault x;
    if (!e["what"]) fail(src, e, "missing 'what'");
    const std::string what = e["what"].as<std::string>();
    bool known = false;
    for (FaultKind k : kAllKinds)
      if (what == toString(k)) {
        x.what = k;
        known = true;
      }
    if (!known)
      fail(src, e["what"], "unknown fault '" + what + "' (camera_black, camera_frozen, lights_dim, laser_blocked, "
                           "laser_dropout, imu_gap, baro_spike, baro_step, topic_stop)");
    std::set<std::string> allowed = {"at", "duration", "what"};
    if (x.what == FaultKind::kLightsDim) allowed.insert("gain");
    if (x.what == FaultKind::kLaserDropout) allowed.insert("fraction");
    if (x.what == FaultKind::kBaroSpike || x.what == FaultKind::kBaroStep) allowed.insert("magnitude_pa");
    if (x.what == FaultKind::kTopicStop) allowed.insert("topic");
    for (const auto& kv : e) {
      const std::string key = kv.first.as<std::string>();
      if (!allowed.count(key)) {
        std::string list_of;
        for (const auto& a : allowed) list_of += (list_of.empty() ? "" : ", ") + a;
        fail(src, kv.first, "unknown key '" + key + "' for " + what + " (allowed: " + list_of + ")");
      }
    }
    if (!e["at"]) fail(src, e, "missing 'at' (sim seconds)");
    if (!e["duration"]) fail(src, e, "missing 'duration' (seconds)");
    x.at = number(src, e, "at", 0.0, 1e6);
    x.duration = number(src, e, "duration", 0.0, 1e6);
    if (x.what == FaultKind::kBaroStep) x.magnitude_pa = 12.0;
    if (e["gain"]) x.gain = number(src, e, "gain", 0.0, 1.0);
    if (e["fraction"]) x.fraction = number(src, e, "fraction", 0.0, 1.0);
    if (e["magnitude_pa"]) x.magnitude_pa = number(src, e, "magnitude_pa", -5000.0, 5000.0);
    if (x.what == FaultKind::kTopicStop) {
      if (!e["topic"]) fail(src, e, "topic_stop needs 'topic' (imu/data, baro/pressure, scan, camera/image_raw)");
      x.topic = e["topic"].as<std::string>();
      if (!kStoppableTopics.count(x.topic))
        fail(src, e["topic"], "topic '" + x.topic + "' cannot be stopped (imu/data, baro/pressure, scan, camera/image_raw)");
    }
    f.faults_.push_back(x);
  }
  return f;
}

FaultInjector FaultInjector::load(const std::string& path, unsigned seed) {
  std::ifstream in(path);
  if (!in) throw FaultError("faults " + path + ": cannot be read");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse(ss.str(), path, seed);
}

bool FaultInjector::active(FaultKind k, double t) const {
  for (const Fault& f : faults_)
    if (f.what == k && f.activeAt(t)) return true;
  return false;
}

void FaultInjector::applyImage(double t, cv::Mat& image) {
  bool touched = false;
  for (const Fault& f : faults_) {
    if (!f.activeAt(t)) continue;
    if (f.what == FaultKind::kCameraBlack) {
      image.setTo(0);
      touched = true;
    } else if (f.what == FaultKind::kCameraFrozen && !last_good_.empty()) {
      last_good_.copyTo(image);
      touched = true;
    } else if (f.what == FaultKind::kLightsDim) {
      image.convertTo(image, -1, f.gain, 0.0);
      touched = true;
    }
  }
  // Keep the last untouched frame while a freeze is scripted at all (a 300 kB copy per frame).
  bool freeze_scripted = false;
  for (const Fault& f : faults_) freeze_scripted = freeze_scripted || f.what == FaultKind::kCameraFrozen;
  if (!touched && freeze_scripted) image.copyTo(last_good_);
}

void FaultInjector::applyScan(double t, std::vector<float>& ranges, float below_min) {
  for (const Fault& f : faults_) {
    if (!f.activeAt(t)) continue;
    if (f.what == FaultKind::kLaserBlocked) {
      for (float& r : ranges) r = below_min;
    } else if (f.what == FaultKind::kLaserDropout) {
      std::uniform_real_distribution<double> u(0.0, 1.0);
      for (float& r : ranges)
        if (u(rng_) < f.fraction) r = std::numeric_limits<float>::infinity();
    }
  }
}

double FaultInjector::baroOffsetPa(double t) const {
  double p = 0.0;
  for (const Fault& f : faults_)
    if ((f.what == FaultKind::kBaroSpike || f.what == FaultKind::kBaroStep) && f.activeAt(t)) p += f.magnitude_pa;
  return p;
}

bool FaultInjector::suppressed(const std::string& topic, double t) const {
  for (const Fault& f : faults_) {
    if (!f.activeAt(t)) continue;
    if (f.what == FaultKind::kImuGap && topic == "imu/data") return true;
    if (f.what == FaultKind::kTopicStop && topic == f.topic) return true;
  }
  return false;
}

std::vector<std::string> FaultInjector::events(double t0, double t1) const {
  std::vector<std::string> out;
  for (const Fault& f : faults_) {
    std::ostringstream s;
    if (f.at > t0 + 1e-9 && f.at <= t1 + 1e-9) {
      s << "fault " << toString(f.what) << (f.topic.empty() ? "" : " " + f.topic) << " starts at " << f.at << " s for "
        << f.duration << " s";
      out.push_back(s.str());
    }
    const double end = f.at + f.duration;
    if (end > t0 + 1e-9 && end <= t1 + 1e-9) {
      std::ostringstream e;
      e << "fault " << toString(f.what) << (f.topic.empty() ? "" : " " + f.topic) << " ends at " << end << " s";
      out.push_back(e.str());
    }
  }
  return out;
}

}  // namespace simulator
}  // namespace uav_indoor_nav
