// Time-stamped buffers of attitude and height, read at an image's stamp (interpolated, or
// extrapolated a little past the newest sample). ROS-free, plain double seconds.
#pragma once

#include <Eigen/Geometry>
#include <deque>
#include <limits>

namespace uav_indoor_nav {
namespace flow {

enum class LookupStatus { kOk = 0, kEmpty, kBeforeFirst, kAfterLast, kGap };
const char* lookupStatusName(LookupStatus s);

/// Attitude of base_link (FLU) in odom (ENU) from imu/data, with body angular velocity.
class AttitudeBuffer {
 public:
  /// max_gap_s: largest allowed interval between the two samples around a stamp;
  /// max_extrapolation_s: how far past the newest sample the gyro may carry it on.
  AttitudeBuffer(double max_gap_s = 0.05, double max_extrapolation_s = 0.02,
                 double keep_s = 2.0)
      : max_gap_(max_gap_s), max_extrap_(max_extrapolation_s), keep_(keep_s) {}
  void setLimits(double max_gap_s, double max_extrapolation_s) {
    max_gap_ = max_gap_s;
    max_extrap_ = max_extrapolation_s;
  }
  /// Samples with a stamp not after the newest one are ignored (returns false).
  bool add(double t, const Eigen::Quaterniond& q, const Eigen::Vector3d& omega_body);
  /// Slerp between the samples around t, or gyro extrapolation past the newest.
  LookupStatus lookup(double t, Eigen::Quaterniond* q) const;
  /// Body rotation from t1 to t2 (q_wb(t2) = q_wb(t1) q12) from the body rates, trapezoidal
  /// between samples, the newest rate held up to max_extrapolation past it.
  LookupStatus integrateRates(double t1, double t2, Eigen::Quaterniond* q12) const;
  void clear() { samples_.clear(); }
  std::size_t size() const { return samples_.size(); }
  /// Stamp of the newest sample (-inf when empty).
  double newestStamp() const {
    return samples_.empty() ? -std::numeric_limits<double>::infinity() : samples_.back().t;
  }
  double maxExtrapolation() const { return max_extrap_; }

 private:
  struct Sample {
    double t;
    Eigen::Quaterniond q;
    Eigen::Vector3d w;
  };
  std::deque<Sample> samples_;
  double max_gap_, max_extrap_, keep_;
};

/// Scalar samples (height above the floor [m]), linear interpolation, held past the newest.
class ScalarBuffer {
 public:
  ScalarBuffer(double max_gap_s = 0.2, double max_hold_s = 0.2, double keep_s = 2.0)
      : max_gap_(max_gap_s), max_hold_(max_hold_s), keep_(keep_s) {}
  bool add(double t, double v);
  LookupStatus lookup(double t, double* v) const;
  void clear() { samples_.clear(); }
  bool empty() const { return samples_.empty(); }
  double newestStamp() const { return samples_.empty() ? -1e300 : samples_.back().first; }

 private:
  std::deque<std::pair<double, double>> samples_;
  double max_gap_, max_hold_, keep_;
};

}  // namespace flow
}  // namespace uav_indoor_nav
