// Scripted sensor faults for the simulator, ROS-free (sim.launch faults:=<yaml>). The file is
// a list (or a map with key `faults:` holding one) of entries
//   {at: <sim s>, duration: <s>, what: <kind>, ...kind's own keys}
// kinds and their keys:
//   camera_black, camera_frozen          the image is black / the last good frame
//   lights_dim     gain (0..1, 0.2)      the image is scaled by gain
//   laser_blocked                        every beam reads below range_min (no return)
//   laser_dropout  fraction (0..1, 0.5)  that fraction of beams, drawn per scan, has no return
//   imu_gap                              imu/data is not published
//   baro_spike     magnitude_pa (50)     the pressure reads this much more
//   baro_step      magnitude_pa (12)     the same, meant as a lasting offset
//   topic_stop     topic                 that simulator topic is not published
//                                        (imu/data, baro/pressure, scan, camera/image_raw)
// Unknown keys or kinds, missing or non-finite values: FaultError naming file, line and key.
#pragma once

#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace uav_indoor_nav {
namespace simulator {

class FaultError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class FaultKind { kCameraBlack, kCameraFrozen, kLightsDim, kLaserBlocked, kLaserDropout, kImuGap, kBaroSpike,
                       kBaroStep, kTopicStop };
const char* toString(FaultKind k);

struct Fault {
  double at = 0.0;        // [sim s]
  double duration = 0.0;  // [s]
  FaultKind what = FaultKind::kImuGap;
  double gain = 0.2;          // lights_dim
  double fraction = 0.5;      // laser_dropout
  double magnitude_pa = 50.0; // baro_spike / baro_step
  std::string topic;          // topic_stop
  bool activeAt(double t) const { return t >= at - 1e-9 && t < at + duration - 1e-9; }
};

class FaultInjector {
 public:
  FaultInjector() = default;
  /// Parses YAML text; `source` names it in errors (a file path).
  static FaultInjector parse(const std::string& yaml_text, const std::string& source, unsigned seed = 1);
  static FaultInjector load(const std::string& path, unsigned seed = 1);

  const std::vector<Fault>& faults() const { return faults_; }
  bool empty() const { return faults_.empty(); }
  bool active(FaultKind k, double t) const;

  /// Camera faults on a rendered CV_8UC1 frame at t (frozen: the last frame before the fault).
  void applyImage(double t, cv::Mat& image);
  /// Laser faults on the ranges at t; `below_min` is a value below range_min.
  void applyScan(double t, std::vector<float>& ranges, float below_min);
  /// Extra pressure [Pa] at t.
  double baroOffsetPa(double t) const;
  /// True if `topic` (imu/data, baro/pressure, scan, camera/image_raw) is not published at t.
  bool suppressed(const std::string& topic, double t) const;
  /// One line per fault that starts or ends in (t0, t1].
  std::vector<std::string> events(double t0, double t1) const;

 private:
  std::vector<Fault> faults_;
  std::mt19937 rng_{1};
  cv::Mat last_good_;
};

}  // namespace simulator
}  // namespace uav_indoor_nav
