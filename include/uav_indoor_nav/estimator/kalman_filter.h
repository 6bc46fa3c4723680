// The paper's Kalman filter (eq. 14) and a variant with an accelerometer-bias state. ROS-free.
//   state x = (x y z u v w) NED [m, m/s], input = NED accelerations [m/s^2], y = (z, u, v)
//   at 50 Hz: A = [I 0.02 I; 0 I], B = [0.0002 I; 0.02 I], C picks z, u, v  (paper eq. 14),
//   generalised here to the measured step dt: A = [I dt I; 0 I], B = [dt^2/2 I; dt I].
// Bias variant (N = 9): x = (x y z u v w bx by bz), b = accelerometer bias in the FRD body
// frame, the input acceleration becomes a - R_n/b b (R_n/b = body-to-NED attitude).
// Bias variant with the barometer's offset (N = 10): x_10 = o, the baro measures z + o (a
// random walk, or first-order Gauss-Markov with baro_offset_tau_s: temperature drift,
// ventilation, doors). Without a second height source (laser/flow height, range, the flow's climb
// rate) o is not observed; its noise and initial variance are then zero and it stays 0 (N = 9).
#pragma once

#include <Eigen/Dense>

namespace uav_indoor_nav {
namespace estimator {

/// Paper eq. 14 matrices for a step dt [s] (dt = 0.02 gives the printed ones).
Eigen::Matrix<double, 6, 6> paperA(double dt);
Eigen::Matrix<double, 6, 3> paperB(double dt);
/// y = C x picks (z, u, v).
Eigen::Matrix<double, 3, 6> paperC();

/// Diagonal process noise as spectral densities; per step Q = diag(.) * dt (diagonal, as the paper).
struct ProcessNoise {
  double position = 1e-4;  // [m^2/s]
  double velocity = 2e-3;  // [(m/s)^2/s]
  double bias = 1e-6;      // [(m/s^2)^2/s]  (bias filter only)
  double baro_offset = 0.0;  // [m^2/s] (N = 10 only)
  // Correlation time of the offset [s]: o decays as exp(-dt / tau) (stationary variance
  // baro_offset * tau / 2); 0: a random walk (N = 10 only).
  double baro_offset_tau_s = 0.0;
};

/// Initial standard deviations of the state.
struct InitialUncertainty {
  double position_xy = 0.01;  // [m] (the take-off point is the origin)
  double position_z = 0.1;    // [m]
  double velocity = 0.1;      // [m/s]
  double bias = 0.05;         // [m/s^2]
  double baro_offset = 0.0;   // [m] (N = 10 only)
};

enum class UpdateStatus { kAccepted, kForced, kRejectedGate, kRejectedInvalid };

template <int N>
class NavKalmanFilter {
  static_assert(N == 6 || N == 9 || N == 10, "6 states (paper), 9 (accelerometer bias), 10 (and baro offset)");

 public:
  using State = Eigen::Matrix<double, N, 1>;
  using Covariance = Eigen::Matrix<double, N, N>;
  static constexpr bool kHasBias = (N >= 9);
  static constexpr bool kHasBaroOffset = (N == 10);

  NavKalmanFilter() { reset(State::Zero(), Covariance::Identity()); }
  void reset(const State& x, const Covariance& P) {
    x_ = x;
    P_ = P;
  }
  void setProcessNoise(const ProcessNoise& q) { q_ = q; }
  /// Starts estimating the baro offset (N = 10): its variance from 0 to var [m^2].
  void enableBaroOffset(double var) {
    if constexpr (kHasBaroOffset)
      if (P_(9, 9) == 0.0) P_(9, 9) = var;
  }
  const ProcessNoise& processNoise() const { return q_; }

  /// Time update over dt [s] with NED acceleration accel_ned [m/s^2] held constant;
  /// r_ned_frd (body-to-NED) enters only the bias variant. Returns false (and does nothing)
  /// for dt <= 0 or non-finite inputs.
  bool predict(double dt, const Eigen::Vector3d& accel_ned, const Eigen::Matrix3d& r_ned_frd);

  /// Height update y = z (C row 1) with variance var [m^2]. gate_chi2: Mahalanobis gate on the
  /// squared normalised innovation (<= 0: no gate). force: accept even if gated, after
  /// inflating the covariance by the innovation (recovery after repeated rejections).
  UpdateStatus updateHeight(double z_ned, double var, double gate_chi2, bool force = false);
  /// Barometer height update y = z + o (N = 10; z alone otherwise).
  UpdateStatus updateBaro(double z_ned, double var, double gate_chi2, bool force = false);
  /// Climb-rate update from the flow, which scaled the floor's expansion rate w / h by the
  /// height h_used [m] (h = -z, the state's): y = w h_used / h, linearised at the state (its
  /// height is observed while the vehicle climbs or descends). h_used <= 0: y = w.
  UpdateStatus updateClimb(double w_ned, double h_used, double var, double gate_chi2, bool force = false);
  /// Horizontal NED position update y = (x, y) with covariance cov [m^2].
  UpdateStatus updatePosition(const Eigen::Vector2d& xy_ned, const Eigen::Matrix2d& cov, double gate_chi2,
                              bool force = false);
  /// Horizontal NED velocity update y = (u, v) (C rows 2, 3) with covariance cov [(m/s)^2].
  UpdateStatus updateVelocity(const Eigen::Vector2d& uv_ned, const Eigen::Matrix2d& cov, double gate_chi2,
                              bool force = false);
  /// Zero-velocity update (the vehicle at rest on the floor): y = (u, v, w) = 0 with variance
  /// var [(m/s)^2] per axis, not gated.
  UpdateStatus updateAtRest(double var);

  const State& state() const { return x_; }
  const Covariance& covariance() const { return P_; }
  Eigen::Vector3d position() const { return x_.template segment<3>(0); }
  Eigen::Vector3d velocity() const { return x_.template segment<3>(3); }
  Eigen::Vector3d bias() const {
    if constexpr (kHasBias) return x_.template segment<3>(6);
    return Eigen::Vector3d::Zero();
  }
  double baroOffset() const {
    if constexpr (kHasBaroOffset) return x_(9);
    return 0.0;
  }
  /// Squared Mahalanobis distance of the last update's innovation.
  double lastMahalanobis2() const { return last_d2_; }
  /// log det S of the last update's innovation covariance (for the innovation likelihood).
  double lastLogDetS() const { return last_logdet_; }

 private:
  /// y = (x_first, x_first+1): the horizontal position (0) or velocity (3).
  UpdateStatus updatePair(int first, const Eigen::Vector2d& y, const Eigen::Matrix2d& cov, double gate_chi2,
                          bool force);
  template <int M>
  UpdateStatus update(const Eigen::Matrix<double, M, N>& H, const Eigen::Matrix<double, M, 1>& y,
                      const Eigen::Matrix<double, M, M>& R, double gate_chi2, bool force);

  State x_;
  Covariance P_;
  ProcessNoise q_;
  double last_d2_ = 0.0;
  double last_logdet_ = 0.0;
};

using PaperKalmanFilter = NavKalmanFilter<6>;
using BiasKalmanFilter = NavKalmanFilter<10>;

extern template class NavKalmanFilter<6>;
extern template class NavKalmanFilter<9>;
extern template class NavKalmanFilter<10>;

}  // namespace estimator
}  // namespace uav_indoor_nav
