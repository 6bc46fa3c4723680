// Online camera-IMU clock offset for the flow (docs/flow.md, "Camera-IMU time offset"). ROS-free.
//
// A wrong offset reads the IMU's rotation over the wrong interval; the error is taken for
// translation (eq. 12) and shows in the velocity as h * delta * (change of the angular rate),
// a jitter that follows the angular acceleration. For each valid interval the velocity the IMU's
// rotation alone would give (the paper's eq. 12 with the image's H kept: T' = T + d (R - R') N)
// is recomputed with the attitudes read at candidate offsets delta_k around the current one, and
// the roughness of each candidate's series (sum of squared horizontal velocity changes between
// consecutive intervals) is accumulated. The vehicle's own acceleration adds the same to every
// candidate and its correlation with the third derivative of the attitude averages out, so the
// roughness is a parabola in delta_k with its minimum at the true offset; a parabola through the
// lowest three gives the correction. It is only reported once the rotation has excited it:
// the roughness at the candidates' edges must exceed the minimum by `min_rise` (relative).
#pragma once

#include <Eigen/Geometry>
#include <deque>
#include <functional>
#include <string>
#include <vector>

#include "uav_indoor_nav/flow/flow_velocity.h"
#include "uav_indoor_nav/flow/stamped_buffer.h"

namespace uav_indoor_nav {
namespace flow {

struct TimeOffsetConfig {
  double span_s = 0.03;      // candidates delta in [-span, span] around the current offset [s]
  double step_s = 0.001;     // candidate spacing [s]
  int min_intervals = 300;   // consecutive pairs accumulated before an estimate (~10 s at 30 Hz)
  double min_rise = 1.0;     // roughness at +-span over the minimum, relative, to report
  double min_height_m = 0.5; // intervals lower than this are not used (take-off, landing: the
                             // motion is not a hovering multirotor's; hall seed 9's take-off
                             // gave +14.8 ms for a true -10 ms with 155 intervals at 50 %)
  double max_offset_s = 0.1; // |offset| applied at most [s]
  /// Empty when valid, else one line naming the bad parameter.
  std::string check() const;
};

/// Attitudes of base_link in odom at t1 and t2 (t2 carried from t1 by the gyro when the flow uses
/// it); false if the IMU does not cover them.
using AttitudeAt = std::function<bool(double t1, double t2, Eigen::Quaterniond* q1, Eigen::Quaterniond* q2)>;

/// One valid flow interval: its stamps (IMU clock, current offset applied), what the flow used.
struct FlowInterval {
  double t1{0.0}, t2{0.0};
  Eigen::Vector3d T{Eigen::Vector3d::Zero()};     // translation (eq. 12)
  Eigen::Matrix3d R{Eigen::Matrix3d::Identity()}; // rotation the translation was solved with
  Eigen::Vector3d N{Eigen::Vector3d::UnitZ()};    // floor normal in camera 1
  double d{0.0};                                  // camera height [m]
  double height1_m{0.0};                          // base_link height at t1
};

/// The interval of a valid result (FlowResult's t1, t2, T, R_used, N, d, height1_m).
FlowInterval intervalOf(const FlowResult& r);

/// AttitudeAt from the IMU buffer: q1 looked up at t1, q2 at t2 or, with `gyro`, q1 carried on by
/// the integrated rates (as the flow's RotationSource::kGyro does).
AttitudeAt attitudeAtFrom(const AttitudeBuffer& imu, bool gyro);

struct TimeOffsetEstimate {
  bool ready{false};        // enough excitation: correction is meaningful
  double correction_s{0.0}; // add to the current offset
  // Its standard deviation: the roughness read as a sum of `intervals` squared residuals, the
  // parabola's curvature as the information, sqrt(C / (A n)) with R = A (delta - d0)^2 + C [s].
  double sigma_s{0.0};
  double rise{0.0};         // min over the two edges of (roughness - minimum) / minimum
  int intervals{0};         // consecutive pairs accumulated
  std::string message;      // why not ready, or the figures
};

class TimeOffsetEstimator {
 public:
  explicit TimeOffsetEstimator(const TimeOffsetConfig& cfg = {}, const CameraMounting& mount = {});
  void setMounting(const CameraMounting& m) { mount_ = m; }
  /// Queue a valid interval; intervals are evaluated once `newest_imu_s` covers t2 + span.
  void add(const FlowInterval& in);
  /// Evaluate the queued intervals the IMU now covers.
  void update(double newest_imu_s, const AttitudeAt& attitude_at);
  TimeOffsetEstimate estimate() const;
  /// Start again (after the offset was changed by the correction, or the flow was reset).
  void reset();
  const TimeOffsetConfig& config() const { return cfg_; }

 private:
  bool velocities(const FlowInterval& in, const AttitudeAt& attitude_at, std::vector<Eigen::Vector2d>* v) const;
  TimeOffsetConfig cfg_;
  CameraMounting mount_;
  std::vector<double> deltas_;
  std::vector<double> roughness_;
  std::deque<FlowInterval> pending_;
  bool have_last_{false};
  double last_t2_{0.0};
  std::vector<Eigen::Vector2d> last_v_;
  int pairs_{0};
};

}  // namespace flow
}  // namespace uav_indoor_nav
