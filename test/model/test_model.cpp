#include <gtest/gtest.h>

#include <algorithm>
#include <complex>

#include "uav_indoor_nav/model/quadrotor_model.h"

using namespace uav_indoor_nav::model;

namespace {
// Sorts poles by (real, imag) so two sets can be compared element by element.
std::vector<std::complex<double>> sorted(const Eigen::VectorXcd& v) {
  std::vector<std::complex<double>> s(v.data(), v.data() + v.size());
  std::sort(s.begin(), s.end(), [](auto a, auto b) {
    return a.real() != b.real() ? a.real() < b.real() : a.imag() < b.imag();
  });
  return s;
}
}  // namespace

TEST(StateSpace, DiscretizedH1MapsBackToPaperPoles) {
  const ModelParams p;
  for (double dt : {0.001, 0.005, 0.02}) {
    const StateSpace d = discretizeZoh(toStateSpace(p.h1), dt);
    const auto got = sorted(continuousPolesFromDiscrete(d, dt));
    Eigen::VectorXcd paper(4);
    paper << std::complex<double>(-4.0977, 15.8272), std::complex<double>(-4.0977, -15.8272), -15.7414, -3.7433;
    const auto want = sorted(paper);
    ASSERT_EQ(got.size(), 4u);
    for (size_t i = 0; i < 4; ++i) {
      EXPECT_NEAR(got[i].real(), want[i].real(), 1e-3) << "dt " << dt;
      EXPECT_NEAR(got[i].imag(), want[i].imag(), 1e-3) << "dt " << dt;
    }
  }
}

TEST(StateSpace, CanonicalFormReproducesTransferFunction) {
  const ModelParams p;
  const StateSpace ss = toStateSpace(p.h1);
  for (double w : {0.0, 0.5, 3.0, 20.0}) {
    const std::complex<double> s(0.0, w);
    const Eigen::MatrixXcd I = Eigen::MatrixXcd::Identity(4, 4);
    const std::complex<double> g =
        (ss.C.cast<std::complex<double>>() * (s * I - ss.A.cast<std::complex<double>>()).inverse() *
         ss.B.cast<std::complex<double>>())(0, 0) + ss.D(0, 0);
    EXPECT_NEAR(std::abs(g - p.h1.evaluate(s)), 0.0, 1e-9);
  }
  EXPECT_THROW(toStateSpace({{1, 2, 3}, {1, 2}}), std::invalid_argument);
}

TEST(QuadrotorModel, H1H2LowFrequencyGainIsH3) {
  // (s + p2) H1(s) H2(s) at s = 0 equals the design model H3's gain 5.3275 (paper).
  const ModelParams p;
  const double gain = p.h1.evaluate(0.0).real() * p.h2_gain;
  EXPECT_NEAR(gain, 5.3275, 5.3275 * 1e-3);
  EXPECT_NEAR(designH3(p).num[0], gain, 1e-12);
  // And the simulated velocity settles where H1*H2 says: v_ss = 5.3275 u / 0.09508.
  QuadrotorModel m(p, 0.005);
  StickInput u;
  u.lon = 0.01;
  for (int i = 0; i < 200 / 0.005; ++i) m.step(u);
  EXPECT_NEAR(m.velocityNed().x(), 5.3275 * 0.01 / 0.09508, 0.01 * 5.3275 / 0.09508 * 1e-3);
}

TEST(QuadrotorModel, DirectionsFollowStickSense) {
  QuadrotorModel m(ModelParams{}, 0.005);
  m.reset({0, 0, -1.5}, M_PI_2);  // facing east
  StickInput u;
  u.lon = 0.1;  // forward = east
  u.col = 0.1;  // climb = -z
  for (int i = 0; i < 400; ++i) m.step(u);
  EXPECT_GT(m.velocityNed().y(), 0.1);
  EXPECT_NEAR(m.velocityNed().x(), 0.0, 1e-9);
  EXPECT_LT(m.velocityNed().z(), -0.1);
  EXPECT_LT(m.pitch(), 0.0);  // nose down
  QuadrotorModel r(ModelParams{}, 0.005);
  StickInput ur;
  ur.lat = 0.1;  // roll right, fly right (+y body = east when facing north)
  ur.ped = 0.1;  // yaw clockwise
  for (int i = 0; i < 100; ++i) r.step(ur);
  EXPECT_GT(r.roll(), 0.0);
  EXPECT_NEAR(r.yaw(), 3.372 * 0.1 * 0.5, 1e-9);
}

TEST(QuadrotorModel, AccelerometerReadsGravityAtHoverAndMatchesVelocity) {
  QuadrotorModel m(ModelParams{}, 0.002);
  m.reset({0, 0, -1.5}, 0.3);
  EXPECT_TRUE(m.specificForceFrd().isApprox(Eigen::Vector3d(0, 0, -9.80665)));
  StickInput u;
  u.lon = 0.2;
  u.lat = -0.1;
  u.col = 0.05;
  for (int i = 0; i < 300; ++i) {
    const Eigen::Vector3d v0 = m.velocityNed();
    const Eigen::Vector3d a0 = m.accelerationNed();
    m.step(u);
    // Trapezoid of the reported acceleration matches the velocity change.
    const Eigen::Vector3d dv = m.velocityNed() - v0;
    if (i > 0) {
      EXPECT_LT((dv - 0.5 * (a0 + m.accelerationNed()) * m.dt()).norm(), 2e-4) << i;
    }
  }
  EXPECT_FALSE((StickInput{std::nan(""), 0, 0, 0}).valid());
  EXPECT_FALSE((StickInput{0, 1.5, 0, 0}).valid());
  EXPECT_TRUE((StickInput{0, 1.0, -1.0, 0}).valid());
}

TEST(QuadrotorModel, PushIsAShoveTheAccelerometerFeels) {
  QuadrotorModel m(ModelParams{}, 0.001);
  m.reset({0, 0, -1.5}, 0.0);
  m.applyVelocityKick({0.0, 1.0, 0.0}, 0.1);
  double felt = 0.0;  // integral of the specific force's east component (level body: = accel)
  for (int i = 0; i < 100; ++i) {
    felt += m.specificForceFrd().y() * m.dt();
    m.step(StickInput{});
  }
  EXPECT_NEAR(m.velocityNed().y(), 1.0 * std::exp(-0.09508 * 0.05), 0.01);  // drag over the shove
  EXPECT_NEAR(felt, 1.0, 0.02);
  for (int i = 0; i < 100; ++i) m.step(StickInput{});
  EXPECT_NEAR(m.accelerationNed().y(), -0.09508 * m.velocityNed().y(), 1e-9);  // shove over
  QuadrotorModel jump(ModelParams{}, 0.001);
  jump.applyVelocityKick({1.0, 0.0, 0.0});
  EXPECT_DOUBLE_EQ(jump.velocityNed().x(), 1.0);
}
