#include "uav_indoor_nav/estimator/kalman_filter.h"

#include <cmath>

namespace uav_indoor_nav {
namespace estimator {

Eigen::Matrix<double, 6, 6> paperA(double dt) {
  Eigen::Matrix<double, 6, 6> a = Eigen::Matrix<double, 6, 6>::Identity();
  a.topRightCorner<3, 3>() = dt * Eigen::Matrix3d::Identity();
  return a;
}

Eigen::Matrix<double, 6, 3> paperB(double dt) {
  Eigen::Matrix<double, 6, 3> b;
  b.topRows<3>() = 0.5 * dt * dt * Eigen::Matrix3d::Identity();
  b.bottomRows<3>() = dt * Eigen::Matrix3d::Identity();
  return b;
}

Eigen::Matrix<double, 3, 6> paperC() {
  Eigen::Matrix<double, 3, 6> c = Eigen::Matrix<double, 3, 6>::Zero();
  c(0, 2) = 1.0;  // z
  c(1, 3) = 1.0;  // u
  c(2, 4) = 1.0;  // v
  return c;
}

template <int N>
bool NavKalmanFilter<N>::predict(double dt, const Eigen::Vector3d& accel_ned, const Eigen::Matrix3d& r_ned_frd) {
  if (!(dt > 0.0) || !std::isfinite(dt) || !accel_ned.allFinite() || !r_ned_frd.allFinite()) return false;
  const double h = 0.5 * dt * dt;
  // eq. 14: x = A x + B a, written out (A, B as in paperA/paperB).
  Eigen::Vector3d a = accel_ned;
  if constexpr (kHasBias) a -= r_ned_frd * x_.template segment<3>(6);
  x_.template segment<3>(0) += dt * x_.template segment<3>(3) + h * a;
  x_.template segment<3>(3) += dt * a;
  // P = F P F^T + Q dt, with F = A (paper) or [A, -B R; 0, I] (bias).
  Covariance F = Covariance::Identity();
  F.template block<3, 3>(0, 3) = dt * Eigen::Matrix3d::Identity();
  if constexpr (kHasBias) {
    F.template block<3, 3>(0, 6) = -h * r_ned_frd;
    F.template block<3, 3>(3, 6) = -dt * r_ned_frd;
  }
  P_ = F * P_ * F.transpose();
  for (int i = 0; i < 3; ++i) {
    P_(i, i) += q_.position * dt;
    P_(3 + i, 3 + i) += q_.velocity * dt;
    if constexpr (kHasBias) P_(6 + i, 6 + i) += q_.bias * dt;
  }
  if constexpr (kHasBaroOffset) {
    if (q_.baro_offset_tau_s > 0.0 && P_(9, 9) > 0.0) {  // F(9, 9) = phi
      const double phi = std::exp(-dt / q_.baro_offset_tau_s);
      x_(9) *= phi;
      P_.row(9) *= phi;
      P_.col(9) *= phi;
    }
    P_(9, 9) += q_.baro_offset * dt;
  }
  return true;
}

template <int N>
template <int M>
UpdateStatus NavKalmanFilter<N>::update(const Eigen::Matrix<double, M, N>& H, const Eigen::Matrix<double, M, 1>& y,
                                        const Eigen::Matrix<double, M, M>& R, double gate_chi2, bool force) {
  if (!y.allFinite() || !R.allFinite()) return UpdateStatus::kRejectedInvalid;
  Eigen::Matrix<double, M, 1> nu = y - H * x_;
  Eigen::Matrix<double, M, M> S = H * P_ * H.transpose() + R;
  Eigen::LLT<Eigen::Matrix<double, M, M>> llt(S);
  if (llt.info() != Eigen::Success) return UpdateStatus::kRejectedInvalid;
  last_d2_ = nu.dot(llt.solve(nu));  // Mahalanobis distance^2 of the innovation
  last_logdet_ = 2.0 * llt.matrixLLT().diagonal().array().log().sum();
  UpdateStatus status = UpdateStatus::kAccepted;
  if (gate_chi2 > 0.0 && last_d2_ > gate_chi2) {
    if (!force) return UpdateStatus::kRejectedGate;
    // Persistent rejections: the state is wrong, not the sensor. Widen the measured states'
    // covariance by the innovation, then fuse.
    P_ += H.transpose() * (nu * nu.transpose()) * H;
    S = H * P_ * H.transpose() + R;
    llt.compute(S);
    if (llt.info() != Eigen::Success) return UpdateStatus::kRejectedInvalid;
    status = UpdateStatus::kForced;
  }
  const Eigen::Matrix<double, N, M> PHt = P_ * H.transpose();
  const Eigen::Matrix<double, N, M> K = llt.solve(PHt.transpose()).transpose();
  x_ += K * nu;
  // P = (I - K H) P = P - K (P H^T)^T, kept symmetric (same as the Joseph form for this K).
  P_.noalias() -= K * PHt.transpose();
  P_ = 0.5 * (P_ + P_.transpose()).eval();
  return status;
}

template <int N>
UpdateStatus NavKalmanFilter<N>::updateHeight(double z_ned, double var, double gate_chi2, bool force) {
  if (!(var > 0.0)) return UpdateStatus::kRejectedInvalid;
  Eigen::Matrix<double, 1, N> H = Eigen::Matrix<double, 1, N>::Zero();
  H(0, 2) = 1.0;
  return update<1>(H, Eigen::Matrix<double, 1, 1>(z_ned), Eigen::Matrix<double, 1, 1>(var), gate_chi2, force);
}

template <int N>
UpdateStatus NavKalmanFilter<N>::updateBaro(double z_ned, double var, double gate_chi2, bool force) {
  if (!(var > 0.0)) return UpdateStatus::kRejectedInvalid;
  Eigen::Matrix<double, 1, N> H = Eigen::Matrix<double, 1, N>::Zero();
  H(0, 2) = 1.0;
  // Offset not estimated (variance 0, no second height source): the 9-state update exactly (a
  // forced update must not widen the offset and split the innovation with it).
  if constexpr (kHasBaroOffset) if (P_(9, 9) > 0.0) {
    H(0, 9) = 1.0;
    // A forced update with an observed offset: the baro stepped (a door, a draught), not the
    // vehicle; only the offset is widened by the innovation.
    const double nu = z_ned - x_(2) - x_(9);
    const double S = P_(2, 2) + 2.0 * P_(2, 9) + P_(9, 9) + var;
    if (force && P_(9, 9) > 0.0 && gate_chi2 > 0.0 && nu * nu > gate_chi2 * S) P_(9, 9) += nu * nu;
  }
  return update<1>(H, Eigen::Matrix<double, 1, 1>(z_ned), Eigen::Matrix<double, 1, 1>(var), gate_chi2, force);
}

template <int N>
UpdateStatus NavKalmanFilter<N>::updateClimb(double w_ned, double h_used, double var, double gate_chi2, bool force) {
  if (!(var > 0.0) || !std::isfinite(h_used)) return UpdateStatus::kRejectedInvalid;
  Eigen::Matrix<double, 1, N> H = Eigen::Matrix<double, 1, N>::Zero();
  H(0, 5) = 1.0;
  double y = w_ned;
  if (h_used > 0.0) {
    // y = f(z, w) = w h_used / (-z); H = df/d(z, w); y - f + H x is the innovation plus H x.
    const double h = std::max(0.3, -x_(2)), w = x_(5);
    H(0, 5) = h_used / h;
    H(0, 2) = -x_(2) > 0.3 ? w * h_used / (h * h) : 0.0;
    y = w_ned - w * h_used / h + H.dot(x_);
  }
  return update<1>(H, Eigen::Matrix<double, 1, 1>(y), Eigen::Matrix<double, 1, 1>(var), gate_chi2, force);
}

template <int N>
UpdateStatus NavKalmanFilter<N>::updatePair(int first, const Eigen::Vector2d& y, const Eigen::Matrix2d& cov,
                                            double gate_chi2, bool force) {
  Eigen::Matrix<double, 2, N> H = Eigen::Matrix<double, 2, N>::Zero();
  H(0, first) = 1.0;
  H(1, first + 1) = 1.0;
  return update<2>(H, y, cov, gate_chi2, force);
}

template <int N>
UpdateStatus NavKalmanFilter<N>::updatePosition(const Eigen::Vector2d& xy_ned, const Eigen::Matrix2d& cov,
                                                double gate_chi2, bool force) {
  return updatePair(0, xy_ned, cov, gate_chi2, force);
}

template <int N>
UpdateStatus NavKalmanFilter<N>::updateVelocity(const Eigen::Vector2d& uv_ned, const Eigen::Matrix2d& cov,
                                                double gate_chi2, bool force) {
  return updatePair(3, uv_ned, cov, gate_chi2, force);
}

template <int N>
UpdateStatus NavKalmanFilter<N>::updateAtRest(double var) {
  if (!(var > 0.0)) return UpdateStatus::kRejectedInvalid;
  Eigen::Matrix<double, 3, N> H = Eigen::Matrix<double, 3, N>::Zero();
  H.template block<3, 3>(0, 3).setIdentity();
  return update<3>(H, Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity() * var, 0.0, false);
}

template class NavKalmanFilter<6>;
template class NavKalmanFilter<9>;
template class NavKalmanFilter<10>;

}  // namespace estimator
}  // namespace uav_indoor_nav
