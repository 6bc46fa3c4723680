// Linear time-invariant models: transfer functions, state space, exact ZOH discretization.
#pragma once

#include <Eigen/Dense>
#include <complex>
#include <vector>

namespace uav_indoor_nav {
namespace model {

/// Continuous transfer function num(s)/den(s), coefficients in descending powers of s.
struct TransferFunction {
  std::vector<double> num;
  std::vector<double> den;
  /// Value at s (complex), e.g. s = 0 for the DC gain.
  std::complex<double> evaluate(std::complex<double> s) const;
};

/// x' = A x + B u, y = C x + D u (continuous) or x[k+1] = A x[k] + B u[k] (discrete).
struct StateSpace {
  Eigen::MatrixXd A, B, C, D;
  int order() const { return static_cast<int>(A.rows()); }
  Eigen::VectorXcd poles() const;
};

/// Controllable canonical realisation of a proper SISO transfer function.
/// Throws std::invalid_argument for an improper or empty one.
StateSpace toStateSpace(const TransferFunction& tf);

/// Exact zero-order-hold discretization with step dt [s]: Ad = e^{A dt},
/// Bd = int_0^dt e^{A s} ds B (from the exponential of the augmented matrix).
StateSpace discretizeZoh(const StateSpace& sys, double dt);

/// Series connection y = g(f(u)): states [x_f; x_g].
StateSpace series(const StateSpace& f, const StateSpace& g);

/// Continuous poles recovered from a discrete model: s = ln(z) / dt.
Eigen::VectorXcd continuousPolesFromDiscrete(const StateSpace& discrete, double dt);

}  // namespace model
}  // namespace uav_indoor_nav
