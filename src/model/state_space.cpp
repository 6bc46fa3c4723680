#include "uav_indoor_nav/model/state_space.h"

#include <stdexcept>
#include <unsupported/Eigen/MatrixFunctions>

namespace uav_indoor_nav {
namespace model {

std::complex<double> TransferFunction::evaluate(std::complex<double> s) const {
  auto poly = [s](const std::vector<double>& c) {
    std::complex<double> v = 0.0;
    for (double k : c) v = v * s + k;
    return v;
  };
  return poly(num) / poly(den);
}

Eigen::VectorXcd StateSpace::poles() const { return Eigen::EigenSolver<Eigen::MatrixXd>(A).eigenvalues(); }

StateSpace toStateSpace(const TransferFunction& tf) {
  if (tf.den.empty() || tf.den.front() == 0.0 || tf.num.empty())
    throw std::invalid_argument("transfer function: empty numerator/denominator or zero leading coefficient");
  const int n = static_cast<int>(tf.den.size()) - 1;
  if (static_cast<int>(tf.num.size()) - 1 > n) throw std::invalid_argument("transfer function is not proper");
  const double a0 = tf.den.front();
  // Normalised denominator s^n + a1 s^(n-1) + ... + an, numerator padded to n+1 terms.
  std::vector<double> a(n + 1), b(n + 1, 0.0);
  for (int i = 0; i <= n; ++i) a[i] = tf.den[i] / a0;
  const int pad = n + 1 - static_cast<int>(tf.num.size());
  for (size_t i = 0; i < tf.num.size(); ++i) b[pad + i] = tf.num[i] / a0;

  StateSpace ss;
  ss.A = Eigen::MatrixXd::Zero(n, n);
  ss.B = Eigen::MatrixXd::Zero(n, 1);
  ss.C = Eigen::MatrixXd::Zero(1, n);
  ss.D = Eigen::MatrixXd::Constant(1, 1, b[0]);
  if (n == 0) return ss;
  // x1 = highest derivative state; x_n = lowest (x_{i+1}' = x_i).
  for (int j = 0; j < n; ++j) ss.A(0, j) = -a[j + 1];
  for (int i = 1; i < n; ++i) ss.A(i, i - 1) = 1.0;
  ss.B(0, 0) = 1.0;
  for (int j = 0; j < n; ++j) ss.C(0, j) = b[j + 1] - b[0] * a[j + 1];
  return ss;
}

StateSpace discretizeZoh(const StateSpace& sys, double dt) {
  if (!(dt > 0.0)) throw std::invalid_argument("discretizeZoh: dt must be > 0");
  const int n = sys.order(), m = static_cast<int>(sys.B.cols());
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n + m, n + m);
  M.topLeftCorner(n, n) = sys.A * dt;
  M.topRightCorner(n, m) = sys.B * dt;
  const Eigen::MatrixXd E = M.exp();
  StateSpace d;
  d.A = E.topLeftCorner(n, n);
  d.B = E.topRightCorner(n, m);
  d.C = sys.C;
  d.D = sys.D;
  return d;
}

StateSpace series(const StateSpace& f, const StateSpace& g) {
  const int nf = f.order(), ng = g.order();
  StateSpace s;
  s.A = Eigen::MatrixXd::Zero(nf + ng, nf + ng);
  s.A.topLeftCorner(nf, nf) = f.A;
  s.A.bottomRightCorner(ng, ng) = g.A;
  s.A.bottomLeftCorner(ng, nf) = g.B * f.C;
  s.B = Eigen::MatrixXd::Zero(nf + ng, f.B.cols());
  s.B.topRows(nf) = f.B;
  s.B.bottomRows(ng) = g.B * f.D;
  s.C = Eigen::MatrixXd::Zero(g.C.rows(), nf + ng);
  s.C.leftCols(nf) = g.D * f.C;
  s.C.rightCols(ng) = g.C;
  s.D = g.D * f.D;
  return s;
}

Eigen::VectorXcd continuousPolesFromDiscrete(const StateSpace& discrete, double dt) {
  Eigen::VectorXcd z = discrete.poles();
  for (int i = 0; i < z.size(); ++i) z[i] = std::log(z[i]) / dt;
  return z;
}

}  // namespace model
}  // namespace uav_indoor_nav
